find_package(Catch2 REQUIRED)

add_executable(sed_tests
  main.cpp
  test_units_rng.cpp
  contact/test_binary_collision.cpp
  contact/test_friction_rolling.cpp
  contact/test_registry.cpp
  test_energy.cpp
  test_neighbours.cpp
  test_bed.cpp
  test_determinism.cpp
  test_validation.cpp
  drag/test_drag.cpp
  fluid/test_closures.cpp
  fluid/test_coupled_column.cpp
  fluid/test_coupled_fluid.cpp
  fluid/test_transient_column.cpp
  fluid/test_end_to_end.cpp
  fluid/test_fluid_validation.cpp
  fluid/test_open_channel.cpp
  test_coupling.cpp
  test_scene.cpp
  test_bad_input_core.cpp
  test_checkpoint.cpp
  test_sleep.cpp
  test_awake_pairs.cpp
)
target_link_libraries(sed_tests PRIVATE sed::sed)
target_compile_options(sed_tests PRIVATE -fno-math-errno $<$<BOOL:${SED_NATIVE}>:-march=native>)
if(Catch2_VERSION VERSION_GREATER_EQUAL 3)
  target_link_libraries(sed_tests PRIVATE Catch2::Catch2WithMain)
  target_compile_definitions(sed_tests PRIVATE SED_CATCH3)
else()
  target_link_libraries(sed_tests PRIVATE Catch2::Catch2)
endif()
target_compile_definitions(sed_tests PRIVATE SED_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}" SED_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}")

include(Catch)
catch_discover_tests(sed_tests)

# The installed package works for another project: install, then build and run a consumer.
set(SED_INSTALL_PREFIX "${CMAKE_BINARY_DIR}/consumer-prefix" CACHE PATH "where the find_package test installs libsed")
add_test(NAME install_for_consumer COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${SED_INSTALL_PREFIX})
set_tests_properties(install_for_consumer PROPERTIES FIXTURES_SETUP libsed_installed)
add_test(NAME find_package_consumer
  COMMAND bash -c "rm -rf consumer-build && { ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B consumer-build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${SED_INSTALL_PREFIX} && ${CMAKE_COMMAND} --build consumer-build; } > consumer.log 2>&1 || { cat consumer.log; exit 1; }; ./consumer-build/consumer"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(find_package_consumer PROPERTIES FIXTURES_REQUIRED libsed_installed)
