#include "fusion/runtime/supervisor.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/log.hpp"
#include "fusion/runtime/node.hpp"

namespace fusion::runtime {
namespace {

using Steady = std::chrono::steady_clock;

// How long an idle node waits for its readers' acknowledgments before it finishes anyway.
constexpr double kIdleAckWaitS = 60;
// How long a node stays complete (Node::complete) before it finishes: a few polls, so that a
// state read in passing between two tasks does not end it.
constexpr double kCompleteGraceS = 0.1;
// The node's poll period, and the shorter one while its end travels (a component closed its
// writers within the last kEndingS, or the node is complete): each component of the chain
// sees its inputs end one poll after the one before it.
constexpr double kPollS = 0.05, kEndingPollS = 0.01, kEndingS = 1.0;
// How long a node's stop may take before the node exits without a clean stop.
constexpr int kStopWatchdogS = 20;
// How long an input whose writer vanished (its participant dropped) may stay without one
// before the node ends with a problem, when no --idle says (a respawn rejoins well within it).
constexpr double kLostGraceS = 10;
// While a node waits (no data, its inputs' writers alive or not there yet): a warning after
// this long without data, then every kWaitWarnEveryS.
constexpr double kWaitWarnS = 5, kWaitWarnEveryS = 30;

std::string join(const std::vector<std::string>& topics) {
  std::string out;
  for (const auto& t : topics)
    out += (out.empty() ? "" : ", ") + t;
  return out;
}

sigset_t terminationSet(bool with_child) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  if (with_child) sigaddset(&set, SIGCHLD);
  return set;
}

double elapsed(Steady::time_point since) {
  return std::chrono::duration<double>(Steady::now() - since).count();
}

std::string describeStatus(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "status " + std::to_string(status);
}

struct Child {
  const NodeConfig* node = nullptr;
  pid_t pid = -1;
  int respawns = 0;
  bool running = false;
};

// rejoin: a respawn, which joins the running vehicle (`--rejoin`, NodeOptions::rejoin).
pid_t spawn(const LaunchOptions& opt, const std::string& node, bool rejoin = false) {
  std::vector<std::string> args = {opt.executable, "launch", opt.file, "--node", node};
  if (rejoin) args.push_back("--rejoin");
  for (const auto& s : opt.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  if (opt.idle_s > 0) {
    args.push_back("--idle");
    args.push_back(std::to_string(opt.idle_s));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // the supervisor died before prctl
    // A process group of its own: a terminal's Ctrl-C reaches the supervisor only, which stops
    // the nodes; a signal that reaches a node otherwise was sent from outside the launch.
    setpgid(0, 0);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(opt.executable.c_str(), argv.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", opt.executable.c_str(), std::strerror(errno));
    _exit(127);
  }
  return pid;
}

// `who`: what died, for the messages ("the killed node", "participant demo/x").
// min_age: how old a port segment without its lock must be to count as left over (younger, it
// may be one being created by a participant elsewhere on the machine).
void cleanSharedMemory(const Logger& log, const std::string& who,
                       std::chrono::seconds min_age = std::chrono::seconds(10)) {
  if (const int n = removeSharedMemoryLeftovers(min_age); n > 0)
    log.info("removed ", n, " shared-memory port(s) nobody listens on any more");
  if (std::system("command -v fastdds >/dev/null 2>&1") != 0) {
    log.warn(who,
             " died; install fastdds-tools so `fastdds shm clean` can remove the shared-memory "
             "segments it left in /dev/shm");
    return;
  }
  const int rc = std::system("fastdds shm clean >/dev/null 2>&1");
  if (rc == 0)
    log.info("removed the shared-memory segments left by ", who, " (fastdds shm clean)");
  else
    log.warn("`fastdds shm clean` failed (", rc, ")");
}

}  // namespace

void blockTerminationSignals() {
  sigset_t set = terminationSet(false);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

bool waitTermination(double seconds) {
  const sigset_t set = terminationSet(false);
  timespec ts{static_cast<time_t>(seconds),
              static_cast<long>((seconds - static_cast<double>(static_cast<long>(seconds))) * 1e9)};
  return sigtimedwait(&set, nullptr, &ts) > 0;
}

int runNode(const LaunchConfig& config, const std::string& node_name, double duration_s,
            double idle_s, bool rejoin) {
  blockTerminationSignals();
  const Logger log(config.vehicle + "/" + node_name);
  NodeOptions options;
  options.rejoin = rejoin;
  Node node(config, node_name, options);
  if (rejoin) log.info("joining the running vehicle (--rejoin)");
  try {
    node.start();
  } catch (const std::exception& e) {
    log.error(e.what());
    return 2;
  }
  log.info("running ", config.node(node_name)->components.size(), " component(s) on domain ",
           config.domain, duration_s > 0 ? " for " + std::to_string(duration_s) + " s" : "");
  const sigset_t set = terminationSet(false);
  // Started by `fusion launch` (spawn): a stop signal from anyone else is not a normal end.
  const char* sup = std::getenv("FUSION_SUPERVISOR_PID");
  const pid_t supervisor = sup ? static_cast<pid_t>(std::atol(sup)) : 0;
  // Started alone (`--node`, one node per host or per service): no supervisor removes what a
  // crashed peer on this host left in /dev/shm, so this node does, once the peer is dropped.
  std::mutex dropped_mutex;
  std::vector<std::string> dropped;
  if (supervisor == 0)
    node.participant().onParticipantDropped([&](const std::string& name) {
      std::lock_guard<std::mutex> lock(dropped_mutex);
      dropped.push_back(name);
    });
  int outside_signal = 0;
  const auto t0 = Steady::now();
  int64_t last_activity = 0;
  auto last_change = t0;
  bool ack_wait_started = false;
  std::optional<Steady::time_point> complete_since;  // Node::complete() without a break
  Steady::time_point ending_until{};  // poll fast until then: a component closed, the end travels
  bool through_said = false;          // without --idle: the data's end said once
  auto ack_wait_t0 = t0;
  // Ends that are not the end of the data: printed as problem lines, exit kExitProblems.
  std::vector<std::string> run_problems;
  std::optional<Steady::time_point> lost_since;  // an input without writer, its writer dropped
  const double lost_grace = idle_s > 0 ? idle_s : kLostGraceS;
  auto next_wait_warn = t0;
  for (;;) {
    {
      std::vector<std::string> gone;
      {
        std::lock_guard<std::mutex> lock(dropped_mutex);
        gone.swap(dropped);
      }
      for (const auto& name : gone) {
        log.warn("participant ", name.empty() ? "(unnamed)" : name,
                 " was dropped (its lease expired: crashed or cut off)");
        cleanSharedMemory(log, "participant " + (name.empty() ? "(unnamed)" : name));
      }
    }
    const Node::Inputs in = node.inputs();
    // A writer that left without ending its stream (its participant dropped): the data did not
    // end. It may come back (a respawn, a healed link); if not, the run was cut, loudly.
    if (!in.lost.empty()) {
      if (!lost_since) {
        lost_since = Steady::now();
        log.warn("input ", join(in.lost),
                 ": its writer vanished without an end of stream (its process was killed, or "
                 "stopped or cut off past its DDS lease): waiting up to ",
                 lost_grace, " s for it to come back");
      } else if (elapsed(*lost_since) >= lost_grace) {
        run_problems.push_back("input " + join(in.lost) +
                               ": its writer vanished without an end of stream (killed, or "
                               "stopped or cut off past its DDS lease) and did not come back "
                               "within " +
                               std::to_string(lost_grace) +
                               " s: the data was cut, not ended (see the warnings above for "
                               "the participant dropped)");
        break;
      }
    } else if (lost_since) {
      log.info("every input has a writer again (the lost one came back)");
      lost_since.reset();
    }
    if (idle_s > 0) {
      const int64_t a = node.activity();
      const bool changed = a != last_activity || node.streaming();  // producing or draining
      if (changed) {
        last_activity = a;
        last_change = Steady::now();
        ack_wait_started = false;
      }
      // The data is through (Node::complete: sources and outside inputs ended, all work done,
      // every component settled) and has stayed so for the grace: no need to wait the idle
      // time out.
      if (node.closeFinished() > 0)
        ending_until = Steady::now() + std::chrono::milliseconds(static_cast<int>(kEndingS * 1000));
      if (changed || !node.complete())
        complete_since.reset();
      else if (!complete_since)
        complete_since = Steady::now();
      const bool through =
          complete_since && elapsed(*complete_since) >= std::min(idle_s, kCompleteGraceS);
      const double quiet = elapsed(last_change);
      // Idle ends the node only when nothing can still come: no input has a live writer (a
      // stopped or slow process upstream is waited for, however long, with warnings), none lost
      // (above), and something happened (a node still waiting for its first writer waits).
      const bool idle_end = quiet >= idle_s && in.live.empty() && in.lost.empty() && a > 0;
      if (!through && !idle_end && quiet >= std::max(idle_s, kWaitWarnS) &&
          Steady::now() >= next_wait_warn) {
        next_wait_warn = Steady::now() + std::chrono::duration_cast<Steady::duration>(
                                             std::chrono::duration<double>(kWaitWarnEveryS));
        if (!in.live.empty())
          log.warn("no sample written or received for ", static_cast<int>(quiet),
                   " s, but its inputs' writers are alive (", join(in.live),
                   "): waiting for them, not finishing (a stopped, slow or blocked process "
                   "upstream?)");
        else if (a == 0 && in.lost.empty())
          log.warn("nothing written or received yet after ", static_cast<int>(quiet), " s: waiting",
                   in.never.empty() ? std::string(" (no data input from another node)")
                                    : " for a writer of " + join(in.never));
      }
      if (through || idle_end) {
        // Idle, but a reader (in another process, a late one) has not acknowledged everything
        // this node wrote: deleting the writers now would lose those samples. Wait, bounded.
        const std::vector<std::string> behind = node.unacknowledged();
        if (behind.empty()) {
          if (through)
            log.info("the data is through (its sources and inputs ended, ", a,
                     " samples worked off): finished");
          else
            log.info("no sample written or received for ", idle_s, " s after ", a,
                     " and no input has a writer any more: finished");
          break;
        }
        if (!ack_wait_started) {
          ack_wait_started = true;
          ack_wait_t0 = Steady::now();
          log.info("idle, but a reader has not acknowledged every sample yet on ", join(behind),
                   ": waiting up to ", kIdleAckWaitS, " s for it before finishing");
        } else if (elapsed(ack_wait_t0) >= kIdleAckWaitS) {
          log.warn("finished with samples a reader never acknowledged on ", join(behind),
                   " (waited ", kIdleAckWaitS,
                   " s): that reader, in a process that is behind or gone, may miss them");
          break;
        }
      }
    } else if (!through_said) {
      // Without --idle the node runs until it is stopped (or --duration ends it), also once a
      // replay's data is through: said once, with how to end by itself, so that a finished run
      // does not sit there without a word.
      if (!node.complete() || node.streaming()) {
        complete_since.reset();
      } else if (!complete_since) {
        complete_since = Steady::now();
      } else if (elapsed(*complete_since) >= kWaitWarnS) {
        through_said = true;
        log.warn(
            "the data is through (every source of this node ended, its work is done), but "
            "without --idle the launch runs on until it is stopped (Ctrl-C) or its --duration "
            "ends: give --idle 2 to end by itself when the data is through");
      }
    }
    double wait =
        idle_s > 0 ? (complete_since || Steady::now() < ending_until ? kEndingPollS : kPollS) : 0.2;
    if (duration_s > 0) {
      const double left = duration_s - elapsed(t0);
      if (left <= 0) break;
      wait = std::min(wait, left);
    }
    timespec ts{static_cast<time_t>(wait),
                static_cast<long>((wait - static_cast<long>(wait)) * 1e9)};
    siginfo_t info{};
    const int sig = sigtimedwait(&set, &info, &ts);
    if (sig > 0) {
      if (supervisor > 0 && info.si_pid != supervisor) {
        outside_signal = sig;
        log.warn("received ", strsignal(sig), " from pid ", info.si_pid,
                 ", not from fusion launch (pid ", supervisor,
                 "): stopping, and exiting with code ", kExitStoppedFromOutside,
                 " so that the launch reports it");
      } else {
        log.info("received ", strsignal(sig), ", stopping");
        // Stopped while a finite source (a replay, a simulation) still streams: the run is cut
        // short of its data (--duration too short, or a stop by hand). Said, not taken for an end.
        if (node.streaming() && node.hasFiniteSourceStreaming())
          log.warn(
              "stopped before the end of its data: a source is still streaming (--duration "
              "shorter than the data, or a stop by hand): the run folder ends there");
      }
      break;
    }
  }
  if (supervisor == 0) node.participant().onParticipantDropped(nullptr);
  if (!run_problems.empty()) {
    // The data was cut upstream: pass the cut on as a cut (Node::abandon), never as an end of
    // stream that the nodes downstream would take for the end of the data.
    node.abandon();
    for (const auto& p : run_problems)
      log.error("problem: ", p);
    for (const auto& p : node.problems())
      log.error("problem: ", p);
    log.error(run_problems.size() + node.problems().size(),
              " problem(s) lasted to the end of the run (exit code ", kExitProblems,
              "); its writers are left to vanish, so the nodes it feeds see the cut too");
    std::fflush(nullptr);
    _exit(kExitProblems);
  }
  // A stop that does not end (a component's stop() or a DDS thread stuck: Fast DDS 2.9 was once
  // seen spinning in a writer's periodic heartbeat after a writer with unacknowledged samples was
  // deleted) must not keep the process, and its CPU, forever: after kStopWatchdogS the node exits
  // without a clean stop, naming it. (`fusion launch` kills a node that does not stop within 5 s
  // of SIGTERM; a node started alone with --node has only this.)
  std::mutex stop_mutex;
  std::condition_variable stop_cv;
  bool stop_done = false;
  std::thread watchdog([&] {
    std::unique_lock<std::mutex> lock(stop_mutex);
    if (stop_cv.wait_for(lock, std::chrono::seconds(kStopWatchdogS), [&] { return stop_done; }))
      return;
    log.error("problem: stopping did not end within ", kStopWatchdogS,
              " s (a component's stop() or a DDS thread is stuck): exiting without a clean stop "
              "(exit code ",
              kExitProblems, ")");
    std::fflush(nullptr);
    _exit(kExitProblems);
  });
  node.stop();
  {
    std::lock_guard<std::mutex> lock(stop_mutex);
    stop_done = true;
  }
  stop_cv.notify_all();
  watchdog.join();
  for (const auto& p : run_problems)
    log.error("problem: ", p);
  for (const auto& p : node.problems())
    log.error("problem: ", p);
  if (const std::size_t n = run_problems.size() + node.problems().size(); n > 0) {
    log.error(n, " problem(s) lasted to the end of the run (exit code ", kExitProblems, ")");
    return kExitProblems;
  }
  if (outside_signal) {
    log.warn("stopped cleanly, but by ", strsignal(outside_signal),
             " from outside the launch (exit code ", kExitStoppedFromOutside, ")");
    return kExitStoppedFromOutside;
  }
  log.info("stopped cleanly");
  return 0;
}

int supervise(const LaunchConfig& config, const LaunchOptions& opt) {
  const Logger log(config.vehicle + "/launch");
  sigset_t set = terminationSet(true);
  sigprocmask(SIG_BLOCK, &set, nullptr);
  // The nodes inherit it: a stop signal from anyone else is reported (runNode).
  setenv("FUSION_SUPERVISOR_PID", std::to_string(getpid()).c_str(), 1);
  std::map<pid_t, Child*> by_pid;
  std::vector<Child> children(config.nodes.size());
  for (std::size_t i = 0; i < config.nodes.size(); ++i) {
    children[i].node = &config.nodes[i];
    children[i].pid = spawn(opt, config.nodes[i].name);
    children[i].running = true;
    by_pid[children[i].pid] = &children[i];
    log.info("started node ", config.nodes[i].name, " (pid ", children[i].pid, ")");
  }
  const auto t0 = Steady::now();
  bool stopping = false, failed = false, killed = false, problems = false;
  std::vector<std::string> hung;  // nodes that did not stop within the grace and were killed
  Steady::time_point stop_started;
  auto beginStop = [&](const std::string& why) {
    if (stopping) return;
    stopping = true;
    stop_started = Steady::now();
    log.info("stopping all nodes: ", why);
    for (auto& c : children)
      if (c.running) kill(c.pid, SIGTERM);
  };
  for (;;) {
    timespec ts{0, 100000000};
    const int sig = sigtimedwait(&set, nullptr, &ts);
    if (sig == SIGINT || sig == SIGTERM) beginStop(std::string("received ") + strsignal(sig));
    int status = 0;
    pid_t pid;
    while ((pid = waitpid(-1, &status, WNOHANG)) > 0) {
      auto it = by_pid.find(pid);
      if (it == by_pid.end()) continue;
      Child& c = *it->second;
      by_pid.erase(it);
      c.running = false;
      if (stopping) {
        if (WIFSIGNALED(status)) killed = true;
        if (WIFEXITED(status) && WEXITSTATUS(status) == kExitProblems) problems = true;
        log.info("node ", c.node->name, " ended (", describeStatus(status), ")");
        continue;
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        log.info("node ", c.node->name, " finished");
        continue;
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) == kExitProblems) {
        log.warn("node ", c.node->name, " finished with lasting problems (listed above)");
        problems = true;
        // A node whose data was cut exits leaving its DDS entities (Node::abandon): its
        // shared-memory segments go with it.
        if (const int n = removeSharedMemoryLeftovers(); n > 0)
          log.info("removed ", n, " shared-memory port(s) nobody listens on any more");
        continue;
      }
      if (WIFEXITED(status) && WEXITSTATUS(status) == kExitStoppedFromOutside)
        log.error("node ", c.node->name,
                  " was stopped by a signal from outside the launch (not the end of its data): "
                  "treated as a failure");
      else
        log.error("node ", c.node->name, " died unexpectedly (", describeStatus(status), ")");
      const bool respawn = c.node->respawn && c.respawns < c.node->max_respawns;
      // Its segments go at once, respawned or not: a respawned node listens on shared-memory
      // ports of its own (participant.cpp), and the live nodes keep the dead one's mapped; what
      // they still held then goes once they have ended (below).
      if (WIFSIGNALED(status)) {
        cleanSharedMemory(log, "the killed node");
        killed = true;
      }
      if (respawn) {
        ++c.respawns;
        c.pid = spawn(opt, c.node->name, /*rejoin=*/true);
        c.running = true;
        by_pid[c.pid] = &c;
        log.warn("respawned node ", c.node->name, " (pid ", c.pid, ", respawn ", c.respawns, " of ",
                 c.node->max_respawns, ")");
      } else {
        failed = true;
        beginStop("node " + c.node->name + " died");
      }
    }
    if (!stopping && opt.duration_s > 0 && elapsed(t0) >= opt.duration_s)
      beginStop("duration of " + std::to_string(opt.duration_s) + " s reached");
    bool any = false;
    for (auto& c : children)
      any = any || c.running;
    if (!any) break;
    if (stopping && elapsed(stop_started) > opt.grace_s) {
      for (auto& c : children)
        if (c.running) {
          log.warn("node ", c.node->name, " did not stop within ", opt.grace_s, " s: SIGKILL");
          kill(c.pid, SIGKILL);
          hung.push_back(c.node->name);
        }
      stop_started = Steady::now() + std::chrono::hours(1);  // once
    }
  }
  // Every node has ended: what the killed one left and the live ones kept mapped goes now. A
  // second since its last write is enough (a port being created has its lock within
  // microseconds).
  if (killed || problems) {
    // The live nodes wrote into the dead one's port until they ended, just now: let it age.
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    cleanSharedMemory(log, "a node that did not end cleanly", std::chrono::seconds(1));
  }
  // A node killed because it did not stop is not a clean run: its end-of-run verdicts, its last
  // records and its files may be missing.
  for (const auto& n : hung)
    log.error("problem: node ", n, " did not stop within ", opt.grace_s,
              " s of SIGTERM and was killed (SIGKILL): its end-of-run checks did not run and its "
              "output may be incomplete");
  if (!hung.empty()) problems = true;
  if (failed) {
    log.info("done, a node failed");
    return 1;
  }
  if (problems) {
    log.warn("done, with lasting problems (exit code ", kExitProblems, ")");
    return kExitProblems;
  }
  log.info("done");
  return 0;
}

}  // namespace fusion::runtime
