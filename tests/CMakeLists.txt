include(${PROJECT_SOURCE_DIR}/cmake/BeelineGoogleTest.cmake)
find_package(OpenCV QUIET COMPONENTS core imgproc calib3d)
include(GoogleTest)

# One executable for the unit tests: every tests/*_test.cpp is part of it.
file(GLOB BEELINE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(CMAKE_CROSSCOMPILING)
  # Cross builds (ARM Linux under qemu-user) leave out the desktop-side tests:
  # those of io/ and sim/ that need the desktop peers (yaml-cpp, tinyxml2,
  # NLopt, stb: not installed for the target) and the rendered end-to-end and
  # closed-loop runs, minutes each under emulation; the host runs them all.
  set(BEELINE_CROSS_LEFT_OUT calibration image_io stereo_align render ground_plane_noise closed_loop)
  if(CMAKE_SIZEOF_VOID_P EQUAL 4)
    list(APPEND BEELINE_CROSS_LEFT_OUT fixed_point_bounds)  # exact references in __int128: 64-bit targets only
  endif()
  list(JOIN BEELINE_CROSS_LEFT_OUT "|" _left_out)
  list(FILTER BEELINE_UNIT_TESTS EXCLUDE REGEX "/(${_left_out})_test\\.cpp$")
  message(STATUS "beeline tests: cross build without ${BEELINE_CROSS_LEFT_OUT}")
endif()
add_executable(beeline_tests ${BEELINE_UNIT_TESTS})
target_link_libraries(beeline_tests PRIVATE beeline::beeline GTest::gtest GTest::gtest_main)
target_compile_options(beeline_tests PRIVATE ${BEELINE_WARNINGS})
target_include_directories(beeline_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(OpenCV_FOUND)
  # OpenCV is a peer for cross-checks only; its headers are not held to our warnings.
  target_include_directories(beeline_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(beeline_tests PRIVATE ${OpenCV_LIBS})
  target_compile_definitions(beeline_tests PRIVATE BEELINE_HAVE_OPENCV=1)
  message(STATUS "beeline tests: cross-checks against OpenCV ${OpenCV_VERSION}")
else()
  message(STATUS "beeline tests: OpenCV not found, cross-checks use stored reference values")
endif()
# stb (Debian libstb-dev, implementations in libstb.a) for the io/ tests.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(STB QUIET IMPORTED_TARGET stb)
endif()
if(STB_FOUND)
  target_link_libraries(beeline_tests PRIVATE PkgConfig::STB)
  target_compile_definitions(beeline_tests PRIVATE BEELINE_HAVE_STB=1)
endif()
# Calibration files (io/calibration.hpp): Debian's libyaml-cpp-dev, nlohmann-json3-dev, libtinyxml2-dev.
find_package(yaml-cpp QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(tinyxml2 QUIET)
if(yaml-cpp_FOUND AND nlohmann_json_FOUND AND tinyxml2_FOUND)
  set(BEELINE_HAVE_CALIBRATION_IO ON)
  target_link_libraries(beeline_tests PRIVATE yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
  target_compile_definitions(beeline_tests PRIVATE BEELINE_HAVE_CALIBRATION_IO=1
                             "BEELINE_EXAMPLE_RIG=\"${PROJECT_SOURCE_DIR}/examples/rigs/reference.yaml\"")
else()
  message(STATUS "beeline tests: yaml-cpp, nlohmann_json or tinyxml2 not found, calibration tests not built")
endif()
# Stereo alignment (io/stereo_align.hpp): NLopt's BOBYQA, Debian libnlopt-cxx-dev.
find_package(NLopt CONFIG QUIET)
if(NLopt_FOUND)
  target_link_libraries(beeline_tests PRIVATE ${NLOPT_LIBRARIES})
  target_compile_definitions(beeline_tests PRIVATE BEELINE_HAVE_NLOPT=1)
else()
  message(STATUS "beeline tests: NLopt not found (libnlopt-cxx-dev), the stereo alignment tests are not built")
endif()
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  # Under qemu-user the accuracy studies (supersampled references, 240 random
  # poses) take 2 to 10 minutes each (ARM floating point is emulated in
  # software); they run on the host. Every kernel's unit tests (remap, Scharr,
  # SAD and its SIMD backends, pipeline, geometry, plane fits, RANSAC,
  # clearance) run on the target.
  set(BEELINE_EMULATED_SKIP "RemapAntiAliasing.*:PlaneFitAccuracy.*"
      CACHE STRING "gtest filter of the tests left out of emulated runs (cross builds)")
  gtest_discover_tests(beeline_tests DISCOVERY_TIMEOUT 120 TEST_FILTER "-${BEELINE_EMULATED_SKIP}"
                       PROPERTIES LABELS emulated)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _emulator)
  message(STATUS "beeline tests: run under ${_emulator}, without ${BEELINE_EMULATED_SKIP}")
else()
  gtest_discover_tests(beeline_tests DISCOVERY_TIMEOUT 60)
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/rules")
  add_subdirectory(rules)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli")
  add_subdirectory(cli)
endif()
if(BEELINE_DATA_DIR AND EXISTS "${BEELINE_DATA_DIR}/stereo" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/data")
  message(STATUS "beeline tests: real datasets found in ${BEELINE_DATA_DIR}")
  add_subdirectory(data)
else()
  message(STATUS "beeline tests: no real datasets (BEELINE_DATA_DIR), their tests are not registered")
endif()
if(BEELINE_DATA_DIR AND EXISTS "${BEELINE_DATA_DIR}/calib" AND BEELINE_HAVE_CALIBRATION_IO AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/calib_data")
  add_subdirectory(calib_data)
endif()
