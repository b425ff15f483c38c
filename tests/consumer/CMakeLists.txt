# A downstream project, as a firmware or desktop user would write it.
cmake_minimum_required(VERSION 3.25)
project(beeline_consumer LANGUAGES CXX)
find_package(beeline CONFIG REQUIRED)
add_executable(beeline_consumer main.cpp)
target_link_libraries(beeline_consumer PRIVATE beeline::beeline)
target_compile_options(beeline_consumer PRIVATE -Wall -Wextra -Werror -fno-exceptions -fno-rtti)
