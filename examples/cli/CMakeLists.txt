# The beeline command line (desktop): CLI11 for the options, stb for images.
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's libstb-dev: headers plus libstb.a, which holds the implementations.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(beeline_cli beeline.cpp cmd_fit.cpp)
target_sources(beeline_cli PRIVATE cmd_render.cpp)
set_target_properties(beeline_cli PROPERTIES OUTPUT_NAME beeline)
target_compile_features(beeline_cli PRIVATE cxx_std_17)
target_link_libraries(beeline_cli PRIVATE beeline::beeline CLI11::CLI11 PkgConfig::STB)
target_compile_options(beeline_cli PRIVATE ${BEELINE_WARNINGS})

# `cmake --build --preset demo`: a synthetic coaxial pair of the reference
# size (200 x 288) with a 3.3 px shift, matched against its truth.
set(_demo ${CMAKE_BINARY_DIR}/demo)
add_custom_target(demo
  COMMAND $<TARGET_FILE:beeline_cli> synth-pair ${_demo} --width 200 --height 288 --shift 3.3
  COMMAND $<TARGET_FILE:beeline_cli> match ${_demo}/front.png ${_demo}/rear.png --axis y
          -o ${_demo}/disparity.pfm --png ${_demo}/disparity.png --truth ${_demo}/truth.pfm
  DEPENDS beeline_cli
  USES_TERMINAL
  COMMENT "beeline demo: synthetic pair with a 3.3 px shift, in ${_demo}"
  VERBATIM)
