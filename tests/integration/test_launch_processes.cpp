// `fusion launch` starting nodes as separate processes on loopback, from launch files in
// tests/launch: data flowing between them, clean stops, a node killed with SIGKILL, respawn.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>

#include <sys/file.h>
#include <unistd.h>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "dds_probe.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"
#include "process.hpp"

using namespace fusion;
using namespace std::chrono_literals;
using fusion::test::Collector;
using fusion::test::Process;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kTwoNodes = std::string(FUSION_TEST_LAUNCH_DIR) + "/two_nodes.yaml";

std::string logPath(const std::string& name) {
  return "/tmp/fusion-test-" + name + "-" + std::to_string(getpid()) + ".log";
}

// Shared-memory segments whose owner is gone: their "_el" lock file is not locked by anyone.
// Live participants of other tests hold their locks, so this counts only leftovers.
std::vector<std::string> zombieSegments() {
  std::vector<std::string> out;
  DIR* d = opendir("/dev/shm");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("fastrtps_", 0) != 0 || name.size() < 3 || name.substr(name.size() - 3) != "_el")
      continue;
    const int fd = open(("/dev/shm/" + name).c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      out.push_back(name);
      flock(fd, LOCK_UN);
    }
    close(fd);
  }
  closedir(d);
  return out;
}

// Shared-memory port segments whose lock file is gone: what a killed node leaves once the live
// nodes unmapped it ("fastrtps_port<N>" without "fastrtps_port<N>_el").
std::vector<std::string> orphanPorts() {
  std::vector<std::string> out;
  DIR* d = opendir("/dev/shm");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("fastrtps_port", 0) != 0 || name.find('_', 13) != std::string::npos) continue;
    if (access(("/dev/shm/" + name + "_el").c_str(), F_OK) != 0) out.push_back(name);
  }
  closedir(d);
  return out;
}

}  // namespace

// Zombie segments that appeared since `before` (leftovers of anything earlier do not count).
std::vector<std::string> newZombies(const std::vector<std::string>& before) {
  std::vector<std::string> out;
  for (const auto& z : zombieSegments())
    if (std::find(before.begin(), before.end(), z) == before.end()) out.push_back(z);
  return out;
}

// Each test observes through a participant of its own: a long-lived observer that outlived
// earlier tests' SIGKILLed participants was seen (rarely) not to discover a respawned node
// within 15 s; see the closing note of the runtime issue.
class LaunchProcesses : public ::testing::Test {
 protected:
  runtime::Participant& probe() { return *probe_; }
  const std::vector<std::string> zombies_before_ = zombieSegments();
  const std::vector<std::string> orphans_before_ = orphanPorts();
  std::unique_ptr<runtime::Participant> probe_ = std::make_unique<runtime::Participant>(
      fusion::test::testDomain(), runtime::TransportConfig{}, "test-probe");
};

TEST_F(LaunchProcesses, TwoNodesExchangeDataAndStopCleanly) {
  // GIVEN the two-node file started by `fusion launch` for 6 s
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process launch({kFusion, "launch", kTwoNodes, "--duration", "6"}, logPath("two-nodes"));
  // THEN samples flow ticker (process 1) -> relay (process 2) -> this test (process 3)
  ASSERT_TRUE(relayed.waitFor(20, 10s)) << launch.log();
  const auto s = relayed.samples();
  EXPECT_EQ(s.back().header().source(), "relay");
  EXPECT_EQ(s.back().header().frame_id(), "relayed");
  EXPECT_DOUBLE_EQ(s.back().specific_force_mps2().z(), -9.80665);
  // AND the launch ends by itself, every node stopped cleanly, no segment left behind
  const auto status = launch.wait(20s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("[testcar/source] stopped cleanly"), std::string::npos) << log;
  EXPECT_NE(log.find("[testcar/sink] stopped cleanly"), std::string::npos) << log;
  EXPECT_EQ(newZombies(zombies_before_), std::vector<std::string>{});
}

