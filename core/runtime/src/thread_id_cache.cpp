// The thread id, asked of the kernel once per thread.
//
// Fast DDS 2.9 as Debian packages it is built without NDEBUG, so its assertions run: every
// operation on a reader's WriterProxy asserts that the calling thread holds the proxy's mutex by
// comparing the owner with syscall(SYS_gettid), several times per sample delivered. On the
// default vehicle (one process, 300 s of data, 2.3 million gettid calls) those system calls were
// half of the run's CPU on a virtual machine, where a system call is costly: 17.4 s -> 9.2 s wall
// and 11.2 s -> 5.0 s CPU with them answered from a per-thread cache (docs/runtime.md).
//
// This file defines `syscall`, which the executable (every program linking fusion::runtime, which
// references it from Participant) then exports in place of libc's: SYS_gettid is answered from
// a thread-local copy (a thread's id never changes; a forked child starts afresh), every other
// system call goes to libc's syscall with its arguments unchanged. FUSION_GETTID_CACHE=0 in the
// environment turns the cache off.
#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "thread_id_cache.hpp"

namespace {

using SyscallFn = long (*)(long, ...);

thread_local long t_tid = 0;  // constant-initialised: valid in any thread, from its first call
std::atomic<SyscallFn> g_libc_syscall{nullptr};

SyscallFn libcSyscall() {
  SyscallFn fn = g_libc_syscall.load(std::memory_order_acquire);
  if (fn) return fn;
  fn = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
  if (!fn) {
    std::fputs("fusion: cannot find libc's syscall (dlsym RTLD_NEXT)\n", stderr);
    std::abort();
  }
  g_libc_syscall.store(fn, std::memory_order_release);
  return fn;
}

// After fork() the child's only thread has a new id, but inherits the parent's cache.
void forgetTidInChild() {
  t_tid = 0;
}
const int g_atfork = pthread_atfork(nullptr, nullptr, forgetTidInChild);

// FUSION_GETTID_CACHE=0 turns the cache off (to measure what it saves, or to rule it out).
bool cacheOn() {
  static const bool on = [] {
    const char* v = std::getenv("FUSION_GETTID_CACHE");
    return !(v && v[0] == '0' && v[1] == '\0');
  }();
  return on;
}

}  // namespace

// Not instrumented by AddressSanitizer: the sixth argument is read from the caller's stack
// whether it passed one or not, exactly as libc's own syscall (in assembly) does.
extern "C" __attribute__((no_sanitize_address)) long syscall(long number, ...) noexcept {
  SyscallFn real = libcSyscall();
  if (number == SYS_gettid && cacheOn()) {
    if (t_tid == 0) t_tid = real(SYS_gettid);
    return t_tid;
  }
  // As libc's syscall does: the six argument registers, whatever the call needs of them.
  va_list ap;
  va_start(ap, number);
  long a[6];
  for (long& x : a)
    x = va_arg(ap, long);
  va_end(ap);
  return real(number, a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace fusion::runtime::detail {

bool threadIdCached() {
  return g_atfork == 0;
}

}  // namespace fusion::runtime::detail
