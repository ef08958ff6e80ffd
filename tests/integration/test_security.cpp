// DDS-Security end to end: `fusion security init` on the secured vehicle
// (launch_configs/demo_secure.yaml: the default vehicle in four processes), `fusion check` on
// every kind of broken credential, and the secured vehicle running on the clocked short drive
// while an outsider (no credentials) and an insider without write permission try to read it and
// to inject a GNSS fix, a local's NavState and a reset:
// - the outsider sees no topic, receives 0 samples, and none of its writers is matched;
// - the insider (the inspecting identity) may read, but cannot create a writer on those topics;
// - the vehicle ends cleanly (exit 0) and its estimates are byte-identical to the unsecured
//   vehicle's (launch_configs/demo_nodes.yaml) on the same data.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "dds_probe.hpp"
#include "fusion/runtime/security.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;
namespace rt = fusion::runtime;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kSource = FUSION_SOURCE_DIR;
const std::string kSecure = kSource + "/launch_configs/demo_secure.yaml";
const std::string kPlain = kSource + "/launch_configs/demo_nodes.yaml";
const std::string kScenario = kSource + "/tests/launch/scenarios/short_drive_clocks.yaml";

struct Result {
  int code = -1;
  std::string log;
};

Result run(const std::vector<std::string>& args, const std::string& log,
           std::chrono::seconds limit = 60s) {
  Process p(args, log);
  const auto st = p.wait(limit);
  Result r;
  r.log = p.log();
  r.code = st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
  return r;
}

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fusion::test::testDomain();
    root_ = "/tmp/fusion-security-" + std::to_string(getpid());
    fsys::remove_all(root_);
    fsys::create_directories(root_);
    const Result r =
        run({kFusion, "security", "init", kSecure, "--out", dir()}, root_ + "/init.log");
    ASSERT_EQ(r.code, 0) << r.log;
  }
  static void TearDownTestSuite() { fsys::remove_all(root_); }
  static std::string dir() { return root_ + "/credentials"; }

  // A copy of the credentials to break.
  static std::string copy(const std::string& name) {
    const std::string d = root_ + "/" + name;
    fsys::remove_all(d);
    fsys::copy(dir(), d, fsys::copy_options::recursive);
    return d;
  }
  static Result check(const std::string& d, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {kFusion, "check", kSecure, "--set", "security.directory=" + d};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args, root_ + "/check.log");
  }

  // The vehicle on the clocked short drive at 5x (as the time-contract test runs it).
  static std::vector<std::string> vehicle(const std::string& file, const std::string& out,
                                          const std::string& security_dir) {
    std::vector<std::string> args = {kFusion, "launch", file, "--duration", "60", "--idle", "2"};
    std::vector<std::string> sets = {"components.recorder.parameters.output_dir=" + out,
                                     "components.recorder.parameters.run_name=run",
                                     "components.recorder.parameters.record=master/nav,"
                                     "master/health,local_gnss/nav,local_mag/nav,centralized/nav",
                                     "components.sync.parameters.max_wait_ms=60000"};
    if (!security_dir.empty()) sets.push_back("security.directory=" + security_dir);
    for (const char* s : {"imu", "mag", "gnss"}) {
      sets.push_back(std::string("components.") + s + ".parameters.scenario=" + kScenario);
      sets.push_back(std::string("components.") + s + ".parameters.speed=5");
    }
    for (const char* f : {"local_gnss", "local_mag", "centralized"})
      sets.push_back(std::string("components.") + f + ".parameters.alignment_s=8");
    for (const auto& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    return args;
  }
  static std::string estimates(const std::string& run_dir) {
    std::string all;
    for (const char* f : {"nav_master", "nav_local_gnss", "nav_local_mag", "nav_centralized"})
      all += std::string(f) + "\n" + fusion::test::readFile(run_dir + "/" + f + ".csv");
    return all;
  }

  static std::string root_;
};
std::string Security::root_;

// Rewrites `path` with one character in the middle of its base64 body changed.
void tamper(const std::string& path) {
  std::string pem = fusion::test::readFile(path);
  const std::size_t body = pem.find('\n') + 1, mid = body + (pem.rfind("-----END") - body) / 2;
  pem[mid] = pem[mid] == 'A' ? 'B' : 'A';
  std::ofstream(path, std::ios::trunc) << pem;
}

