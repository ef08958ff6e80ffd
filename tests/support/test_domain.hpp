#pragma once
// Every test process gets its own DDS domain, so `ctest -j` never cross-talks: the first domain
// in 100..232 whose lock file this process can flock is taken for the process's lifetime (the
// kernel releases it when the process ends, however it ends) and exported as FUSION_DOMAIN_ID,
// which the launch-file loader and the fusion CLI obey, and which child processes inherit.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace fusion::test {

inline int testDomain() {
  static const int domain = [] {
    for (int d = 100; d <= 232; ++d) {
      const std::string path = "/tmp/fusion-test-domain-" + std::to_string(d) + ".lock";
      const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // keep fd open: the lock lives with us
        ::setenv("FUSION_DOMAIN_ID", std::to_string(d).c_str(), 1);
        return d;
      }
      ::close(fd);
    }
    throw std::runtime_error("no free DDS test domain in 100..232");
  }();
  return domain;
}

}  // namespace fusion::test
