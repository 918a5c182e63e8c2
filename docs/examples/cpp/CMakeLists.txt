# The worked examples' checks, built against a libsed that has the new models (new_models.sh).
cmake_minimum_required(VERSION 3.20)
project(new_models LANGUAGES CXX)
find_package(libsed 0.1 REQUIRED)
foreach(check check_haider_levenspiel check_rough_wall_length check_hertz_kuwabara_kono)
  add_executable(${check} ${check}.cpp)
  target_link_libraries(${check} PRIVATE sed::sed)
endforeach()
