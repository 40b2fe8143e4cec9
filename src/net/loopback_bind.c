/* libdr_loopback.so: an LD_PRELOAD shim that makes a socket bound to "all interfaces" listen on the
 * ROS_IP address instead (ROS_HOSTNAME=localhost without ROS_IP: 127.0.0.1 / ::1).
 *
 * Why: with ROS_IP=127.0.0.1 the master, rospy and roscpp's TCPROS servers listen on loopback, but
 * roscpp 1.15's XML-RPC server (one per C++ node, rosout included) always binds INADDR_ANY, and ROS 1
 * has no authentication: anyone who reaches that port can look up and publish to the node
 * (docs/design.md "Network exposure"). scripts/race_launch.py preloads this into every race process.
 * Only binds to the unspecified address are changed; an explicit address, and every other call,
 * go to the C library as they are. Without ROS_IP and ROS_HOSTNAME=localhost it changes nothing. */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>

typedef int (*bind_fn)(int, const struct sockaddr*, socklen_t);

/* The address to listen on, from the environment: 4 (IPv4), 6 (IPv6) or 0 (leave binds alone). */
static int ros_address(struct in_addr* v4, struct in6_addr* v6) {
  const char* ip = getenv("ROS_IP");
  const char* host = getenv("ROS_HOSTNAME");
  if (ip && *ip) {
    if (inet_pton(AF_INET, ip, v4) == 1) return 4;
    if (inet_pton(AF_INET6, ip, v6) == 1) return 6;
    return 0;
  }
  if (host && strcmp(host, "localhost") == 0) {
    v4->s_addr = htonl(INADDR_LOOPBACK);
    *v6 = in6addr_loopback;
    return 4;
  }
  return 0;
}

int bind(int fd, const struct sockaddr* addr, socklen_t len) {
  static bind_fn real_bind = NULL;
  if (!real_bind) real_bind = (bind_fn)dlsym(RTLD_NEXT, "bind");
  struct in_addr v4;
  struct in6_addr v6;
  if (addr && addr->sa_family == AF_INET && len >= (socklen_t)sizeof(struct sockaddr_in)) {
    struct sockaddr_in a;
    memcpy(&a, addr, sizeof a);
    if (a.sin_addr.s_addr == htonl(INADDR_ANY) && ros_address(&v4, &v6) == 4) {
      a.sin_addr = v4;
      return real_bind(fd, (const struct sockaddr*)&a, sizeof a);
    }
  } else if (addr && addr->sa_family == AF_INET6 && len >= (socklen_t)sizeof(struct sockaddr_in6)) {
    struct sockaddr_in6 a;
    memcpy(&a, addr, sizeof a);
    const int kind = ros_address(&v4, &v6);
    if (memcmp(&a.sin6_addr, &in6addr_any, sizeof a.sin6_addr) == 0 && kind != 0) {
      if (kind == 6) {
        a.sin6_addr = v6;
      } else if (v4.s_addr == htonl(INADDR_LOOPBACK)) {
        a.sin6_addr = in6addr_loopback;
      } else {  /* an IPv4 host address: its IPv4-mapped form */
        memset(&a.sin6_addr, 0, sizeof a.sin6_addr);
        a.sin6_addr.s6_addr[10] = 0xff;
        a.sin6_addr.s6_addr[11] = 0xff;
        memcpy(&a.sin6_addr.s6_addr[12], &v4, 4);
      }
      return real_bind(fd, (const struct sockaddr*)&a, sizeof a);
    }
  }
  return real_bind(fd, addr, len);
}
