// The runtime's `syscall` (core/runtime/src/thread_id_cache.cpp): SYS_gettid answered from a
// per-thread cache, right in every thread and in a forked child; every other system call passed
// to libc's with its arguments and its errno; and it is the definition shared libraries (Fast
// DDS) resolve, not libc's.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>
#include <vector>

#include "thread_id_cache.hpp"

namespace {

// The kernel's answer, without going through `syscall`.
long kernelTid() {
  return static_cast<long>(gettid());
}

TEST(ThreadIdCache, EveryThreadGetsItsOwnIdEveryTime) {
  ASSERT_TRUE(fusion::runtime::detail::threadIdCached());
  EXPECT_EQ(syscall(SYS_gettid), kernelTid());
  EXPECT_EQ(syscall(SYS_gettid), getpid());  // the main thread
  std::vector<long> got(8), want(8);
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&, i] {
      for (int k = 0; k < 1000; ++k)
        got[i] = syscall(SYS_gettid);
      want[i] = kernelTid();
    });
  for (auto& t : threads)
    t.join();
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(got[i], want[i]) << "thread " << i;
    EXPECT_NE(got[i], getpid());
  }
}

TEST(ThreadIdCache, AForkedChildGetsItsOwnIdNotItsParents) {
  const long parent = syscall(SYS_gettid);  // cached in this thread
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const long child = syscall(SYS_gettid);
    _exit(child == getpid() && child != parent ? 0 : 1);
  }
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

TEST(ThreadIdCache, OtherSystemCallsPassTheirArgumentsAndErrno) {
  EXPECT_EQ(syscall(SYS_getpid), getpid());
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const char text[] = "twelve bytes";
  EXPECT_EQ(syscall(SYS_write, fds[1], text, 12), 12);
  char buf[16] = {};
  EXPECT_EQ(read(fds[0], buf, sizeof buf), 12);
  EXPECT_STREQ(buf, text);
  close(fds[0]);
  close(fds[1]);
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
}

TEST(ThreadIdCache, SharedLibrariesResolveThisDefinitionNotLibcs) {
  void* global = dlsym(RTLD_DEFAULT, "syscall");
  void* libc = dlsym(RTLD_NEXT, "syscall");
  ASSERT_NE(global, nullptr);
  ASSERT_NE(libc, nullptr);
  EXPECT_EQ(global, reinterpret_cast<void*>(&syscall));
  EXPECT_NE(global, libc);
}

}  // namespace
