# beeline-flight: cameras (ports/libcamera) or --replay -> pipeline -> controller -> servos (ports/pwm).
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(beeline_flight flight.cpp)
set_target_properties(beeline_flight PROPERTIES OUTPUT_NAME beeline-flight)
target_compile_features(beeline_flight PRIVATE cxx_std_17)
target_link_libraries(beeline_flight PRIVATE beeline::beeline beeline_pwm CLI11::CLI11 PkgConfig::STB)
target_compile_options(beeline_flight PRIVATE ${BEELINE_WARNINGS})
if(TARGET beeline_libcamera)
  target_sources(beeline_flight PRIVATE camera_source.cpp)
  target_link_libraries(beeline_flight PRIVATE beeline_libcamera)
else()
  target_sources(beeline_flight PRIVATE no_camera_source.cpp)
  message(STATUS "beeline-flight: built without libcamera (only --replay)")
endif()
# --rig: the rig file readers of io/calibration.hpp.
find_package(yaml-cpp QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(tinyxml2 QUIET)
if(yaml-cpp_FOUND AND nlohmann_json_FOUND AND tinyxml2_FOUND)
  target_link_libraries(beeline_flight PRIVATE yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
  target_compile_definitions(beeline_flight PRIVATE BEELINE_FLIGHT_HAVE_RIG_IO=1)
else()
  target_compile_definitions(beeline_flight PRIVATE BEELINE_FLIGHT_HAVE_RIG_IO=0)
endif()

# The integration test: rendered frame pairs replayed through the whole
# application against a fake sysfs PWM tree; it asserts on the pulse widths.
# A cross build runs it under the emulator, and the test starts the
# application through the emulator too (BEELINE_FLIGHT_LAUNCHER).
if(BEELINE_BUILD_TESTS AND (NOT CMAKE_CROSSCOMPILING OR CMAKE_CROSSCOMPILING_EMULATOR))
  include(${PROJECT_SOURCE_DIR}/cmake/BeelineGoogleTest.cmake)
  include(GoogleTest)
  find_package(Threads REQUIRED)
  add_executable(beeline_flight_tests tests/flight_replay_test.cpp)
  target_link_libraries(beeline_flight_tests PRIVATE beeline::beeline GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(beeline_flight_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(beeline_flight_tests PRIVATE ${BEELINE_WARNINGS})
  target_compile_definitions(beeline_flight_tests PRIVATE "BEELINE_FLIGHT_EXE=\"$<TARGET_FILE:beeline_flight>\""
                             "BEELINE_FLIGHT_HAS_CAMERAS=$<BOOL:$<TARGET_EXISTS:beeline_libcamera>>")
  set(_launcher "")
  if(CMAKE_CROSSCOMPILING)
    string(JOIN " " _launcher ${CMAKE_CROSSCOMPILING_EMULATOR})
  endif()
  target_compile_definitions(beeline_flight_tests PRIVATE "BEELINE_FLIGHT_LAUNCHER=\"${_launcher}\"")
  add_dependencies(beeline_flight_tests beeline_flight)
  gtest_discover_tests(beeline_flight_tests TEST_PREFIX "flight." DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "LIBCAMERA_LOG_LEVELS=*:ERROR" TIMEOUT 300)
endif()
