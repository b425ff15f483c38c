# Benchmarks: Google Benchmark timings of each kernel at the reference
# configuration, with the OpenCV peers when OpenCV is found, and a tiny
# executable for callgrind instruction counts.
#
#   cmake --preset bench && cmake --build --preset bench -j2
#   build/bench/bench/beeline_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
# Cross builds (cmake/toolchains/*): only beeline_frame_once and
# beeline_fit_once, whose instructions are counted under qemu-user
# (tools/qemu-insn-count); no Google Benchmark or OpenCV for the target.
# beeline_fit_once: the plane fit's accumulation pass N times (fit_once.cpp).
if(CMAKE_CROSSCOMPILING)
  find_package(Eigen3 3.3 REQUIRED CONFIG NO_MODULE)
  add_executable(beeline_frame_once frame_once.cpp)
  target_link_libraries(beeline_frame_once PRIVATE beeline::beeline Eigen3::Eigen)
  target_compile_options(beeline_frame_once PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow -g)
  add_executable(beeline_fit_once fit_once.cpp)
  target_link_libraries(beeline_fit_once PRIVATE beeline::beeline)
  target_include_directories(beeline_fit_once PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # plane_synth.hpp
  target_compile_options(beeline_fit_once PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow -g)
  return()
endif()

find_package(benchmark REQUIRED)
find_package(OpenCV QUIET COMPONENTS core imgproc calib3d)

# The scene renderer and table generation use Eigen (generate.hpp needs it).
find_package(Eigen3 3.3 REQUIRED CONFIG NO_MODULE)

# Held to -Wall -Wextra and the project's stricter warnings, without -Werror
# (a benchmark must not stop building on a new compiler's warning).
set(BEELINE_BENCH_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow)

add_executable(beeline_bench beeline_bench.cpp)
target_link_libraries(beeline_bench PRIVATE beeline::beeline Eigen3::Eigen benchmark::benchmark)
target_compile_options(beeline_bench PRIVATE ${BEELINE_BENCH_WARNINGS})
if(OpenCV_FOUND)
  target_include_directories(beeline_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(beeline_bench PRIVATE ${OpenCV_LIBS})
  target_compile_definitions(beeline_bench PRIVATE BEELINE_BENCH_HAVE_OPENCV=1)
  message(STATUS "beeline bench: OpenCV ${OpenCV_VERSION} peers included")
else()
  target_compile_definitions(beeline_bench PRIVATE BEELINE_BENCH_HAVE_OPENCV=0)
  message(STATUS "beeline bench: OpenCV not found, timing beeline kernels only")
endif()

# One reference frame through our stages N times, for callgrind (no Google Benchmark).
add_executable(beeline_frame_once frame_once.cpp)
target_link_libraries(beeline_frame_once PRIVATE beeline::beeline Eigen3::Eigen)
target_compile_options(beeline_frame_once PRIVATE ${BEELINE_BENCH_WARNINGS} -g)

# The plane fit's accumulation pass N times, for callgrind (no Google Benchmark).
add_executable(beeline_fit_once fit_once.cpp)
target_link_libraries(beeline_fit_once PRIVATE beeline::beeline)
target_include_directories(beeline_fit_once PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # plane_synth.hpp
target_compile_options(beeline_fit_once PRIVATE ${BEELINE_BENCH_WARNINGS} -g)

# The plane fits against the chapter's BOBYQA (NLopt: a bench-only dependency, Debian libnlopt-cxx-dev).
find_package(NLopt CONFIG QUIET)
if(NLopt_FOUND)
  add_executable(beeline_fit_bench fit_bench.cpp)
  target_link_libraries(beeline_fit_bench PRIVATE beeline::beeline benchmark::benchmark ${NLOPT_LIBRARIES})
  target_include_directories(beeline_fit_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # plane_synth.hpp
  target_compile_options(beeline_fit_bench PRIVATE ${BEELINE_BENCH_WARNINGS})
else()
  message(STATUS "beeline bench: NLopt not found, beeline_fit_bench (closed form vs BOBYQA) not built")
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stereo_eval/CMakeLists.txt)
  add_subdirectory(stereo_eval)
endif()
