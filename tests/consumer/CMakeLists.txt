# A tiny project that uses an installed hexdual through find_package, as another
# mesher would. CI configures it against `cmake --install` output.
cmake_minimum_required(VERSION 3.20)
project(hexdual_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(hexdual REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hexdual::core)
add_executable(consumer_refine refine_main.cpp)
target_link_libraries(consumer_refine PRIVATE hexdual::refine)
