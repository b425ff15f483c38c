# libFuzzer harnesses (clang only): one executable per reader of outside data
# and per kernel entry point, built with -fsanitize=fuzzer,address,undefined.
# tests/fuzz/run.sh runs each for a bounded time; the CTest tests here replay
# each seed corpus once (a regression run).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BEELINE_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(cmake --preset fuzz)")
endif()

set(BEELINE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

find_package(Eigen3 3.3 REQUIRED CONFIG NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB_HEADERS REQUIRED stb)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyxml2 REQUIRED)

# stb's decoders, instrumented (coverage, sanitizers); not held to our warnings.
add_library(beeline_fuzz_stb STATIC stb_impl.cpp)
target_include_directories(beeline_fuzz_stb SYSTEM PUBLIC ${STB_HEADERS_INCLUDE_DIRS})
target_compile_options(beeline_fuzz_stb PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                       -w)

set(BEELINE_FUZZERS fuzz_image_io fuzz_pfm fuzz_rig fuzz_basalt fuzz_opencv_fisheye fuzz_remap fuzz_scharr fuzz_sad
                    fuzz_plane_fit)
foreach(name IN LISTS BEELINE_FUZZERS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE beeline::beeline)
  # Harness code indexes with int freely: sign conversions are not held against it.
  target_compile_options(${name} PRIVATE ${BEELINE_FUZZ_FLAGS} ${BEELINE_WARNINGS} -Wno-sign-conversion)
  target_link_options(${name} PRIVATE ${BEELINE_FUZZ_FLAGS})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  # Replays every seed once: fails on any crash, leak or sanitizer report.
  add_test(NAME ${name}_corpus
           COMMAND sh -c "exec \"$0\" -runs=1 \"$1\"/*" $<TARGET_FILE:${name}> ${corpus})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 120
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endforeach()
target_link_libraries(fuzz_image_io PRIVATE beeline_fuzz_stb)
foreach(name fuzz_rig fuzz_basalt fuzz_opencv_fisheye)
  target_link_libraries(${name} PRIVATE yaml-cpp nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
endforeach()
