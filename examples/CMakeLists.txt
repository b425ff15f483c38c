if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt")
  add_subdirectory(cli)
endif()
# The Cortex-M firmware's host side (generated tables, test frames, host
# twins): needs the CLI's `tables` (built with the rig file libraries).
get_property(_have_tables GLOBAL PROPERTY BEELINE_HAVE_TABLES_CMD)
if(_have_tables)
  add_subdirectory(firmware)
endif()
# beeline-flight (examples/flight): needs the Linux ports (BEELINE_BUILD_PORTS).
if(BEELINE_BUILD_PORTS AND TARGET beeline_pwm AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/flight/CMakeLists.txt")
  add_subdirectory(flight)
endif()
