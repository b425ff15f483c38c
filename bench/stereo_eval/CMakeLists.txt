# stereo_eval DATA_DIR: beeline vs OpenCV StereoBM on the real stereo pairs
# (markdown tables). Needs OpenCV (calib3d) and stb; skipped without OpenCV.
# Run: stereo_eval ${BEELINE_DATA_DIR}, or the `stereo_eval_run` target.
find_package(OpenCV QUIET COMPONENTS core imgproc calib3d)
if(NOT OpenCV_FOUND)
  message(STATUS "beeline stereo_eval: OpenCV not found, not built")
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(stereo_eval stereo_eval.cpp)
target_compile_features(stereo_eval PRIVATE cxx_std_17)
target_link_libraries(stereo_eval PRIVATE beeline::beeline PkgConfig::STB ${OpenCV_LIBS})
# OpenCV's headers are not held to our warnings.
target_include_directories(stereo_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The evaluation routine shared with the data tests.
target_include_directories(stereo_eval PRIVATE ${PROJECT_SOURCE_DIR}/tests/data)
target_compile_options(stereo_eval PRIVATE ${BEELINE_WARNINGS})

if(BEELINE_DATA_DIR AND EXISTS "${BEELINE_DATA_DIR}/stereo")
  add_custom_target(stereo_eval_run
    COMMAND $<TARGET_FILE:stereo_eval> ${BEELINE_DATA_DIR}
    DEPENDS stereo_eval
    USES_TERMINAL
    COMMENT "beeline vs StereoBM on ${BEELINE_DATA_DIR}/stereo"
    VERBATIM)
endif()
