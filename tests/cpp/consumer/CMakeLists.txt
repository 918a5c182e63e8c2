# A separate project that uses the installed libsed through find_package (run by ctest).
cmake_minimum_required(VERSION 3.20)
project(libsed_consumer LANGUAGES CXX)
find_package(libsed 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sed::sed)
