#include "fusion/runtime/flow.hpp"

#include <algorithm>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/strand.hpp"

namespace fusion::runtime::flow {

namespace {

struct Owed {
  std::shared_ptr<TopicWriter> writer;
  int64_t timeout_ns;
  std::shared_ptr<Stats> stats;
};

thread_local int tls_writes = 0;
thread_local int tls_listeners = 0;
// A thread that entered a listener outside any write is one of Fast DDS's receive threads, for
// good: it never waits, also not when it drains a strand after the listener returned.
thread_local bool tls_receive = false;
thread_local std::vector<Strand*> tls_drains;  // strands to drain, after the outermost DDS call
thread_local std::vector<Owed> tls_owed;       // acknowledgment waits, after the outermost write
thread_local std::vector<Strand*> tls_rooms;   // room waits, after the outermost DDS call

void waitNow(TopicWriter& w, int64_t timeout_ns, Stats& stats) {
  if (!w.waitForAcknowledgments(timeout_ns)) stats.timeouts.fetch_add(1, std::memory_order_relaxed);
}

// At the end of a scope: once the thread is out of every DDS call, the work it owes: the strands
// it left undrained, then the waits for room, then the acknowledgment waits. Each round takes its
// lists whole first: this round's waits for room then never run inside its drains (a drained
// task's own writes settle what they ask for at their end, as any write does).
void settle() {
  if (tls_writes > 0 || tls_listeners > 0) return;
  while (!tls_drains.empty() || !tls_rooms.empty() || !tls_owed.empty()) {
    std::vector<Strand*> drains, rooms;
    std::vector<Owed> owed;
    drains.swap(tls_drains);
    rooms.swap(tls_rooms);
    owed.swap(tls_owed);
    for (Strand* s : drains)
      s->drainDeferred();
    for (Strand* s : rooms)
      s->awaitRoom();
    for (auto& o : owed) {
      o.stats->deferred.fetch_add(1, std::memory_order_relaxed);
      waitNow(*o.writer, o.timeout_ns, *o.stats);
    }
  }
}

}  // namespace

WriteScope::WriteScope() {
  ++tls_writes;
}
WriteScope::~WriteScope() {
  --tls_writes;
  settle();
}

// A listener entered inside a write is an in-process delivery; outside any, a receive thread.
ListenerScope::ListenerScope() {
  ++tls_listeners;
  if (tls_writes == 0) tls_receive = true;
}
ListenerScope::~ListenerScope() {
  --tls_listeners;
  settle();
}

bool onReceiveThread() {
  return tls_receive;
}

bool insideDds() {
  return tls_writes > 0 || tls_listeners > 0;
}

void drainLater(Strand* s) {
  tls_drains.push_back(s);
}

void awaitRoomLater(Strand* s) {
  if (tls_receive) return;  // a receive thread: it must stay free (see flow.hpp)
  if (std::find(tls_rooms.begin(), tls_rooms.end(), s) == tls_rooms.end()) tls_rooms.push_back(s);
}

void awaitAcknowledgments(const std::shared_ptr<TopicWriter>& w, int64_t timeout_ns,
                          const std::shared_ptr<Stats>& stats) {
  if (tls_receive) {  // a receive thread: it must stay free to take in acknowledgments
    stats->skipped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (tls_writes > 0 || tls_listeners > 0) {
    for (const auto& o : tls_owed)
      if (o.writer == w) return;
    tls_owed.push_back({w, timeout_ns, stats});
    return;
  }
  waitNow(*w, timeout_ns, *stats);
}

}  // namespace fusion::runtime::flow
