# The unit suite on the Cortex-M boards: tests/*_test.cpp built for the
# bare-metal target (cmake/toolchains/arm-none-eabi-cortex-m7.cmake, -m4f;
# presets mcu-m7, mcu-m4) with newlib and GoogleTest from Debian's sources,
# as one image that each CTest test boots under qemu-system-arm with
# semihosting (run_mps2.sh): the same tests as the ARM Linux cross builds.
set(BEELINE_FW_QEMU qemu-system-arm CACHE STRING "qemu-system-arm")
set(_gtest_src /usr/src/googletest/googletest)
if(NOT EXISTS ${_gtest_src}/src/gtest-all.cc)
  message(FATAL_ERROR "tests/mcu: GoogleTest's sources not found in ${_gtest_src} (Debian: libgtest-dev)")
endif()
# GoogleTest on a board without threads, POSIX regex, dup() or a working
# directory: its portable fallbacks.
set(_gtest_defs GTEST_HAS_PTHREAD=0 GTEST_HAS_POSIX_RE=0 GTEST_HAS_STREAM_REDIRECTION=0 _POSIX_PATH_MAX=256)
add_library(beeline_mcu_gtest STATIC ${_gtest_src}/src/gtest-all.cc ${_gtest_src}/src/gtest_main.cc)
target_include_directories(beeline_mcu_gtest SYSTEM PUBLIC ${_gtest_src}/include PRIVATE ${_gtest_src})
target_compile_definitions(beeline_mcu_gtest PUBLIC ${_gtest_defs})
target_compile_features(beeline_mcu_gtest PUBLIC cxx_std_17)
set_target_properties(beeline_mcu_gtest PROPERTIES CXX_EXTENSIONS ON)  # fileno, strdup, fdopen: gnu++17

# The ARMv7 cross build's selection (tests/CMakeLists.txt: no desktop peers,
# no rendered end-to-end runs, no __int128 references on a 32-bit target),
# and the PFM files' tests (scratch folders: no file system on the board).
file(GLOB _tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*_test.cpp)
set(BEELINE_MCU_LEFT_OUT calibration image_io pfm stereo_align render ground_plane_noise closed_loop fixed_point_bounds)
list(JOIN BEELINE_MCU_LEFT_OUT "|" _left_out)
list(FILTER _tests EXCLUDE REGEX "/(${_left_out})_test\\.cpp$")

if(BEELINE_FW_BOARD STREQUAL "mps2-an500")
  set(BEELINE_MCU_TESTS_RAM 0x60000000)  # AN500's PSRAM
else()
  set(BEELINE_MCU_TESTS_RAM 0x21000000)  # AN385, AN386: PSRAM
endif()
configure_file(mps2_tests.ld.in ${CMAKE_CURRENT_BINARY_DIR}/mps2_tests.ld @ONLY)

separate_arguments(_mcu_flags UNIX_COMMAND "${BEELINE_MCU_FLAGS}")
add_executable(beeline_tests ${_tests} startup.cpp)
set_target_properties(beeline_tests PROPERTIES SUFFIX .elf CXX_EXTENSIONS ON)
target_include_directories(beeline_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(beeline_tests PRIVATE beeline::beeline beeline_mcu_gtest m)
target_compile_options(beeline_tests PRIVATE ${BEELINE_WARNINGS})
target_link_options(beeline_tests PRIVATE ${_mcu_flags} -nostartfiles --specs=rdimon.specs
  -T ${CMAKE_CURRENT_BINARY_DIR}/mps2_tests.ld -Wl,--gc-sections)
set_property(TARGET beeline_tests APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_tests.ld.in)

include(GoogleTest)
# Left out as on the ARM Linux cross builds: the accuracy studies (minutes
# each). The Cortex-M4F's FPU is single precision, so the double-precision
# code of the tests' references and of table generation runs in software,
# 20 to 50 times slower than on the M7: there the tests that generate
# full-size (1280 x 960) remap tables or run the whole pipeline on them are
# left out too (15 minutes in all); the M7 runs them, and the M4F firmware
# (examples/firmware) runs the same kernels bit for bit against the host.
set(_skip "RemapAntiAliasing.*:PlaneFitAccuracy.*")
if(BEELINE_FW_CPU STREQUAL "m4f")
  string(APPEND _skip ":RemapGenerate.*:RemapKernel.*:RemapSimd.*:RemapPacked.*:Pipeline.*:PipelineChecks.*:ClosedLoop.*"
                      ":SadMatcher.RecoversSubpixelShiftOfTexture")
endif()
set(BEELINE_MCU_SKIP "${_skip}")
set(CMAKE_CROSSCOMPILING_EMULATOR sh ${CMAKE_CURRENT_SOURCE_DIR}/run_mps2.sh ${BEELINE_FW_QEMU} ${BEELINE_FW_BOARD})
set_target_properties(beeline_tests PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
gtest_discover_tests(beeline_tests DISCOVERY_TIMEOUT 120 TEST_FILTER "-${BEELINE_MCU_SKIP}"
                     TEST_PREFIX "${BEELINE_FW_CPU}." PROPERTIES LABELS mcu)
message(STATUS "beeline tests: the unit suite for ${BEELINE_FW_CPU} under ${BEELINE_FW_QEMU} -M ${BEELINE_FW_BOARD}, without ${BEELINE_MCU_LEFT_OUT} and ${BEELINE_MCU_SKIP}")