// A certificate for `subject_cn` with the node's own key, signed by the CA, expired yesterday.
void writeExpiredCertificate(const std::string& dir, const std::string& node,
                             const std::string& subject_cn) {
  auto readKey = [](const std::string& p) {
    FILE* f = std::fopen(p.c_str(), "r");
    EVP_PKEY* k = f ? PEM_read_PrivateKey(f, nullptr, nullptr, nullptr) : nullptr;
    if (f) std::fclose(f);
    return k;
  };
  EVP_PKEY* ca_key = readKey(dir + "/ca.key.pem");
  EVP_PKEY* key = readKey(dir + "/nodes/" + node + "/key.pem");
  FILE* f = std::fopen((dir + "/ca.cert.pem").c_str(), "r");
  X509* ca = f ? PEM_read_X509(f, nullptr, nullptr, nullptr) : nullptr;
  if (f) std::fclose(f);
  ASSERT_TRUE(ca_key && key && ca);
  X509* x = X509_new();
  X509_set_version(x, 2);
  ASN1_INTEGER_set(X509_get_serialNumber(x), 4242);
  X509_gmtime_adj(X509_getm_notBefore(x), -2 * 86400);
  X509_gmtime_adj(X509_getm_notAfter(x), -86400);
  X509_set_pubkey(x, key);
  X509_NAME* name = X509_get_subject_name(x);
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>("fusion"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC,
                             reinterpret_cast<const unsigned char*>(subject_cn.c_str()), -1, -1, 0);
  X509_set_issuer_name(x, X509_get_subject_name(ca));
  ASSERT_GT(X509_sign(x, ca_key, EVP_sha256()), 0);
  FILE* out = std::fopen((dir + "/nodes/" + node + "/cert.pem").c_str(), "w");
  ASSERT_TRUE(out);
  PEM_write_X509(out, x);
  std::fclose(out);
  X509_free(x);
  X509_free(ca);
  EVP_PKEY_free(key);
  EVP_PKEY_free(ca_key);
}

}  // namespace

TEST_F(Security, InitMakesOneIdentityPerNodeThatCheckAccepts) {
  for (const char* n : {"sensors", "local_gnss", "local_mag", "master", "recorder"})
    for (const char* f : {"cert.pem", "key.pem", "permissions.p7s"})
      EXPECT_TRUE(fsys::exists(dir() + "/nodes/" + n + "/" + f)) << n << "/" << f;
  EXPECT_TRUE(fsys::exists(dir() + "/tools/inspect/cert.pem"));
  EXPECT_EQ(fsys::status(dir() + "/nodes/master/key.pem").permissions() & fsys::perms::others_read,
            fsys::perms::none);
  const Result r = check(dir());
  EXPECT_EQ(r.code, 0) << r.log;
  EXPECT_NE(r.log.find("security " + dir()), std::string::npos) << r.log;
  // The CA's key stays where init ran: check says so (a warning; the folder still works).
  EXPECT_NE(r.log.find("warning: the CA's private key " + dir() +
                       "/ca.key.pem is in the "
                       "credentials folder"),
            std::string::npos)
      << r.log;
  // Permissions follow the topic graph: the sensors node may publish the GNSS fix, a local
  // filter may not; only the master may publish the reset.
  const std::string sensors = fusion::test::readFile(dir() + "/nodes/sensors/permissions.xml");
  const std::string local = fusion::test::readFile(dir() + "/nodes/local_gnss/permissions.xml");
  const std::string master = fusion::test::readFile(dir() + "/nodes/master/permissions.xml");
  auto publishes = [](const std::string& xml, const std::string& topic) {
    const std::string pub =
        xml.substr(xml.find("<publish>"), xml.find("</publish>") - xml.find("<publish>"));
    return pub.find("<topic>" + topic + "</topic>") != std::string::npos;
  };
  EXPECT_TRUE(publishes(sensors, "demo/gnss"));
  EXPECT_FALSE(publishes(local, "demo/gnss"));
  EXPECT_TRUE(publishes(local, "demo/local_gnss/nav"));
  EXPECT_FALSE(publishes(sensors, "demo/local_gnss/nav"));
  EXPECT_TRUE(publishes(master, "demo/master/reset"));
  // The recorder, in a node of its own, publishes nothing but its heartbeat.
  const std::string recorder = fusion::test::readFile(dir() + "/nodes/recorder/permissions.xml");
  EXPECT_FALSE(publishes(recorder, "demo/gnss"));
  EXPECT_TRUE(publishes(recorder, "demo/recorder/heartbeat"));
  EXPECT_FALSE(publishes(local, "demo/master/reset"));
  EXPECT_NE(local.find("<subscribe>"), std::string::npos);
  EXPECT_NE(local.find("<topic>demo/master/reset</topic>"), std::string::npos);  // it reads it
}

