# SPDX-License-Identifier: BSD-3-Clause
# Cross compiling for 64-bit Arm Linux with Debian's cross toolchain (g++-aarch64-linux-gnu) and
# the arm64 packages of the dependencies (multiarch: dpkg --add-architecture arm64); programs
# built here (the tests, GoogleTest's discovery) run under qemu-user. tests/aarch64_build.sh.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
# Headers and CMake packages come from the multiarch folders; programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
