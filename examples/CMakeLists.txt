if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt")
  add_subdirectory(cli)
endif()
# beeline-flight (examples/flight): needs the Linux ports (BEELINE_BUILD_PORTS).
if(BEELINE_BUILD_PORTS AND TARGET beeline_pwm AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/flight/CMakeLists.txt")
  add_subdirectory(flight)
endif()
