/* Preloaded into the arm64 skein-agent under qemu-user only (tests/packaging/arm64_qemu.sh).
 * Debian 12's qemu-aarch64-static (7.2) does not translate setsockopt(IPPROTO_IP,
 * IP_MULTICAST_IF) and fails it with ENOPROTOOPT. Fast DDS 2.9 sets that option on every UDP
 * output socket and drops a socket whose option fails, so the emulated agent could send nothing
 * unicast: it was discovered, but never completed endpoint discovery. This shim reports success
 * for that one failure, so the kernel's default interface sends multicast; a real arm64 host
 * needs no shim. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>

typedef int (*SetSockOpt)(int, int, int, const void*, socklen_t);

int setsockopt(int fd, int level, int name, const void* value, socklen_t length) {
  static SetSockOpt real = 0;
  if (real == 0) real = (SetSockOpt)dlsym(RTLD_NEXT, "setsockopt");
  const int result = real(fd, level, name, value, length);
  if (result != 0 && errno == ENOPROTOOPT && level == IPPROTO_IP && name == IP_MULTICAST_IF) {
    return 0;
  }
  return result;
}