TEST_F(LaunchProcesses, KilledNodeIsReportedAndTheRestShutDown) {
  // GIVEN both nodes running and data flowing
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process launch({kFusion, "launch", kTwoNodes, "--duration", "60"}, logPath("kill"));
  const auto sink = launch.waitForLog("started node sink \\(pid ([0-9]+)\\)", 10s);
  const auto source = launch.waitForLog("started node source \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(sink && source) << launch.log();
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << launch.log();
  // WHEN the sink's process is killed with SIGKILL mid-run
  ASSERT_EQ(kill(std::stoi(*sink), SIGKILL), 0);
  // THEN the supervisor reports it, stops the other node cleanly and exits with 1
  const auto status = launch.wait(20s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("node sink died unexpectedly (killed by signal 9 (Killed))"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("[testcar/source] stopped cleanly"), std::string::npos) << log;
  EXPECT_FALSE(fusion::test::processAlive(std::stoi(*source)));
  EXPECT_FALSE(fusion::test::processAlive(std::stoi(*sink)));
  // AND the segments the killed node left were removed, its port's too once every node ended
  EXPECT_EQ(newZombies(zombies_before_), std::vector<std::string>{});
  for (const auto& o : orphanPorts())
    EXPECT_TRUE(std::find(orphans_before_.begin(), orphans_before_.end(), o) !=
                orphans_before_.end())
        << "left in /dev/shm: " << o;
}

// A node stopped by a SIGTERM that fusion launch did not send (an operator's kill, another
// program) is not a normal end: the node stops cleanly but says so, and the launch stops the
// others and exits 1, instead of logging "finished" and exiting 0.
// A replay run without --idle keeps running after its data (by design: a live source would go
// on), but says so once, with how to end by itself, instead of sitting there without a word.
TEST_F(LaunchProcesses, AReplayWithoutIdleSaysWhenItsDataIsThrough) {
  const std::string out = "/tmp/fusion-test-through-run-" + std::to_string(getpid());
  Process launch({kFusion, "launch", std::string(FUSION_TEST_LAUNCH_DIR) + "/walk_ubx_gnss.yaml",
                  "--duration", "12", "--set", "components.recorder.parameters.output_dir=" + out},
                 logPath("through"));
  const auto status = launch.wait(60s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << launch.log();
  const std::string log = launch.log();
  const std::string said = "the data is through (every source of this node ended";
  const auto at = log.find(said);
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find("give --idle 2 to end by itself", at), std::string::npos) << log;
  EXPECT_EQ(log.find(said, at + 1), std::string::npos) << "said more than once:\n" << log;
  std::filesystem::remove_all(out);
}

TEST_F(LaunchProcesses, ANodeStoppedFromOutsideFailsTheLaunch) {
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process launch({kFusion, "launch", kTwoNodes, "--duration", "60"}, logPath("outside"));
  const auto sink = launch.waitForLog("started node sink \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(sink) << launch.log();
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << launch.log();
  ASSERT_EQ(kill(std::stoi(*sink), SIGTERM), 0);
  const auto status = launch.wait(20s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("not from fusion launch"), std::string::npos) << log;
  EXPECT_NE(log.find("node sink was stopped by a signal from outside the launch"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("node sink finished"), std::string::npos) << log;
  EXPECT_NE(log.find("[testcar/source] stopped cleanly"), std::string::npos) << log;
}

// A node that does not stop (here: stopped with SIGSTOP, so SIGTERM waits) is killed after the
// grace period, and the run says so and does not exit 0.
TEST_F(LaunchProcesses, ANodeKilledBecauseItHungInStopIsAProblem) {
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process launch({kFusion, "launch", kTwoNodes, "--duration", "60"}, logPath("hung"));
  const auto sink = launch.waitForLog("started node sink \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(sink) << launch.log();
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << launch.log();
  ASSERT_EQ(kill(std::stoi(*sink), SIGSTOP), 0);
  launch.signal(SIGTERM);
  const auto status = launch.wait(30s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 3) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("problem: node sink did not stop within 5 s of SIGTERM and was killed"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("[testcar/source] stopped cleanly"), std::string::npos) << log;
  EXPECT_FALSE(fusion::test::processAlive(std::stoi(*sink)));
}

// A node started alone (--node, no supervisor to kill it) whose stop does not end exits by
// itself after the runtime's stop watchdog (20 s), naming the problem, with exit code 3.
TEST_F(LaunchProcesses, ANodeAloneWhoseStopHangsExitsAfterTheWatchdog) {
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process source({kFusion, "launch", kTwoNodes, "--node", "source", "--duration", "60"},
                 logPath("watchdog-source"));
  Process sink({kFusion, "launch", kTwoNodes, "--node", "sink", "--set",
                "components.relay.parameters.stop_delay_s=600"},
               logPath("watchdog-sink"));
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << sink.log();
  sink.signal(SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  const auto status = sink.wait(40s);
  ASSERT_TRUE(status.has_value()) << "the hung node did not exit: " << sink.log();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(took, 19.0);
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 3) << sink.log();
  EXPECT_NE(sink.log().find("problem: stopping did not end within 20 s"), std::string::npos)
      << sink.log();
  source.signal(SIGTERM);
  EXPECT_TRUE(source.wait(20s).has_value());
}

TEST_F(LaunchProcesses, SigtermStopsEveryNode) {
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process launch({kFusion, "launch", kTwoNodes}, logPath("sigterm"));
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << launch.log();
  launch.signal(SIGTERM);
  const auto status = launch.wait(20s);
  ASSERT_TRUE(status.has_value()) << launch.log();
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << launch.log();
  const std::string log = launch.log();
  EXPECT_NE(log.find("stopping all nodes: received Terminated"), std::string::npos) << log;
  EXPECT_NE(log.find("[testcar/source] stopped cleanly"), std::string::npos) << log;
  EXPECT_NE(log.find("[testcar/sink] stopped cleanly"), std::string::npos) << log;
}

TEST_F(LaunchProcesses, RespawnedNodeResumes) {
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Collector<msg::Heartbeat> relay_health(probe(), "testcar/relay/heartbeat",
                                         runtime::defaultQos(runtime::QosRole::kHealth));
  Process launch(
      {kFusion, "launch", kTwoNodes, "--set", "nodes.sink.respawn=true", "--duration", "60"},
      logPath("respawn"));
  const auto sink = launch.waitForLog("started node sink \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(sink) << launch.log();
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << launch.log();
  ASSERT_EQ(kill(std::stoi(*sink), SIGKILL), 0);
  ASSERT_TRUE(launch.waitForLog("respawned node sink \\(pid ([0-9]+)", 10s)) << launch.log();
  // The old sink is dead (SIGKILL, reaped before the respawn), so every sample from now on comes
  // from the new one. (Checking for a drop in the stream's seq was flaky: the new relay's first
  // samples are written before this probe has matched it, and are lost on a volatile topic.)
  const std::size_t before = relayed.size();
  ASSERT_TRUE(relayed.waitFor(before + 10, 15s))
      << launch.log() << "\nrelay heartbeats seen: " << relay_health.size() << ", last relayed="
      << (relay_health.size() ? fusion::test::counterOf(relay_health.samples().back(), "relayed")
                              : -1)
      << ", samples seen: " << relayed.size();
  EXPECT_TRUE(launch.running());
  launch.signal(SIGINT);
  const auto status = launch.wait(20s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << launch.log();
}

// A node restarted by hand after SIGKILL (no supervisor) listens on a shared-memory port of its
// own, not on the dead one's, and its stream resumes. Fast DDS 2.9 derives the port from the
// participant id, and the restarted node got the dead one's id (the lowest free one): its peers
// went on writing into the dead one's segment, which they still map, and noticed only if its
// listener had been waiting when it died (eProsima/Fast-DDS#2811). The stream to a respawned
// node never resumed in 1 CI run in ~25 (RespawnedNodeResumes, 2026-12-22).
TEST_F(LaunchProcesses, ARestartedNodeTakesAFreshSharedMemoryPortAndItsStreamResumes) {
  std::mutex m;
  std::vector<std::string> ports;  // the relay writer's shared-memory locator, each one seen
  probe().onDiscovery([&](const runtime::DiscoveredEndpoint& e) {
    if (e.topic != "testcar/imu_relayed" || !e.is_writer || !e.alive) return;
    for (const auto& l : e.unicast_locators)
      if (l.rfind("SHM:", 0) == 0) {
        std::lock_guard<std::mutex> lock(m);
        ports.push_back(l);
      }
  });
  auto seen = [&] {
    std::lock_guard<std::mutex> lock(m);
    return ports;
  };
  Collector<msg::Imu> relayed(probe(), "testcar/imu_relayed");
  Process source({kFusion, "launch", kTwoNodes, "--node", "source", "--duration", "60"},
                 logPath("fresh-port-source"));
  auto sink = std::make_unique<Process>(
      std::vector<std::string>{kFusion, "launch", kTwoNodes, "--node", "sink"},
      logPath("fresh-port-sink"));
  ASSERT_TRUE(relayed.waitFor(5, 10s)) << sink->log();
  ASSERT_TRUE(runtime::waitFor([&] { return !seen().empty(); }, 10s))
      << "the relay's writer was not seen with a shared-memory locator";
  sink->signal(SIGKILL);
  ASSERT_TRUE(sink->wait(5s).has_value());
  sink = std::make_unique<Process>(
      std::vector<std::string>{kFusion, "launch", kTwoNodes, "--node", "sink", "--rejoin"},
      logPath("fresh-port-sink2"));
  const std::size_t before = relayed.size();
  EXPECT_TRUE(relayed.waitFor(before + 10, 15s)) << sink->log();
  ASSERT_TRUE(runtime::waitFor([&] { return seen().size() >= 2; }, 10s))
      << "the restarted relay's writer was not seen";
  const auto all = seen();
  EXPECT_NE(all.front(), all.back()) << "the restarted node took the dead one's port";
  sink->signal(SIGTERM);
  source.signal(SIGTERM);
  EXPECT_TRUE(sink->wait(20s).has_value());
  EXPECT_TRUE(source.wait(20s).has_value());
  // No supervisor here to remove what the killed node left in /dev/shm.
  EXPECT_EQ(std::system("fastdds shm clean >/dev/null 2>&1"), 0);
}

TEST_F(LaunchProcesses, InvalidFileIsRefusedBeforeAnythingStarts) {
  Process check({kFusion, "launch", kTwoNodes, "--set", "components.ticker.parameters.rate_hz=0"},
                logPath("invalid"));
  const auto status = check.wait(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 2);
  EXPECT_NE(check.log().find("components.ticker.parameters.rate_hz: must be >= 0.1 Hz and <= "
                             "10000 Hz (got '0')"),
            std::string::npos)
      << check.log();
  EXPECT_EQ(check.log().find("started node"), std::string::npos);
}

TEST_F(LaunchProcesses, TopicsAndEchoSeeTheRunningVehicle) {
  Process launch({kFusion, "launch", kTwoNodes, "--duration", "20"}, logPath("echo-launch"));
  ASSERT_TRUE(launch.waitForLog("started node sink", 10s)) << launch.log();
  // echo learns the type from discovery and prints samples of any wire type
  Process echo({kFusion, "echo", "testcar/ticker/heartbeat", "--count", "2", "--wait", "10"},
               logPath("echo"));
  const auto echo_status = echo.wait(20s);
  ASSERT_TRUE(echo_status.has_value());
  EXPECT_EQ(WEXITSTATUS(*echo_status), 0) << echo.log();
  EXPECT_NE(echo.log().find("instance=ticker type=example_ticker status=0"), std::string::npos)
      << echo.log();
  Process imu({kFusion, "echo", "testcar/imu", "--count", "3", "--wait", "10"},
              logPath("echo-imu"));
  ASSERT_TRUE(imu.wait(20s).has_value());
  EXPECT_NE(imu.log().find("accel_mps2=(0, 0, -9.80665)"), std::string::npos) << imu.log();
  // topics lists what is published, with types and endpoint counts
  Process topics({kFusion, "topics"}, logPath("topics"));  // default: 4 s, > one re-announcement
  ASSERT_TRUE(topics.wait(20s).has_value());
  const std::string t = topics.log();
  EXPECT_NE(t.find("testcar/imu "), std::string::npos) << t;
  EXPECT_NE(t.find("testcar/imu_relayed "), std::string::npos) << t;
  EXPECT_NE(t.find("fusion::msg::Heartbeat"), std::string::npos) << t;
  {  // every endpoint of the nodes (processes of this host) is reached by shared memory
    std::istringstream line(t.substr(t.find("testcar/imu ")));
    std::string name, type;
    int writers = 0, readers = 0, by_shm = -1;
    line >> name >> type >> writers >> readers >> by_shm;
    EXPECT_GT(writers + readers, 0) << t;
    EXPECT_EQ(by_shm, writers + readers) << t;
  }
  // echo on a topic nobody publishes says so and fails
  Process none({kFusion, "echo", "testcar/nothing", "--wait", "1"}, logPath("echo-none"));
  const auto none_status = none.wait(20s);
  ASSERT_TRUE(none_status.has_value());
  EXPECT_EQ(WEXITSTATUS(*none_status), 1);
  EXPECT_NE(none.log().find("no writer on topic 'testcar/nothing'"), std::string::npos)
      << none.log();
  launch.signal(SIGTERM);
  EXPECT_TRUE(launch.wait(20s).has_value());
}

TEST_F(LaunchProcesses, CheckHelpAndComponentsCommands) {
  Process check({kFusion, "check", kTwoNodes, "--set", "components.ticker.parameters.rate_hz=25"},
                logPath("check"));
  auto st = check.wait(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(WEXITSTATUS(*st), 0) << check.log();
  EXPECT_NE(check.log().find("* rate_hz = 25"), std::string::npos) << check.log();
  EXPECT_NE(
      check.log().find("sub in -> testcar/imu [fusion::msg::Imu, reliable, volatile, depth 100]"),
      std::string::npos)
      << check.log();
  for (const char* cmd : {"launch", "check", "components", "topics", "echo"}) {
    Process help({kFusion, cmd, "--help"}, logPath(std::string("help-") + cmd));
    st = help.wait(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(WEXITSTATUS(*st), 0) << cmd;
    EXPECT_NE(help.log().find(std::string("usage: fusion ") + cmd), std::string::npos)
        << help.log();
  }
  Process comp({kFusion, "components", "example_ticker"}, logPath("components"));
  ASSERT_TRUE(comp.wait(10s).has_value());
  EXPECT_NE(comp.log().find("rate_hz"), std::string::npos);
  EXPECT_NE(comp.log().find("[0.1, 10000]"), std::string::npos) << comp.log();
  Process bad({kFusion, "frobnicate"}, logPath("bad"));
  st = bad.wait(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(WEXITSTATUS(*st), 2);
  EXPECT_NE(bad.log().find("unknown command 'frobnicate'"), std::string::npos);
}

TEST_F(LaunchProcesses, KilledWriterLosesLivelinessAtTheReader) {
  // GIVEN the ticker's node in its own process and the relay in this one, with a 300 ms
  // liveliness lease on their topic
  const std::vector<std::string> sets = {"qos.imu.liveliness_lease_ms=300",
                                         "components.relay.heartbeat_period_s=0.05"};
  std::vector<std::string> args = {kFusion, "launch", kTwoNodes, "--node", "source"};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  Process source(args, logPath("liveliness"));
  runtime::Node sink(runtime::loadLaunchFile(kTwoNodes, sets), "sink");
  sink.start();
  Collector<msg::Heartbeat> hb(probe(), "testcar/relay/heartbeat",
                               runtime::defaultQos(runtime::QosRole::kHealth));
  auto relayed = [&] {
    const auto h = hb.samples();
    return h.empty() ? -1 : fusion::test::counterOf(h.back(), "relayed");
  };
  ASSERT_TRUE(runtime::waitFor([&] { return relayed() > 5; }, 10s)) << source.log();
  // WHEN the writer's process is killed (no goodbye, no more liveliness assertions)
  source.signal(SIGKILL);
  ASSERT_TRUE(source.wait(5s).has_value());
  // THEN the relay is told, within a few leases, and counts it on its heartbeat
  EXPECT_TRUE(runtime::waitFor(
      [&] {
        const auto h = hb.samples();
        return !h.empty() && fusion::test::counterOf(h.back(), "in_liveliness_lost") >= 1;
      },
      5s));
  sink.stop();
  std::system("fastdds shm clean >/dev/null 2>&1");  // the killed process's segments
}