TEST_F(Security, CheckNamesEveryBrokenCredential) {
  struct Case {
    std::string name;
    std::function<void(const std::string&)> brk;
    std::string expect;
    std::vector<std::string> extra;
  };
  const std::vector<Case> cases = {
      {"tampered certificate",
       [](const std::string& d) { tamper(d + "/nodes/local_gnss/cert.pem"); },
       "nodes/local_gnss/cert.pem",
       {}},
      {"expired certificate",
       [](const std::string& d) { writeExpiredCertificate(d, "local_mag", "demo.local_mag"); },
       "nodes/local_mag/cert.pem: certificate has expired",
       {}},
      {"another node's certificate",
       [](const std::string& d) {
         fsys::copy_file(d + "/nodes/sensors/cert.pem", d + "/nodes/master/cert.pem",
                         fsys::copy_options::overwrite_existing);
       },
       "is the identity of 'CN=demo.sensors,O=fusion', not 'CN=demo.master,O=fusion'",
       {}},
      {"key of another node",
       [](const std::string& d) {
         fsys::copy_file(d + "/nodes/sensors/key.pem", d + "/nodes/master/key.pem",
                         fsys::copy_options::overwrite_existing);
       },
       "nodes/master/key.pem: is not the key of",
       {}},
      {"tampered permissions",
       [](const std::string& d) {
         std::string p = fusion::test::readFile(d + "/nodes/local_gnss/permissions.p7s");
         const auto at = p.find("<topic>demo/local_gnss/nav</topic>");
         p.replace(at, 7 + 10, "<topic>demo/gnss");  // now claims the GNSS topic
         std::ofstream(d + "/nodes/local_gnss/permissions.p7s", std::ios::trunc) << p;
       },
       "nodes/local_gnss/permissions.p7s: its signature does not verify",
       {}},
      {"node without identity",
       [](const std::string& d) { fsys::remove_all(d + "/nodes/local_mag"); },
       "node local_mag has no identity",
       {}},
      {"identity for no node",
       [](const std::string& d) {
         fsys::copy(d + "/nodes/local_mag", d + "/nodes/ghost", fsys::copy_options::recursive);
       },
       "nodes/ghost is for no node of this file",
       {}},
      {"topic graph changed since init",
       [](const std::string&) {},
       "does not let it publish 'demo/now/",
       {"--set", "nodes.sensors.components=[imu,mag,gnss,sync]", "--set",
        "nodes.local_gnss.components=[local_gnss,now]"}},
      {"governance from another CA",
       [](const std::string& d) {
         const std::string other = d + "-other";
         fsys::remove_all(other);
         ASSERT_EQ(run({kFusion, "security", "init", kSecure, "--out", other}, other + ".log").code,
                   0);
         fsys::copy_file(other + "/governance.p7s", d + "/governance.p7s",
                         fsys::copy_options::overwrite_existing);
       },
       "governance.p7s: its signature does not verify with the CA certificate",
       {}},
      {"edited permissions.xml (the signed .p7s unchanged)",
       [](const std::string& d) {
         std::string p = fusion::test::readFile(d + "/nodes/master/permissions.xml");
         const auto at = p.find("<publish>");
         ASSERT_NE(at, std::string::npos);
         p.insert(at + 9, "<topics><topic>demo/gnss</topic></topics>");
         std::ofstream(d + "/nodes/master/permissions.xml", std::ios::trunc) << p;
       },
       "nodes/master/permissions.xml is not what",
       {}},
      {"the CA's private key among a node's credentials",
       [](const std::string& d) {
         fsys::copy_file(d + "/ca.key.pem", d + "/nodes/sensors/backup.pem",
                         fsys::copy_options::overwrite_existing);
       },
       "nodes/sensors/backup.pem is the CA's private key, among the node's credentials",
       {}},
  };
  for (const auto& c : cases) {
    const std::string d = copy("broken");
    c.brk(d);
    const Result r = check(d, c.extra);
    EXPECT_EQ(r.code, 2) << c.name << "\n" << r.log;
    EXPECT_NE(r.log.find(c.expect), std::string::npos) << c.name << "\n" << r.log;
    EXPECT_NE(r.log.find("demo_secure.yaml:"), std::string::npos) << c.name << ": not located";
  }
}

