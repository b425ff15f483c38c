# ports/libcamera: two-camera capture paired by sensor timestamp.
# The pairing is a pure header-only component, always built and tested; the
# capture needs libcamera (pkg-config libcamera: Debian's libcamera-dev 0.0.3,
# or Raspberry Pi OS's) and is left out without it.
add_library(beeline_frame_pairing INTERFACE)
add_library(beeline::frame_pairing ALIAS beeline_frame_pairing)
target_include_directories(beeline_frame_pairing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(beeline_frame_pairing INTERFACE cxx_std_17)

if(BEELINE_BUILD_TESTS)
  include(${PROJECT_SOURCE_DIR}/cmake/BeelineGoogleTest.cmake)
  include(GoogleTest)
  add_executable(beeline_frame_pairing_tests tests/frame_pairing_test.cpp)
  target_link_libraries(beeline_frame_pairing_tests PRIVATE beeline_frame_pairing GTest::gtest GTest::gtest_main)
  target_compile_options(beeline_frame_pairing_tests PRIVATE ${BEELINE_WARNINGS})
  gtest_discover_tests(beeline_frame_pairing_tests TEST_PREFIX "ports." DISCOVERY_TIMEOUT 60)
endif()

find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LIBCAMERA QUIET IMPORTED_TARGET libcamera)
endif()
if(NOT LIBCAMERA_FOUND)
  message(STATUS "beeline ports: libcamera not found (libcamera-dev), the camera capture is not built")
  return()
endif()
message(STATUS "beeline ports: libcamera ${LIBCAMERA_VERSION}")
find_package(Threads REQUIRED)
add_library(beeline_libcamera STATIC src/capture.cpp)
add_library(beeline::libcamera ALIAS beeline_libcamera)
target_include_directories(beeline_libcamera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(beeline_libcamera PUBLIC beeline::beeline beeline_frame_pairing PRIVATE PkgConfig::LIBCAMERA Threads::Threads)
target_compile_options(beeline_libcamera PRIVATE ${BEELINE_WARNINGS})
set_target_properties(beeline_libcamera PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(beeline_camera_probe tools/camera_probe.cpp)
set_target_properties(beeline_camera_probe PROPERTIES OUTPUT_NAME beeline-camera-probe)
target_link_libraries(beeline_camera_probe PRIVATE beeline_libcamera)
target_compile_options(beeline_camera_probe PRIVATE ${BEELINE_WARNINGS})

# On a machine without cameras (CI, these build machines) opening the rig
# must fail with a clear message and a non-zero status. Turn this off on a
# board with cameras attached.
option(BEELINE_TEST_NO_CAMERA "Test that the capture fails clearly when no camera is attached" ON)
# A cross build runs it under the emulator: the target's libcamera starts,
# finds no camera and stops.
if(BEELINE_BUILD_TESTS AND BEELINE_TEST_NO_CAMERA AND (NOT CMAKE_CROSSCOMPILING OR CMAKE_CROSSCOMPILING_EMULATOR))
  set(_probe_cmd "")
  if(CMAKE_CROSSCOMPILING)
    string(JOIN ";" _probe_cmd ${CMAKE_CROSSCOMPILING_EMULATOR} "")
  endif()
  add_test(NAME ports.camera_probe_without_cameras
           COMMAND ${CMAKE_COMMAND} "-DCMD=${_probe_cmd}$<TARGET_FILE:beeline_camera_probe>;--frames;3"
                   "-DEXPECT=beeline-camera-probe: error: (no camera found|only one camera found)"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect_error.cmake)
  set_tests_properties(ports.camera_probe_without_cameras PROPERTIES ENVIRONMENT "LIBCAMERA_LOG_LEVELS=*:ERROR" TIMEOUT 60)
endif()
