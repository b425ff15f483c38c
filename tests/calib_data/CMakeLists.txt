# The calibration readers on real files in BEELINE_DATA_DIR/calib (a Kalibr
# camchain and a Basalt kb4 calibration). They are not ours to redistribute:
# read at run time from BEELINE_DATA_DIR (compiled in as the default; the
# environment variable BEELINE_DATA_DIR overrides it), never copied into the tree.
add_executable(beeline_calib_data_tests calib_data_test.cpp)
target_link_libraries(beeline_calib_data_tests PRIVATE beeline::beeline GTest::gtest GTest::gtest_main
                      yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
target_compile_options(beeline_calib_data_tests PRIVATE ${BEELINE_WARNINGS})
target_compile_definitions(beeline_calib_data_tests PRIVATE "BEELINE_DATA_DIR=\"${BEELINE_DATA_DIR}\"")
gtest_discover_tests(beeline_calib_data_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS data)
