#pragma once
// The per-thread cache of the thread id that answers Fast DDS's assertions' gettid system calls
// (thread_id_cache.cpp). Participant's constructor calls threadIdCached(), which links that file
// into every program that uses the runtime.

namespace fusion::runtime::detail {

/// True once the cache is in place (its fork handler registered).
bool threadIdCached();

}  // namespace fusion::runtime::detail
