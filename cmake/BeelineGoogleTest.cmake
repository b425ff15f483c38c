# GoogleTest for the tests of tests/ and ports/. Cross builds
# (cmake/toolchains/*) find no GoogleTest for the target: build it from
# Debian's sources (libgtest-dev) with the cross compiler.
if(CMAKE_CROSSCOMPILING AND NOT TARGET GTest::gtest)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND AND EXISTS /usr/src/googletest/CMakeLists.txt)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
    if(NOT TARGET GTest::gtest)  # googletest 1.12 defines these aliases itself
      add_library(GTest::gtest ALIAS gtest)
      add_library(GTest::gtest_main ALIAS gtest_main)
    endif()
    message(STATUS "beeline tests: GoogleTest built from /usr/src/googletest for ${CMAKE_SYSTEM_PROCESSOR}")
  endif()
endif()
if(NOT TARGET GTest::gtest)
  find_package(GTest REQUIRED)
endif()
