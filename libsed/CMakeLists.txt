find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SUNDIALS REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense sunmatrixband sunlinsolband sunlinsolspgmr)
find_package(OpenMP REQUIRED COMPONENTS CXX)

configure_file(include/libsed/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/libsed/version.hpp @ONLY)

add_library(sed STATIC
  src/grains.cpp
  src/distribution.cpp
  src/domain.cpp
  src/forces.cpp
  src/contact_registry.cpp
  src/neighbours.cpp
  src/awake_pairs.cpp
  src/simulation.cpp
  src/bed.cpp
  src/io/bed_file.cpp
  src/drag.cpp
  src/drag_term.cpp
  src/coupling.cpp
  src/fluid/closures.cpp
  src/fluid/steady_column.cpp
  src/fluid/coupled_fluid.cpp
  src/fluid/transient_column.cpp
  src/scene.cpp
)
add_library(sed::sed ALIAS sed)
target_include_directories(sed PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sed PUBLIC cxx_std_17)
# HDF5 by its include directories and absolute library paths rather than HDF5::HDF5, so that a
# project using the installed static library needs no FindHDF5 (which wants the C language).
target_include_directories(sed SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(sed PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(sed PUBLIC OpenMP::OpenMP_CXX SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
  SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixband SUNDIALS::sunlinsolband SUNDIALS::sunlinsolspgmr PRIVATE ${HDF5_C_LIBRARIES})
# -fno-math-errno and -fno-trapping-math let the contact loop vectorise (sqrt without errno,
# selects between divisions); no -ffast-math: results
# stay IEEE-exact and reproducible.
target_compile_options(sed PRIVATE -Wall -Wextra -fno-math-errno -fno-trapping-math $<$<CONFIG:Release>:-O3>
  $<$<BOOL:${SED_NATIVE}>:-march=native>)
set_target_properties(sed PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME sed)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sed EXPORT libsedTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT cpp)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/libsed/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/libsed COMPONENT cpp)
install(EXPORT libsedTargets NAMESPACE sed:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libsed COMPONENT cpp)
configure_package_config_file(cmake/libsedConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/libsedConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libsed)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/libsedConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/libsedConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/libsedConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/libsed COMPONENT cpp)
