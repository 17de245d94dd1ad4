# The smallest consumer of an installed swimkit runtime: find_package + one target.
cmake_minimum_required(VERSION 3.20)
project(swimkit_consumer LANGUAGES C)
find_package(swimkit_runtime 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE swimkit::runtime)
