# Cross-compilation to 64-bit ARM Linux (the robot's target) with Debian's
# g++-aarch64-linux-gnu; tests run under qemu-aarch64 (Debian qemu-user).
#
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchain/aarch64-linux-gnu.cmake \
#         -DPRESCIENT_ARM64_SYSROOT=build-aarch64/sysroot \
#         -DPRESCIENT_HOST_TOOLS=OFF -DPRESCIENT_BENCHMARKS=OFF
#
# PRESCIENT_ARM64_SYSROOT: the folder toolchain/prepare-arm64-sysroot.sh filled
# with the arm64 FCL / libccd / octomap / Eigen packages (default: the
# environment variable of the same name, else <source>/build-aarch64/sysroot).
# The C library and libstdc++ come from the cross toolchain itself
# (/usr/aarch64-linux-gnu), so that folder is not a full sysroot and is not
# passed as CMAKE_SYSROOT; it is a find root instead.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(PRESCIENT_TARGET_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${PRESCIENT_TARGET_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${PRESCIENT_TARGET_TRIPLE}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${PRESCIENT_TARGET_TRIPLE})

# Debian 12's aarch64-linux-gnu-g++ 12.2 crashes (internal compiler error in
# vect_transform_reduction, tree-vect-loop.cc:7457) at -O3 on the QP's
# ActiveSetQp<6,2,4>::finish (include/prescient/qp/active_set_qp.hpp) in the
# loop vectorizer; the x86-64 g++ 12.2 compiles the same code. Turning off only
# loop vectorization avoids the crashing pass; SLP vectorization and Eigen's
# explicit NEON kernels stay on. Configure a fresh build folder with
# -DPRESCIENT_AARCH64_LOOP_VECTORIZE=ON to re-enable it with a fixed compiler
# (the flag lands in the cached CMAKE_CXX_FLAGS at the first configure).
option(PRESCIENT_AARCH64_LOOP_VECTORIZE "Allow GCC loop vectorization on aarch64" OFF)
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PRESCIENT_AARCH64_LOOP_VECTORIZE)
if(NOT PRESCIENT_AARCH64_LOOP_VECTORIZE)
  set(CMAKE_C_FLAGS_INIT "-fno-tree-loop-vectorize")
  set(CMAKE_CXX_FLAGS_INIT "-fno-tree-loop-vectorize")
endif()

if(NOT PRESCIENT_ARM64_SYSROOT)
  if(DEFINED ENV{PRESCIENT_ARM64_SYSROOT})
    set(PRESCIENT_ARM64_SYSROOT "$ENV{PRESCIENT_ARM64_SYSROOT}")
  else()
    get_filename_component(PRESCIENT_ARM64_SYSROOT
      "${CMAKE_CURRENT_LIST_DIR}/../build-aarch64/sysroot" ABSOLUTE)
  endif()
endif()
get_filename_component(PRESCIENT_ARM64_SYSROOT "${PRESCIENT_ARM64_SYSROOT}" ABSOLUTE)
set(PRESCIENT_ARM64_SYSROOT "${PRESCIENT_ARM64_SYSROOT}" CACHE PATH
  "Folder with the unpacked arm64 packages (toolchain/prepare-arm64-sysroot.sh)")
# try_compile() projects re-read this file: hand them the same folder.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PRESCIENT_ARM64_SYSROOT)

set(PRESCIENT_CROSS_ROOT /usr/${PRESCIENT_TARGET_TRIPLE})
set(CMAKE_FIND_ROOT_PATH ${PRESCIENT_ARM64_SYSROOT} ${PRESCIENT_CROSS_ROOT})
# Programs run on the build host; libraries, headers and packages must be the
# target's (never the host's amd64 ones).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Run target programs (ctest, and any build step that executes a target
# binary) under user-mode QEMU: -L gives the target's loader and libc, -E sets
# the guest's library path to the sysroot's shared libraries (FCL, libccd,
# octomap) without touching the host qemu process's own environment. Every
# other variable of the environment (e.g. PRESCIENT_SHARED_DIR) passes through.
find_program(PRESCIENT_QEMU_AARCH64 qemu-aarch64)
if(PRESCIENT_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR
    ${PRESCIENT_QEMU_AARCH64} -L ${PRESCIENT_CROSS_ROOT}
    -E LD_LIBRARY_PATH=${PRESCIENT_ARM64_SYSROOT}/usr/lib/${PRESCIENT_TARGET_TRIPLE})
endif()

# pkg-config (pkg_check_modules) must see the target's .pc files only, with
# their /usr paths re-rooted into the sysroot.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${PRESCIENT_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
  "${PRESCIENT_ARM64_SYSROOT}/usr/lib/${PRESCIENT_TARGET_TRIPLE}/pkgconfig:${PRESCIENT_ARM64_SYSROOT}/usr/share/pkgconfig")
