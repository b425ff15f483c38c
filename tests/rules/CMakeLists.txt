# The core's rules, each proven by a test:
#  - every core header compiles on its own, as C++17 and C++20, with g++ and
#    clang, under the project's warnings and -fno-exceptions -fno-rtti;
#  - no heap allocation happens while the kernels run;
#  - the core's source uses no heap, exceptions, RTTI or iostream;
#  - an installed package works from find_package().
set(BEELINE_INCLUDE_DIR ${PROJECT_SOURCE_DIR}/include)
find_package(Eigen3 3.3 CONFIG QUIET NO_MODULE)
set(_eigen_inc "")
if(Eigen3_FOUND)
  get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
endif()

find_program(BEELINE_GXX NAMES g++-12 g++)
find_program(BEELINE_CLANGXX NAMES clang++-14 clang++)
if(CMAKE_CROSSCOMPILING)
  # Cross builds: the host compilers' checks are the host build's; here the
  # headers compile alone with the cross compiler and the target's flags (so
  # the NEON code, empty on x86, is held to the rules too), and the consumer
  # test (a host install and run) is left out.
  separate_arguments(_target_flags UNIX_COMMAND "${CMAKE_CXX_FLAGS}")
  set(BEELINE_GXX "")
  set(BEELINE_CLANGXX "")
  add_test(NAME rules.headers_compile.cross.cxx17
    COMMAND ${CMAKE_COMMAND}
      "-DCOMPILER=${CMAKE_CXX_COMPILER};${_target_flags}" -DSTD=17
      -DINCLUDE_DIR=${BEELINE_INCLUDE_DIR} "-DEXTRA_INCLUDES=${_eigen_inc}"
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/headers_cross_17
      -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_headers.cmake)
endif()
foreach(compiler IN ITEMS GXX CLANGXX)
  if(NOT BEELINE_${compiler})
    message(STATUS "beeline rules: no ${compiler} found, its compile tests are not registered")
    continue()
  endif()
  string(TOLOWER ${compiler} cname)
  foreach(std IN ITEMS 17 20)
    add_test(NAME rules.headers_compile.${cname}.cxx${std}
      COMMAND ${CMAKE_COMMAND}
        -DCOMPILER=${BEELINE_${compiler}} -DSTD=${std}
        -DINCLUDE_DIR=${BEELINE_INCLUDE_DIR} "-DEXTRA_INCLUDES=${_eigen_inc}"
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/headers_${cname}_${std}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_headers.cmake)
  endforeach()
endforeach()

# The geometry stage's float path compiles without double promotion (firmware is single precision).
foreach(compiler IN ITEMS GXX CLANGXX)
  if(BEELINE_${compiler})
    string(TOLOWER ${compiler} cname)
    add_test(NAME rules.geometry_float_path.${cname}
      COMMAND ${BEELINE_${compiler}} -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Wconversion -Wshadow
        -Wdouble-promotion -Wfloat-conversion -Werror -fno-exceptions -fno-rtti -I${BEELINE_INCLUDE_DIR}
        ${CMAKE_CURRENT_SOURCE_DIR}/geometry_float_path.cpp)
  endif()
endforeach()

# The flight controller's float path: no double promotion; with g++ also every
# unsuffixed literal single precision (clang has no -fsingle-precision-constant).
foreach(compiler IN ITEMS GXX CLANGXX)
  if(BEELINE_${compiler})
    string(TOLOWER ${compiler} cname)
    set(_spc "")
    if(compiler STREQUAL "GXX")
      set(_spc -fsingle-precision-constant)
    endif()
    add_test(NAME rules.control_float_path.${cname}
      COMMAND ${BEELINE_${compiler}} -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Wconversion -Wshadow
        -Wdouble-promotion -Wfloat-conversion ${_spc} -Werror -fno-exceptions -fno-rtti
        -I${BEELINE_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/control_float_path.cpp)
  endif()
endforeach()

add_test(NAME rules.no_forbidden_constructs
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${BEELINE_INCLUDE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/forbidden_constructs.cmake)

# The kernels, built without exceptions and RTTI, with every allocation counted.
add_executable(beeline_noalloc_test no_allocation_test.cpp)
target_link_libraries(beeline_noalloc_test PRIVATE beeline::beeline)
target_compile_options(beeline_noalloc_test PRIVATE ${BEELINE_WARNINGS} -fno-exceptions -fno-rtti)
add_test(NAME rules.no_allocation_in_kernels COMMAND beeline_noalloc_test)

# Install to a scratch prefix, then build and run a consumer against it.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
add_test(NAME rules.installed_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/../consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer.cmake)
set_tests_properties(rules.installed_package_consumer PROPERTIES TIMEOUT 300)
