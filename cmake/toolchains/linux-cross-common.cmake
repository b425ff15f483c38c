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

# The board ports and beeline-flight link libcamera, yaml-cpp, tinyxml2 and stb,
# which the cross compiler's /usr/<triple> lacks: BEELINE_CROSS_SYSROOT names a
# folder of the target's Debian packages unpacked by cmake/cross-sysroot.sh
# (the cross-aarch64-ports preset). Its packages are found after /usr/<triple>,
# the linker follows their dependencies there, and the emulator loads them from
# there (BEELINE_CROSS_EMULATOR_ENV, used by the per-target toolchain files).
set(BEELINE_CROSS_SYSROOT "" CACHE PATH "Target package sysroot (cmake/cross-sysroot.sh); empty: none")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES BEELINE_CROSS_SYSROOT)
set(BEELINE_CROSS_EMULATOR_ENV "")
if(BEELINE_CROSS_SYSROOT)
  if(NOT EXISTS "${BEELINE_CROSS_SYSROOT}/usr/lib/${BEELINE_CROSS_TRIPLE}")
    message(FATAL_ERROR "BEELINE_CROSS_SYSROOT=${BEELINE_CROSS_SYSROOT} has no usr/lib/${BEELINE_CROSS_TRIPLE}: "
                        "run sh cmake/cross-sysroot.sh ${BEELINE_CROSS_SYSROOT}")
  endif()
  list(APPEND CMAKE_FIND_ROOT_PATH "${BEELINE_CROSS_SYSROOT}")
  set(_beeline_sysroot_libs "${BEELINE_CROSS_SYSROOT}/usr/lib/${BEELINE_CROSS_TRIPLE}:${BEELINE_CROSS_SYSROOT}/lib/${BEELINE_CROSS_TRIPLE}")
  set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_beeline_sysroot_libs}")
  set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_beeline_sysroot_libs}")
  set(ENV{PKG_CONFIG_LIBDIR}
      "${BEELINE_CROSS_SYSROOT}/usr/lib/${BEELINE_CROSS_TRIPLE}/pkgconfig:${BEELINE_CROSS_SYSROOT}/usr/share/pkgconfig")
  set(ENV{PKG_CONFIG_SYSROOT_DIR} "${BEELINE_CROSS_SYSROOT}")
  set(BEELINE_CROSS_EMULATOR_ENV -E "LD_LIBRARY_PATH=${_beeline_sysroot_libs}")
endif()
