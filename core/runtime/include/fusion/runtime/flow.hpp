#pragma once
// Where a lossless publisher may wait for its readers' acknowledgments (Publisher::flowControl).
//
// Fast DDS delivers a sample to the readers of its own process inside write(), with the writer's
// lock held, and a reader's listener runs on a receive thread that is also the one that takes in
// the acknowledgments of that participant's writers. A component whose strand runs inline there
// (the synchronizer fed by a driver of its process) and that waited for its remote readers'
// acknowledgments would wait for messages its own thread has to take in, or that need the lock
// its thread holds (the upstream writer's: that writer's acknowledgments are queued on the
// receive thread before the synchronizer's). The wait then always ran into its timeout: 2 s per
// 48 samples, 0.15x real time across processes.
//
// So a wait is done only where the thread holds no DDS lock:
// - outside any write and any listener (a driver's own thread, a timer): at once;
// - inside a write (in-process delivery): after the outermost write of the thread returns, i.e.
//   on the upstream driver's thread, which it slows down as backpressure should;
// - on a receive thread (a listener entered outside any write): not at all, counted as skipped; the
// topic's
//   history depth is then what keeps the replay lossless (warned by the component).
// A strand's queue is drained the same way: a thread inside a DDS call runs the one task it
// delivered and leaves the rest of the queue for when it is out of the call. Draining inside a
// driver's write ran the other drivers' queued tasks for long with that writer locked; the
// receive thread then blocked on the lock with the acknowledgments of every other writer of the
// process behind it, the drivers' own flow-control waits ran into their timeout, and a
// four-process fast replay ran at 0.26x real time and could not stop.
// A strand whose queue is full (strand.hpp) is waited for the same way, after the outermost DDS
// call (write or listener) of the thread has returned: waiting inside one, holding a writer's or
// a reader's lock that a receive thread needs, stalled the acknowledgments of a whole process
// (four-process replay at 2-3x real time, waits running into their timeout, samples lost).
#include <atomic>
#include <cstdint>
#include <memory>

namespace fusion::runtime {

class TopicWriter;
class Strand;

namespace flow {

/// The figures of one publisher's flow control.
struct Stats {
  std::atomic<uint64_t> timeouts{0};  // waits that ran into their timeout
  std::atomic<uint64_t> deferred{0};  // waits done after the outermost write returned
  std::atomic<uint64_t> skipped{0};   // waits not done: asked on a DDS receive thread
};

/// Marks the calling thread as inside a DDS write while it lives. When the thread is out of
/// every write and listener again, it does the waits asked meanwhile.
class WriteScope {
 public:
  WriteScope();
  ~WriteScope();
  WriteScope(const WriteScope&) = delete;
  WriteScope& operator=(const WriteScope&) = delete;
};

/// Marks the calling thread as inside a DDS reader listener while it lives.
class ListenerScope {
 public:
  ListenerScope();
  ~ListenerScope();
  ListenerScope(const ListenerScope&) = delete;
  ListenerScope& operator=(const ListenerScope&) = delete;
};

/// The calling thread is inside a DDS write (in-process delivery) or a reader listener.
bool insideDds();
/// The calling thread is one of Fast DDS's receive threads (it entered a listener outside any
/// write): it never waits.
bool onReceiveThread();
/// Strand::awaitRoom() of `s` once the calling thread is out of every DDS call (Strand's
/// backpressure: strand.hpp). Call only while insideDds().
void awaitRoomLater(Strand* s);
/// Strand::drainDeferred() of `s` once the calling thread is out of every DDS call.
void drainLater(Strand* s);

/// Waits (up to timeout_ns) for every matched reader of `w` to acknowledge what it was sent, now
/// or later or not at all as the file comment says. The same writer asked twice before its
/// deferred wait runs is waited for once.
void awaitAcknowledgments(const std::shared_ptr<TopicWriter>& w, int64_t timeout_ns,
                          const std::shared_ptr<Stats>& stats);

}  // namespace flow
}  // namespace fusion::runtime
