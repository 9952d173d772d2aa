# Cross-compiles skein for arm64 (aarch64) companion computers with Debian's g++-aarch64-linux-gnu.
# The arm64 libraries come from a sysroot (-DSKEIN_ARM64_SYSROOT=DIR, e.g. the one
# tests/packaging/arm64_qemu.sh makes) or, without one, from multiarch :arm64 -dev packages on the
# host. fastddsgen and the other build tools run on the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(SKEIN_ARM64_SYSROOT "$ENV{SKEIN_ARM64_SYSROOT}" CACHE PATH
  "an arm64 Debian root holding the -dev packages (empty: multiarch :arm64 packages on the host)")
# try_compile projects read this file again and need the sysroot too.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES SKEIN_ARM64_SYSROOT)

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
if(SKEIN_ARM64_SYSROOT)
  set(CMAKE_SYSROOT ${SKEIN_ARM64_SYSROOT})
  set(CMAKE_FIND_ROOT_PATH ${SKEIN_ARM64_SYSROOT})
  set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
  set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
  set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
  # pkg-config (libusb for the Crazyflie radio) looks in the sysroot only.
  set(ENV{PKG_CONFIG_SYSROOT_DIR} ${SKEIN_ARM64_SYSROOT})
  set(ENV{PKG_CONFIG_LIBDIR}
    "${SKEIN_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${SKEIN_ARM64_SYSROOT}/usr/share/pkgconfig")
  set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L ${SKEIN_ARM64_SYSROOT})
else()
  set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
  set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L /usr/aarch64-linux-gnu)
endif()
