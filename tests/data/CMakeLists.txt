# Accuracy on the real stereo pairs in BEELINE_DATA_DIR (Middlebury, KITTI).
# The data are not ours to redistribute: they are read from BEELINE_DATA_DIR
# at run time (compiled in as the default; the environment variable
# BEELINE_DATA_DIR overrides it), never copied into the tree.
find_package(PkgConfig REQUIRED)
# Debian's libstb-dev: headers plus libstb.a, which holds the implementations.
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_executable(beeline_data_tests middlebury_test.cpp)
target_link_libraries(beeline_data_tests PRIVATE beeline::beeline GTest::gtest GTest::gtest_main PkgConfig::STB)
target_compile_options(beeline_data_tests PRIVATE ${BEELINE_WARNINGS})
target_include_directories(beeline_data_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(beeline_data_tests PRIVATE "BEELINE_DATA_DIR=\"${BEELINE_DATA_DIR}\"")
gtest_discover_tests(beeline_data_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS data)
