# The worked example's check, built against a libsed that has the new law (new_drag_law.sh).
cmake_minimum_required(VERSION 3.20)
project(new_drag_law LANGUAGES CXX)
find_package(libsed 0.1 REQUIRED)
add_executable(check_haider_levenspiel check_haider_levenspiel.cpp)
target_link_libraries(check_haider_levenspiel PRIVATE sed::sed)
