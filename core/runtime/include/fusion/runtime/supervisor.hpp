#pragma once
// Running launch files as processes (`fusion launch`).
//
// runNode(): this process runs one node until SIGINT/SIGTERM or the duration ends, or — with an
// idle time — until its components have written or received no sample for that long after the
// first one (the data has ended: a replay or a simulation ran out), then stops it cleanly
// (participants deleted, so no shared-memory files are left behind) and exits 0.
//
// supervise(): starts every node of the file as its own process (this program re-executed with
// `launch FILE --node NAME` and the same --set overrides) and watches them:
// - SIGINT/SIGTERM, or the duration ending: SIGTERM to every node, SIGKILL after a grace
//   period; exit 0, or 3 (kExitProblems) with a `problem:` line for each node that had to be
//   killed (it hung in stop: its end-of-run checks did not run, its output may be incomplete).
// - a node that exits 0 by itself is done; when all are done, exit 0.
// - a node stopped by a SIGTERM/SIGINT that fusion launch did not send (another program, an
//   operator's kill) stops cleanly but exits kExitStoppedFromOutside: treated as a death below.
//   Nodes run in a process group of their own, so a terminal's Ctrl-C reaches the supervisor,
//   which stops them. (A node started alone with --node exits 0 on any such signal.)
// - a node that dies (non-zero exit or a signal) is reported with its cause; a node marked
//   `respawn` is started again (up to max_respawns); otherwise the others are stopped and the
//   exit code is 1. Shared-memory segments a killed node left are removed with
//   `fastdds shm clean` when that tool is installed.
// - children get PR_SET_PDEATHSIG, so they do not outlive a supervisor that is killed.

#include <string>
#include <vector>

#include "fusion/runtime/launch.hpp"

namespace fusion::runtime {

/// Exit code of a supervised node stopped by a signal that its `fusion launch` did not send.
constexpr int kExitStoppedFromOutside = 4;

struct LaunchOptions {
  std::string file;               // the launch file, as given
  std::vector<std::string> sets;  // --set overrides, passed on to every node
  double duration_s = 0;          // 0: until a signal
  double idle_s = 0;              // > 0: each node finishes after this long without samples
  double grace_s = 5;             // SIGTERM -> SIGKILL
  std::string executable;         // the program to re-execute for each node
};

/// Exit code: 0 after a clean stop, 2 when the node failed to start.
/// rejoin: the node joins a vehicle that is already running (NodeOptions::rejoin).
int runNode(const LaunchConfig& config, const std::string& node, double duration_s,
            double idle_s = 0, bool rejoin = false);

/// Exit code: 0 when every node stopped cleanly or finished, 1 when one died unexpectedly.
int supervise(const LaunchConfig& config, const LaunchOptions& options);

/// Blocks SIGINT and SIGTERM in the calling thread (and the threads it creates later), so they
/// can be awaited with sigtimedwait. Call first thing in main, before any DDS thread exists.
void blockTerminationSignals();
/// Waits up to `seconds` for SIGINT or SIGTERM (blocked beforehand); true if one came.
bool waitTermination(double seconds);

}  // namespace fusion::runtime
