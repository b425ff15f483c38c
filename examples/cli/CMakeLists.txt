# The beeline command line (desktop): CLI11 for the options, stb for images.
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's libstb-dev: headers plus libstb.a, which holds the implementations.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(beeline_cli beeline.cpp cmd_fit.cpp)
target_sources(beeline_cli PRIVATE cmd_render.cpp cmd_demo.cpp cmd_fly.cpp)
find_package(Threads REQUIRED)
set_target_properties(beeline_cli PROPERTIES OUTPUT_NAME beeline)
target_compile_features(beeline_cli PRIVATE cxx_std_17)
target_link_libraries(beeline_cli PRIVATE beeline::beeline CLI11::CLI11 PkgConfig::STB Threads::Threads)
target_compile_options(beeline_cli PRIVATE ${BEELINE_WARNINGS})
# calibrate-stereo (cmd_calibrate.cpp), run and tables: NLopt's BOBYQA (Debian libnlopt-cxx-dev) and the rig file
# libraries of io/calibration.hpp; without them the subcommand is left out.
find_package(NLopt CONFIG QUIET)
find_package(yaml-cpp QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(tinyxml2 QUIET)
if(NLopt_FOUND AND yaml-cpp_FOUND AND nlohmann_json_FOUND AND tinyxml2_FOUND)
  target_sources(beeline_cli PRIVATE cmd_calibrate.cpp cmd_run.cpp cmd_tables.cpp)
  target_link_libraries(beeline_cli PRIVATE ${NLOPT_LIBRARIES} yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
  target_compile_definitions(beeline_cli PRIVATE BEELINE_HAVE_CALIBRATE=1)
  set_property(GLOBAL PROPERTY BEELINE_HAVE_TABLES_CMD ON)  # `beeline tables` (examples/firmware, tests/cli)
else()
  message(STATUS "beeline CLI: NLopt (libnlopt-cxx-dev), yaml-cpp, nlohmann_json or tinyxml2 not found, "
                 "calibrate-stereo not built")
endif()

# `cmake --build --preset demo`: the synthetic coaxial world flown along the
# scripted path with the embedded pipeline on every frame (beeline demo); the
# CSV, plots, overlay and summary land in ${CMAKE_BINARY_DIR}/demo. (The
# synth-pair + match pair it ran before is the CLI test cli_synth_y/cli_match_y.)
set(_demo ${CMAKE_BINARY_DIR}/demo)
add_custom_target(demo
  COMMAND $<TARGET_FILE:beeline_cli> demo -o ${_demo}
  DEPENDS beeline_cli
  USES_TERMINAL
  COMMENT "beeline demo: scripted flight through the synthetic world, outputs in ${_demo}"
  VERBATIM)
