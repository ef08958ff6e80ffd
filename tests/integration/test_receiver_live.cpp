// A receiver live on a serial port, as on a vehicle (and on TCP, below): a pseudo-terminal pair
// (openpty) stands for the USB receiver, reached through a symlink as udev's /dev/serial/by-id
// names it. The walk's u-blox log is written into it in pieces; halfway the receiver is unplugged
// (the master side closed: the port disappears) and plugged in again (a new pseudo-terminal, the
// symlink moved, as udev does). The gnss driver (source ubx, device:) warns, reopens it and goes
// on: its fixes are the file replay's, every one of them, and it counts the reconnect.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "launch_to_end.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kUbx =
    std::string(FUSION_SOURCE_DIR) + "/tests/data/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx";

std::vector<std::string> rows(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line))
    out.push_back(line);
  return out;
}

// A pseudo-terminal whose slave is reached through `link`; raw, so no byte is translated.
int plugIn(const fs::path& link) {
  int master = -1, slave = -1;
  char name[256];
  EXPECT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  // Not inherited by the vehicle's processes: else they would hold the master open, and the
  // unplug would not be one.
  fcntl(master, F_SETFD, FD_CLOEXEC);
  termios t{};
  tcgetattr(slave, &t);
  cfmakeraw(&t);
  tcsetattr(slave, TCSANOW, &t);
  close(slave);  // the driver opens it by name
  fs::remove(link);
  fs::create_symlink(name, link);
  return master;
}

void writeAll(int fd, const uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = write(fd, p, std::min<std::size_t>(n, 4096));
    if (k <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    p += k;
    n -= static_cast<std::size_t>(k);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

const std::string kLaunch = std::string(FUSION_TEST_LAUNCH_DIR) + "/walk_ubx_gnss.yaml";

// The reference: the same bytes from the file, ephemerides as received (the receiver's view).
std::vector<std::string> fileReplayFixes(const fs::path& dir) {
  fusion::test::launchToEnd(kLaunch, (dir / "file").string(),
                            {"components.gnss.parameters.ephemerides=received",
                             "components.recorder.parameters.run_name=walk"});
  return rows((dir / "file" / "walk" / "gnss.csv").string());
}

// The vehicle reading the walk's stream live from `input` (device=PATH or tcp=HOST:PORT).
std::vector<std::string> liveArgs(const std::string& input, const fs::path& dir) {
  return {FUSION_CLI,
          "launch",
          kLaunch,
          "--duration",
          "60",
          "--set",
          "components.gnss.parameters.file=\"\"",
          "--set",
          "components.gnss.parameters." + input,
          "--set",
          "components.gnss.parameters.ephemerides=received",
          "--set",
          "components.recorder.parameters.output_dir=" + (dir / "live").string(),
          "--set",
          "components.recorder.parameters.run_name=walk"};
}

std::vector<uint8_t> walkBytes() {
  std::ifstream f(kUbx, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), {});
}

}  // namespace

TEST(ReceiverLive, ASerialReceiverUnpluggedAndPluggedInAgainGivesTheFileReplaysFixes) {
  setenv("FUSION_DOMAIN_ID", std::to_string(fusion::test::testDomain()).c_str(), 1);
  const fs::path dir = fs::temp_directory_path() / ("fusion-live-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto reference = fileReplayFixes(dir);
  ASSERT_GT(reference.size(), 50u);
  const std::vector<uint8_t> bytes = walkBytes();
  const fs::path port = dir / "gps";
  int master = plugIn(port);
  fusion::test::Process vehicle(liveArgs("device=" + port.string(), dir),
                                (dir / "live.log").string());
  ASSERT_TRUE(vehicle.waitForLog("streaming|started", std::chrono::seconds(20))) << vehicle.log();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const std::size_t half = bytes.size() / 2 + 123;  // mid-frame, on purpose
  writeAll(master, bytes.data(), half);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // read before the unplug
  close(master);                                         // unplugged
  std::this_thread::sleep_for(std::chrono::seconds(3));
  master = plugIn(port);  // plugged in again: a new port behind the same name
  std::this_thread::sleep_for(std::chrono::seconds(2));  // reopened (it tries every second)
  writeAll(master, bytes.data() + half, bytes.size() - half);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  vehicle.signal(SIGTERM);  // a live source never ends by itself
  const auto st = vehicle.wait(std::chrono::seconds(30));
  close(master);
  ASSERT_TRUE(st.has_value()) << vehicle.log();
  const std::string log = vehicle.log();
  EXPECT_NE(log.find(" lost ("), std::string::npos) << log;
  EXPECT_NE(log.find("open again"), std::string::npos) << log;
  // A live device ends when the vehicle is stopped, not as a replay cut short: exit 0.
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  EXPECT_EQ(log.find("stopped before the end of its data"), std::string::npos) << log;
  const auto live = rows((dir / "live" / "walk" / "gnss.csv").string());
  EXPECT_EQ(live, reference) << "live " << live.size() << " fixes, file " << reference.size();
  fs::remove_all(dir);
}

// The same stream from a TCP server on loopback (a receiver's port, str2str): the server goes
// down halfway and comes back on the same port; the driver reconnects and gives the file
// replay's fixes.
TEST(ReceiverLive, ATcpReceiverThatGoesDownAndComesBackGivesTheFileReplaysFixes) {
  setenv("FUSION_DOMAIN_ID", std::to_string(fusion::test::testDomain()).c_str(), 1);
  const fs::path dir = fs::temp_directory_path() / ("fusion-tcp-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto reference = fileReplayFixes(dir);
  const std::vector<uint8_t> bytes = walkBytes();
  // A listening socket on 127.0.0.1, a port of the test's own domain.
  const int port = 23000 + fusion::test::testDomain();
  auto listenOn = [&] {
    const int s = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(listen(s, 1), 0);
    return s;
  };
  int server = listenOn();
  fusion::test::Process vehicle(liveArgs("tcp=127.0.0.1:" + std::to_string(port), dir),
                                (dir / "live.log").string());
  int client = accept4(server, nullptr, nullptr, SOCK_CLOEXEC);
  ASSERT_GE(client, 0);
  const std::size_t half = bytes.size() / 2 + 77;
  writeAll(client, bytes.data(), half);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  close(client);  // the server goes down
  close(server);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  server = listenOn();  // and comes back
  client = accept4(server, nullptr, nullptr, SOCK_CLOEXEC);
  ASSERT_GE(client, 0);
  writeAll(client, bytes.data() + half, bytes.size() - half);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  vehicle.signal(SIGTERM);
  const auto st = vehicle.wait(std::chrono::seconds(30));
  close(client);
  close(server);
  ASSERT_TRUE(st.has_value()) << vehicle.log();
  const std::string log = vehicle.log();
  EXPECT_NE(log.find("tcp 127.0.0.1:" + std::to_string(port) + " lost"), std::string::npos) << log;
  EXPECT_NE(log.find("open again"), std::string::npos) << log;
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  EXPECT_EQ(rows((dir / "live" / "walk" / "gnss.csv").string()), reference);
  fs::remove_all(dir);
}
