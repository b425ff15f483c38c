# Shared by the Linux cross toolchains (aarch64-linux-gnu.cmake,
# armv7-linux-gnueabihf.cmake): Debian's multiarch cross layout, with the
# target's libraries and headers under /usr/<triple>.
set(CMAKE_FIND_ROOT_PATH /usr/${BEELINE_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and architecture-independent: the host's copy
# (libeigen3-dev) serves the target too. Nothing else of the host's is used,
# so the desktop peers (OpenCV, yaml-cpp, NLopt, stb, ...) are not found and
# the tests that need them are left out (tests/CMakeLists.txt).
if(EXISTS /usr/share/eigen3/cmake/Eigen3Config.cmake)
  set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen (header-only, from the host)")
endif()

# pkg-config must not hand out the host's .pc files.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${BEELINE_CROSS_TRIPLE}/pkgconfig:/usr/${BEELINE_CROSS_TRIPLE}/lib/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
