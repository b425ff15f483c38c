cmake_minimum_required(VERSION 3.25)
project(beeline VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Coaxial fisheye stereo guidance for small aircraft: header-only C++17")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The header-only core: C++17, the standard library and Eigen only.
add_library(beeline INTERFACE)
add_library(beeline::beeline ALIAS beeline)
target_include_directories(beeline INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(beeline INTERFACE cxx_std_17)
find_package(Eigen3 3.3 CONFIG QUIET NO_MODULE)
if(Eigen3_FOUND)
  target_link_libraries(beeline INTERFACE Eigen3::Eigen)
endif()

option(BEELINE_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(BEELINE_BUILD_EXAMPLES "Build the beeline CLI and the examples" ${PROJECT_IS_TOP_LEVEL})
option(BEELINE_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" OFF)
option(BEELINE_BUILD_FUZZERS "Build the libFuzzer harnesses (clang, ASan + UBSan; tests/fuzz)" OFF)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  set(_ports_default ON)
else()
  set(_ports_default OFF)
endif()
option(BEELINE_BUILD_PORTS "Build the Linux board ports (ports/: sysfs PWM, libcamera when found) and examples/flight" ${_ports_default})

# Warnings every project target is held to.
set(BEELINE_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)

# The Cortex-M firmware (examples/firmware): a bare-metal toolchain
# (cmake/toolchains/arm-none-eabi-cortex-m7.cmake, -m4f; presets mcu-m7,
# mcu-m4) builds the firmware images and their emulator tests, and the unit
# suite as a test image for the board (tests/mcu), and nothing else.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_firmware_default ON)
else()
  set(_firmware_default OFF)
endif()
option(BEELINE_BUILD_FIRMWARE "Build only the Cortex-M firmware (arm-none-eabi toolchain)" ${_firmware_default})
if(BEELINE_BUILD_FIRMWARE)
  enable_testing()
  add_subdirectory(examples/firmware)
  if(BEELINE_BUILD_TESTS)
    add_subdirectory(tests/mcu)
  endif()
  return()
endif()

# The real datasets (Middlebury, KITTI, calibration files) are not ours to
# redistribute: tests that read them are registered only when they are found.
set(_default_data "")
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")
  get_filename_component(_default_data "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
set(BEELINE_DATA_DIR "${_default_data}" CACHE PATH "Folder holding stereo/ and calib/ (real datasets); empty to skip those tests")

if(BEELINE_BUILD_PORTS)
  if(BEELINE_BUILD_TESTS)
    enable_testing()  # before the ports register their tests
    include(${PROJECT_SOURCE_DIR}/cmake/BeelineGoogleTest.cmake)
  endif()
  add_subdirectory(ports)
endif()
if(BEELINE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(BEELINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BEELINE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BEELINE_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# Install: headers, the INTERFACE target and a package config, so that
# find_package(beeline CONFIG REQUIRED) works from the prefix.
install(DIRECTORY include/beeline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS beeline EXPORT beelineTargets)
install(EXPORT beelineTargets NAMESPACE beeline:: DESTINATION ${CMAKE_INSTALL_DATADIR}/beeline/cmake)
configure_package_config_file(cmake/beelineConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/beelineConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/beeline/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/beelineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/beelineConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/beelineConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/beeline/cmake)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/beeline)