TEST_F(Security, ABrokenIdentityStopsItsNodeAtStartWithAMessageNamingTheFile) {
  const std::string d = copy("expired");
  writeExpiredCertificate(d, "local_gnss", "demo.local_gnss");
  // The whole vehicle is refused before anything starts, like any invalid launch file.
  Result r =
      run({kFusion, "launch", kSecure, "--set", "security.directory=" + d, "--duration", "5"},
          root_ + "/launch.log");
  EXPECT_EQ(r.code, 2) << r.log;
  EXPECT_NE(r.log.find("nodes/local_gnss/cert.pem: certificate has expired"), std::string::npos)
      << r.log;
  // One node started alone (its own host, its own identity only) refuses too, naming the file.
  r = run({kFusion, "launch", kSecure, "--node", "local_gnss", "--set", "security.directory=" + d,
           "--duration", "5"},
          root_ + "/node.log");
  EXPECT_NE(r.code, 0) << r.log;
  EXPECT_NE(r.log.find("nodes/local_gnss/cert.pem: certificate has expired"), std::string::npos)
      << r.log;
}

TEST_F(Security, OutsidersSeeNothingInsidersCannotWriteAndTheEstimatesAreUnchanged) {
  // The unsecured vehicle on the same data: the reference.
  const Result plain = run(vehicle(kPlain, root_ + "/plain", ""), root_ + "/plain.log", 120s);
  ASSERT_EQ(plain.code, 0) << plain.log;
  const std::string reference = estimates(root_ + "/plain/run");
  ASSERT_GT(std::count(reference.begin(), reference.end(), '\n'), 1500);

  Process secured(vehicle(kSecure, root_ + "/secured", dir()), root_ + "/secured.log");
  std::this_thread::sleep_for(2s);  // the nodes are up and streaming
  // While the streams last (12 s at 5x): `fusion topics` without credentials (beside the
  // outsider below), and `fusion echo` with the file's inspecting identity.
  Process topics({kFusion, "topics", "--duration", "3"}, root_ + "/topics.log");
  Process echo({kFusion, "echo", "demo/gnss", "--count", "2", "--wait", "8", "--launch", kSecure,
                "--set", "security.directory=" + dir()},
               root_ + "/echo.log");
  {
    // The outsider: no credentials, same domain, loopback.
    rt::Participant outsider(fusion::test::testDomain(), rt::TransportConfig{}, "outsider");
    // What discovery shows it: its own endpoints (reported too) and nothing of the vehicle's.
    std::mutex m;
    std::map<std::string, std::pair<int, int>> seen;  // topic -> (writers, readers)
    outsider.onDiscovery([&](const rt::DiscoveredEndpoint& e) {
      std::lock_guard<std::mutex> lock(m);
      (e.is_writer ? seen[e.topic].first : seen[e.topic].second) += e.alive ? 1 : -1;
    });
    fusion::test::Collector<fusion::msg::GnssFix> gnss_seen(outsider, "demo/gnss");
    fusion::test::Collector<fusion::msg::NavState> nav_seen(outsider, "demo/local_gnss/nav");
    fusion::test::Injector<fusion::msg::GnssFix> fake_fix(outsider, "demo/gnss");
    fusion::test::Injector<fusion::msg::NavState> fake_nav(outsider, "demo/local_gnss/nav");
    rt::QosSettings command = rt::defaultQos(rt::QosRole::kCommand);
    fusion::test::Injector<fusion::msg::FusionCommand> fake_reset(outsider, "demo/master/reset",
                                                                  command);

    // The insider: a valid identity of this vehicle (the inspecting one), without write access.
    rt::TransportConfig inspect;
    inspect.security = rt::securityFiles(dir(), "tools", "inspect");
    rt::Participant insider(fusion::test::testDomain(), inspect, "insider");
    fusion::test::Collector<fusion::msg::GnssFix> insider_gnss(insider, "demo/gnss");
    for (const std::string topic : {"demo/gnss", "demo/local_gnss/nav", "demo/master/reset"})
      EXPECT_THROW(insider.createWriter(topic, "fusion::msg::GnssFix", {}), rt::DdsError)
          << "the inspecting identity may not publish on " << topic;
    // The recorder's identity (a valid node of this vehicle, which reads every topic) writing a
    // fix: refused too. (With one identity for the sensors and the recorder, it was accepted.)
    rt::TransportConfig as_recorder;
    as_recorder.security = rt::securityFiles(dir(), "nodes", "recorder");
    rt::Participant recorder(fusion::test::testDomain(), as_recorder, "not-the-recorder");
    for (const std::string topic : {"demo/gnss", "demo/imu", "demo/sync", "demo/master/reset"})
      EXPECT_THROW(recorder.createWriter(topic, "fusion::msg::GnssFix", {}), rt::DdsError)
          << "the recorder's identity may not publish on " << topic;

    // A fix 1 km north, a NavState at the origin, a reset: 50 Hz for 4 s.
    fusion::msg::GnssFix fix;
    fix.header().source("intruder");
    fix.header().stamp_ns(20'000'000'000);
    fix.lat_deg(47.41);
    fix.lon_deg(8.55);
    fusion::msg::NavState nav;
    nav.header().source("intruder");
    fusion::msg::FusionCommand reset;
    reset.header().source("intruder");
    reset.mode(1);
    for (int k = 0; k < 200; ++k) {
      fake_fix.write(fix);
      fake_nav.write(nav);
      fake_reset.write(reset);
      std::this_thread::sleep_for(20ms);
    }
    EXPECT_TRUE(insider_gnss.waitFor(5, 5s)) << "the inspecting identity reads the GNSS topic";
    {
      std::lock_guard<std::mutex> lock(m);
      const std::map<std::string, std::pair<int, int>> own = {
          {"demo/gnss", {1, 1}}, {"demo/local_gnss/nav", {1, 1}}, {"demo/master/reset", {1, 0}}};
      EXPECT_EQ(seen, own) << "the outsider discovered endpoints of the vehicle";
    }
    // The outsider's readers get its own fakes (one participant) and nothing of the vehicle's;
    // its writers match its own readers only.
    auto notOurs = [](const auto& samples) {
      return std::count_if(samples.begin(), samples.end(),
                           [](const auto& s) { return s.header().source() != "intruder"; });
    };
    EXPECT_EQ(notOurs(gnss_seen.samples()), 0);
    EXPECT_EQ(notOurs(nav_seen.samples()), 0);
    EXPECT_FALSE(fake_fix.waitMatched(2, 10ms));
    EXPECT_FALSE(fake_nav.waitMatched(2, 10ms));
    EXPECT_FALSE(fake_reset.waitMatched(1, 10ms));
  }
  // `fusion topics` without credentials saw nothing; `fusion echo --launch` had them.
  const auto topics_st = topics.wait(30s);
  ASSERT_TRUE(topics_st);
  EXPECT_TRUE(WIFEXITED(*topics_st) && WEXITSTATUS(*topics_st) == 0) << topics.log();
  // It sees the outsider's own endpoints (also without credentials), none of the vehicle's.
  for (const char* t : {"demo/imu ", "demo/sync ", "demo/mag ", "heartbeat", "demo/master/nav "})
    EXPECT_EQ(topics.log().find(t), std::string::npos) << t << " seen:\n" << topics.log();
  const auto echo_st = echo.wait(30s);
  ASSERT_TRUE(echo_st);
  EXPECT_TRUE(WIFEXITED(*echo_st) && WEXITSTATUS(*echo_st) == 0) << echo.log();
  EXPECT_NE(echo.log().find("src=gnss"), std::string::npos) << echo.log();

  const auto st = secured.wait(120s);
  ASSERT_TRUE(st) << "the secured vehicle did not end";
  const std::string log = secured.log();
  ASSERT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  EXPECT_EQ(estimates(root_ + "/secured/run"), reference)
      << "the secured vehicle's estimates differ from the unsecured one's";
}
