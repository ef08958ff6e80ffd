// Launch-file validation against a table of broken files, with the exact messages expected:
// every problem reported at once, each naming file:line:column, key path, rule and value.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/security.hpp"
#include "fusion/scenario/scenario.hpp"

using namespace fusion::runtime;

namespace {

std::vector<std::string> problems(const std::string& yaml,
                                  const std::vector<std::string>& sets = {}) {
  try {
    loadLaunchString(yaml, "car.yaml", sets);
  } catch (const LaunchError& e) {
    std::vector<std::string> out;
    for (const auto& i : e.issues())
      out.push_back(i.str());
    return out;
  }
  return {};
}

const char* kValid = R"(vehicle: car
components:
  t:
    type: example_ticker
    parameters:
      rate_hz: 20
  r:
    type: example_relay
nodes:
  a:
    components: [t]
  b:
    components: [r]
)";

// Every registered type, as the loader lists them (the list grows with every component).
std::string knownTypes() {
  std::string out;
  for (const auto& t : fusion::runtime::ComponentRegistry::instance().types())
    out += (out.empty() ? "" : ", ") + t;
  return out;
}

struct Case {
  const char* name;
  std::string yaml;
  std::vector<std::string> sets;
  std::vector<std::string> expected;
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  if (pos == std::string::npos) throw std::logic_error("test fixture: no '" + from + "'");
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST(LaunchValidation, ValidFileLoads) {
  unsetenv("FUSION_DOMAIN_ID");
  const LaunchConfig c = loadLaunchString(kValid, "car.yaml");
  EXPECT_EQ(c.vehicle, "car");
  EXPECT_EQ(c.domain, 0);
  ASSERT_EQ(c.nodes.size(), 2u);
  const ComponentConfig& t = c.components.at("t");
  EXPECT_EQ(t.params.getDouble("rate_hz"), 20.0);
  EXPECT_FALSE(t.param_is_default.at("rate_hz"));
  EXPECT_TRUE(t.param_is_default.at("count"));
  EXPECT_EQ(t.topic("out")->topic, "car/imu");
  EXPECT_EQ(c.components.at("r").topic("in")->topic, "car/imu");
  EXPECT_EQ(c.components.at("r").topic("out")->topic, "car/imu_relayed");
  EXPECT_EQ(t.heartbeat_topic, "car/t/heartbeat");
  // The default transport stays on loopback.
  EXPECT_EQ(c.transport.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_EQ(c.transport.initial_peers, std::vector<std::string>{"127.0.0.1"});
  EXPECT_TRUE(c.transport.discovery_server.empty());
}

TEST(LaunchValidation, OverridesRemapsQosAndDomain) {
  const std::string yaml = std::string(kValid) + R"(qos:
  imu: {reliability: best_effort, history_depth: 5, deadline_ms: 100}
)";
  setenv("FUSION_DOMAIN_ID", "42", 1);
  const LaunchConfig c =
      loadLaunchString(yaml, "car.yaml",
                       {"components.t.parameters.rate_hz=200", "components.r.topics.out=/other/imu",
                        "nodes.b.respawn=true"});
  unsetenv("FUSION_DOMAIN_ID");
  EXPECT_EQ(c.domain, 42);
  EXPECT_EQ(c.components.at("t").params.getDouble("rate_hz"), 200.0);
  EXPECT_EQ(c.components.at("r").topic("out")->topic, "other/imu");
  EXPECT_TRUE(c.node("b")->respawn);
  const QosSettings& q = c.components.at("t").topic("out")->qos;
  EXPECT_FALSE(q.reliable);
  EXPECT_EQ(q.history_depth, 5);
  EXPECT_EQ(q.deadline_ns, 100000000);
  EXPECT_EQ(c.components.at("r").topic("in")->qos, q);  // both ends of the topic
  EXPECT_NE(c.effective_yaml.find("rate_hz: 200"), std::string::npos);
}

TEST(LaunchValidation, TableOfBrokenFiles) {
  const std::vector<Case> cases = {
      {"yaml syntax",
       "vehicle: car\ncomponents: [a\n",
       {},
       {"car.yaml:3:1: (document): YAML syntax error: end of sequence flow not found"}},
      {"unknown keys everywhere",
       replace(replace(replace(kValid, "vehicle: car\n", "vehicle: car\ncolour: red\n"),
                       "    parameters:\n", "    paramters:\n"),
               "    components: [r]\n", "    components: [r]\n    host: x\n"),
       {},
       {"car.yaml:2:1: colour: unknown key (allowed: vehicle, domain, log_level, transport, "
        "security, qos, components, nodes)",
        "car.yaml:6:5: components.t.paramters: unknown key (allowed: type, parameters, topics, "
        "heartbeat_period_s, queue_limit)",
        "car.yaml:15:5: nodes.b.host: unknown key (allowed: components, respawn, max_respawns, "
        "threads, transport)"}},
      {"wrong types and ranges",
       replace(replace(kValid, "vehicle: car\n", "vehicle: Car-1\ndomain: abc\nlog_level: loud\n"),
               "      rate_hz: 20\n",
               "      rate_hz: fast\n      count: 1.5\n      angular_rate_radps: [1, 2]\n"
               "      noise_variance: -1\n"),
       {},
       {"car.yaml:1:10: vehicle: must match [a-z][a-z0-9_]* (at most 64 characters) (got 'Car-1')",
        "car.yaml:2:9: domain: must be an integer (got 'abc')",
        "car.yaml:3:12: log_level: must be one of: debug, info, warn, error (got 'loud')",
        "car.yaml:8:16: components.t.parameters.rate_hz: must be a number (got 'fast')",
        "car.yaml:9:14: components.t.parameters.count: must be an integer (got '1.5')",
        "car.yaml:10:27: components.t.parameters.angular_rate_radps: must have 3 elements (got 2 "
        "elements)",
        "car.yaml:11:23: components.t.parameters.noise_variance: must be >= 0 and <= 1000000 (got "
        "'-1')"}},
      {"out of range with unit",
       replace(kValid, "rate_hz: 20", "rate_hz: 50000"),
       {},
       {"car.yaml:6:16: components.t.parameters.rate_hz: must be <= 10000 Hz and >= 0.1 Hz (got "
        "'50000')"}},
      {"domain out of range",
       replace(kValid, "vehicle: car\n", "vehicle: car\ndomain: 300\n"),
       {},
       {"car.yaml:2:9: domain: must be <= 232 and >= 0 (got '300')"}},
      {"unknown type, parameter and role",
       replace(
           replace(
               kValid, "    type: example_relay\n",
               "    type: example_relay\n    parameters: {gain: 2}\n    topics: {input: imu}\n"),
           "type: example_ticker", "type: lidar"),
       {},
       {"car.yaml:4:11: components.t.type: unknown component type (known: " + knownTypes() +
            ") (got 'lidar')",
        "car.yaml:9:18: components.r.parameters.gain: unknown parameter of example_relay (known: "
        "frame_id, stop_delay_s)",
        "car.yaml:10:14: components.r.topics.input: unknown topic role of example_relay (known: "
        "in, out)"}},
      {"a driver's column map with an unknown key, a unit map that is a list, a missing file",
       replace(replace(kValid, "    type: example_relay\n",
                       "    type: example_relay\n  imu:\n    type: imu\n"
                       "    parameters: {source: replay, file: /no/such/imu.csv, columns: {gyro_w: "
                       "\"#1\"}, units: [deg/s]}\n"),
               "[r]", "[r, imu]"),
       {},
       {"car.yaml:11:40: components.imu.parameters.file: file or folder not found: "
        "/no/such/imu.csv (got '/no/such/imu.csv')",
        "car.yaml:11:68: components.imu.parameters.columns.gyro_w: unknown key (known: time, "
        "gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z, temperature, dl_0, dl_1, dl_2, dl_3, "
        "dl_4, dl_5) (got gyro_w)",
        "car.yaml:11:90: components.imu.parameters.units: must be a mapping of names to strings "
        "(got a list)"}},
      {"subscribed with another type than published",
       replace(kValid, "    type: example_relay\n",
               "    type: example_relay\n    topics: {in: t/heartbeat}\n"),
       {},
       {"car.yaml:9:18: components.r.topics.in: subscribes to 'car/t/heartbeat' as "
        "fusion::msg::Imu, but t.heartbeat publishes it as fusion::msg::Heartbeat (got "
        "fusion::msg::Imu)"}},
      {"published with two types",
       replace(kValid, "    type: example_relay\n",
               "    type: example_relay\n    topics: {out: t/heartbeat}\n"),
       {},
       {"car.yaml:9:19: components.r.topics.out: topic 'car/t/heartbeat' is already published as "
        "fusion::msg::Heartbeat by t.heartbeat; one topic carries one type (got "
        "fusion::msg::Imu)"}},
      {"component in no node, in two nodes, unknown and twice",
       replace(replace(kValid, "    components: [t]\n", "    components: [t, r, ghost, t]\n"),
               "  r:\n    type: example_relay\n",
               "  r:\n    type: example_relay\n  lonely:\n    type: example_relay\n"),
       {},
       {"car.yaml:13:24: nodes.a.components[2]: names no component of this file (got 'ghost')",
        "car.yaml:13:31: nodes.a.components[3]: lists the component twice (got 't')",
        "car.yaml:7:3: components.r: is in more than one node (a, b); a component runs once",
        "car.yaml:9:3: components.lonely: is in no node (list it under nodes.<name>.components)"}},
      {"missing required sections",
       "vehicle: car\n",
       {},
       {"car.yaml:1:1: components: required key missing",
        "car.yaml:1:1: nodes: required key missing"}},
      {"bad transport and qos",
       std::string(kValid) +
           "transport:\n  interfaces: [localhost]\n  discovery_server: 127.0.0.1\nqos:\n"
           "  imu: {reliability: sometimes, history_depth: 0}\n  lidar: {history_depth: 3}\n",
       {},
       {"car.yaml:15:16: transport.interfaces[0]: must be an IPv4 address (got 'localhost')",
        "car.yaml:16:21: transport.discovery_server: must be ip:port (got '127.0.0.1')",
        "car.yaml:18:22: qos.imu.reliability: must be reliable or best_effort (got 'sometimes')",
        "car.yaml:18:48: qos.imu.history_depth: must be >= 1 and <= 100000 (got '0')",
        "car.yaml:19:10: qos.lidar: no component of this file publishes or subscribes this topic "
        "(got 'car/lidar')"}},
      {"--set errors",
       kValid,
       {"components.t.parameters.rate_hz=-5", "oops", "components.t.type.x=1"},
       {"--set: oops: must be key.path=value (got oops)",
        "--set: components.t.type.x: 'type' is not a mapping, cannot set a key below it (got "
        "components.t.type.x=1)",
        "--set components.t.parameters.rate_hz: components.t.parameters.rate_hz: must be >= 0.1 Hz "
        "and <= 10000 Hz (got '-5')"}},
      {"--set repairs the file",
       replace(kValid, "rate_hz: 20", "rate_hz: 50000"),
       {"components.t.parameters.rate_hz=100"},
       {}},
      {"security block",
       replace(kValid, "vehicle: car\n",
               "vehicle: car\nsecurity:\n  protection: {sensor: secret, video: none}\n"
               "  discovery: 3\n  keys: x\n"),
       {},
       {"car.yaml:5:3: security.keys: unknown key (allowed: directory, protection, discovery, "
        "rtps)",
        "car.yaml:3:3: security.directory: required key missing (the folder `fusion security "
        "init FILE --out DIR` made)",
        "car.yaml:3:32: security.protection.video: unknown key (allowed: sensor, estimate, "
        "command, health)",
        "car.yaml:3:24: security.protection.sensor: must be one of: none, sign, encrypt (got "
        "'secret')",
        "car.yaml:4:14: security.discovery: must be one of: none, sign, encrypt (got '3')"}},
  };
  unsetenv("FUSION_DOMAIN_ID");
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(problems(c.yaml, c.sets), c.expected);
  }
}

TEST(LaunchValidation, MissingFileAndDomainEnvironment) {
  try {
    loadLaunchFile("/nonexistent/car.yaml");
    FAIL() << "no error";
  } catch (const LaunchError& e) {
    EXPECT_STREQ(e.what(),
                 "1 problem in the launch configuration:\n  /nonexistent/car.yaml: "
                 "(document): cannot read the file");
  }
  setenv("FUSION_DOMAIN_ID", "999", 1);
  EXPECT_EQ(
      problems(kValid),
      std::vector<std::string>{"FUSION_DOMAIN_ID: domain: must be an integer in 0..232 (got 999)"});
  unsetenv("FUSION_DOMAIN_ID");
}

TEST(LaunchValidation, TopicResolution) {
  EXPECT_EQ(resolveTopic("imu", "car", "t"), "car/imu");
  EXPECT_EQ(resolveTopic("/fleet/imu", "car", "t"), "fleet/imu");
  EXPECT_EQ(resolveTopic("{instance}/health", "car", "gnss1"), "car/gnss1/health");
}

// The master's cross-component rules: sum of betas, a beta that disagrees with the local's own,
// an unknown local, a local of the wrong type — each refused before anything starts.
TEST(LaunchValidation, FederatedBetasAndLocalsAreCheckedAcrossComponents) {
  const std::string yaml = R"(vehicle: car
components:
  a: {type: ins_filter, parameters: {beta: 0.5}}
  b: {type: ins_filter, parameters: {beta: 0.3}}
  t: {type: example_ticker}
  m: {type: integration_filter, parameters: {locals: "a,b,t,ghost", betas: [0.5, 0.4, 0.1, 0.2]}}
nodes:
  n: {components: [a, b, t, m]}
)";
  try {
    loadLaunchString(yaml, "car.yaml");
    FAIL() << "inconsistent betas must be refused";
  } catch (const LaunchError& e) {
    std::vector<std::string> got;
    for (const auto& i : e.issues())
      got.push_back(i.str());
    EXPECT_EQ(got, (std::vector<std::string>{
                       "car.yaml:6:6: components.m.parameters.betas: sum(betas) + beta_master must "
                       "be 1 (got 1.200000)",
                       "car.yaml:6:6: components.m.parameters.betas: beta of b is 0.300000 in its "
                       "own parameters but 0.400000 here",
                       "car.yaml:6:6: components.m.parameters.locals: 't' is a example_ticker, not "
                       "an ins_filter",
                       "car.yaml:6:6: components.m.parameters.locals: unknown component 'ghost'"}));
  }
}

// The time contract's grid rule: the master fuses at grid times every local publishes, so its
// period must be a whole multiple of each local's publish period; and a removed parameter names
// what replaces it.
TEST(LaunchValidation, MasterPeriodMustBeAMultipleOfEveryLocalsPublishPeriod) {
  const std::string yaml = R"(vehicle: car
components:
  a: {type: ins_filter, parameters: {beta: 0.5, publish_rate_hz: 3}}
  b: {type: ins_filter, parameters: {beta: 0.5, publish_rate_hz: 20}}
  m: {type: integration_filter, parameters: {locals: "a,b", betas: [0.5, 0.5], rate_hz: 1}}
nodes:
  n: {components: [a, b, m]}
)";
  auto issues = [](const std::string& text) {
    std::vector<std::string> got;
    try {
      loadLaunchString(text, "car.yaml");
    } catch (const LaunchError& e) {
      for (const auto& i : e.issues())
        got.push_back(i.str());
    }
    return got;
  };
  EXPECT_EQ(issues(yaml),
            (std::vector<std::string>{
                "car.yaml:5:6: components.m.parameters.rate_hz: the master fuses at grid times "
                "every local publishes: its period (1000000000 ns) must be a whole multiple of "
                "a.publish_rate_hz's period (333333333 ns); e.g. a local publish rate that is a "
                "whole multiple of rate_hz"}));
  // 1 Hz over 20 Hz and 10 Hz locals is fine.
  std::string ok = yaml;
  ok.replace(ok.find("publish_rate_hz: 3"), 18, "publish_rate_hz: 10");
  EXPECT_TRUE(issues(ok).empty());
  // The removed max_age_s names what replaces it.
  std::string old = ok;
  old.replace(old.find("rate_hz: 1}"), 11, "rate_hz: 1, max_age_s: 1.5}");
  const auto got = issues(old);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].rfind("car.yaml:5:", 0), 0u) << got[0];
  EXPECT_NE(got[0].find("components.m.parameters.max_age_s: removed: "), std::string::npos)
      << got[0];
  EXPECT_NE(got[0].find("dead_after_s"), std::string::npos) << got[0];
}

// The mixed-unit lists of ins_filter became named scalars: a launch file that still sets a list
// is refused, located, with the names (and units) that replace it.
TEST(LaunchValidation, TheFormerMixedUnitListsAreRefusedWithTheScalarsThatReplaceThem) {
  const std::string yaml = R"(vehicle: car
components:
  f:
    type: ins_filter
    parameters:
      initial_sigma: [5, 0.5, 0.02, 0.2, 0.05, 0.1]
      mag_disturbance_limits: [0.05, 3]
      imu_gap_motion_std: [2, 10]
      initial_position: [47, 8, 400]
nodes:
  n: {components: [f]}
)";
  std::vector<std::string> got;
  try {
    loadLaunchString(yaml, "car.yaml");
  } catch (const LaunchError& e) {
    for (const auto& i : e.issues())
      got.push_back(i.str());
  }
  ASSERT_EQ(got.size(), 4u);
  const std::vector<std::pair<std::string, std::vector<std::string>>> want = {
      {"car.yaml:6:7: components.f.parameters.initial_sigma: removed: ",
       {"initial_position_sigma_m", "initial_velocity_sigma_mps", "initial_tilt_sigma_rad",
        "initial_heading_sigma_rad", "initial_gyro_bias_sigma_dps",
        "initial_accel_bias_sigma_mps2"}},
      {"car.yaml:7:7: components.f.parameters.mag_disturbance_limits: removed: ",
       {"mag_field_magnitude_tolerance_percent", "times 100", "mag_inclination_tolerance_deg"}},
      {"car.yaml:8:7: components.f.parameters.imu_gap_motion_std: removed: ",
       {"imu_gap_accel_std_mps2", "imu_gap_rate_std_dps"}},
      {"car.yaml:9:7: components.f.parameters.initial_position: removed: ",
       {"position_source: param", "initial_latitude_deg", "initial_longitude_deg",
        "initial_height_m"}}};
  for (std::size_t k = 0; k < want.size(); ++k) {
    EXPECT_EQ(got[k].rfind(want[k].first, 0), 0u) << got[k];
    for (const auto& name : want[k].second)
      EXPECT_NE(got[k].find(name), std::string::npos) << name << " not in: " << got[k];
  }
  // The scalars themselves are accepted.
  const std::string now = R"(vehicle: car
components:
  f:
    type: ins_filter
    parameters: {initial_position_sigma_m: 1, initial_gyro_bias_sigma_dps: 0.1,
                 mag_field_magnitude_tolerance_percent: 8, imu_gap_rate_std_dps: 20,
                 position_source: param, initial_latitude_deg: 47.4, initial_height_m: 410}
nodes:
  n: {components: [f]}
)";
  EXPECT_NO_THROW(loadLaunchString(now, "car.yaml"));
}

// Hostile names: a 50,000-character vehicle name crashed `fusion check` (std::regex
// recursion); over-long names and topics are refused with the value shown cut, never a crash.
TEST(LaunchValidation, HugeNamesAreRefusedReadablyNotCrashed) {
  const std::string huge(50'000, 'a');
  const auto v = problems(replace(kValid, "vehicle: car", "vehicle: " + huge));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0],
            "car.yaml:1:10: vehicle: must match [a-z][a-z0-9_]* (at most 64 characters) (got '" +
                std::string(60, 'a') + "...' (50000 characters))");
  // (A YAML implicit key is at most 1024 characters: 500 for an instance name.)
  const auto c = problems(replace(kValid, "  r:\n", "  " + std::string(500, 'a') + ":\n"));
  ASSERT_FALSE(c.empty());
  EXPECT_NE(c[0].find("components: instance name must match [a-z][a-z0-9_]* (at most 64 "
                      "characters) (got '" +
                      std::string(60, 'a') + "...' (500 characters))"),
            std::string::npos)
      << c[0];
  for (const auto& m : c)
    EXPECT_LT(m.size(), 400u) << "a message carries the whole name: " << m;
  const auto t = problems(replace(kValid, "    type: example_relay\n",
                                  "    type: example_relay\n    topics: {in: " + huge + "}\n"));
  ASSERT_FALSE(t.empty());
  EXPECT_NE(t[0].find("must be a topic name"), std::string::npos) << t[0];
  // The limits themselves: 64 characters is a name, 65 is not.
  EXPECT_TRUE(
      problems(replace(kValid, "vehicle: car", "vehicle: " + std::string(64, 'v'))).empty());
  EXPECT_EQ(problems(replace(kValid, "vehicle: car", "vehicle: " + std::string(65, 'v'))).size(),
            1u);
}

// What YAML accepts but a launch file cannot mean: a key given twice (one value would
// be ignored), a second document (ignored), an explicit tag; and a directory as the file. Each
// refused at its line and column.
TEST(LaunchValidation, DuplicateKeysSecondDocumentsAndTagsAreRefusedWhereTheyAre) {
  const auto p =
      problems(replace(kValid, "      rate_hz: 20\n", "      rate_hz: 20\n      rate_hz: 5\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0],
            "car.yaml:7:7: (document): duplicate key (first at line 6): one of them would "
            "be ignored (got 'rate_hz')");
  const auto c =
      problems(replace(kValid, "  r:\n    type: example_relay\n",
                       "  r:\n    type: example_relay\n  t:\n    type: example_relay\n"));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NE(c[0].find("car.yaml:9:3: (document): duplicate key (first at line 3)"),
            std::string::npos)
      << c[0];
  const auto top = problems(std::string(kValid) + "vehicle: other\n");
  ASSERT_EQ(top.size(), 1u);
  EXPECT_NE(top[0].find("duplicate key (first at line 1)"), std::string::npos) << top[0];
  const auto d = problems(std::string(kValid) + "---\nvehicle: second\n");
  ASSERT_EQ(d.size(), 1u);
  // At the `---` that begins it.
  EXPECT_NE(d[0].find("car.yaml:14:1: (document): a second YAML document"), std::string::npos)
      << d[0];
  // yaml-cpp 0.7's LoadAll loops for ever, allocating, on a lone comma (found by
  // tests/fuzz/fuzz_launch): refused at once instead.
  const auto comma = problems(",\n");
  ASSERT_EQ(comma.size(), 1u);
  EXPECT_NE(comma[0].find("a second YAML document"), std::string::npos) << comma[0];
  const auto t = problems(replace(kValid, "rate_hz: 20", "rate_hz: !custom 20"));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NE(t[0].find("a YAML tag is not part of a launch file (got !custom)"), std::string::npos)
      << t[0];
  try {
    fusion::runtime::loadLaunchFile(std::filesystem::temp_directory_path().string());
    ADD_FAILURE() << "a directory was loaded as a launch file";
  } catch (const LaunchError& e) {
    ASSERT_EQ(e.issues().size(), 1u);
    EXPECT_NE(e.issues()[0].str().find("is not a regular file (a directory?)"), std::string::npos)
        << e.issues()[0].str();
  }
  EXPECT_TRUE(problems(kValid).empty());
}

// `fusion check` finds what a driver would refuse only at start: a sim source without
// a scenario, a scenario that is a folder, a scenario file with its own problems (each of them
// located in the scenario file).
TEST(LaunchValidation, ScenarioFilesAreCheckedWithTheLaunchFile) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("fusion-scenario-check-" + std::to_string(getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  const std::string base = "vehicle: car\ncomponents:\n  imu:\n    type: imu\n    parameters:\n";
  const std::string tail = "nodes:\n  a:\n    components: [imu]\n";
  auto with = [&](const std::string& params) { return problems(base + params + tail); };
  const auto none = with("      source: sim\n");
  ASSERT_EQ(none.size(), 1u);
  EXPECT_NE(none[0].find("imu.parameters.scenario: required with source sim"), std::string::npos)
      << none[0];
  const auto folder = with("      source: sim\n      scenario: " + dir + "\n");
  ASSERT_EQ(folder.size(), 1u);
  EXPECT_NE(folder[0].find("must be a scenario file, not a folder"), std::string::npos)
      << folder[0];
  std::ofstream(dir + "/bad.yaml") << "seed: 1\nrate: -5\n";
  const auto bad = with("      source: sim\n      scenario: " + dir + "/bad.yaml\n");
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(
      bad[0].find("the scenario file is refused: " + dir + "/bad.yaml:2:1: rate: unknown key"),
      std::string::npos)
      << bad[0];
  const auto nocsv = with("      source: replay\n      file: " + dir + "\n");
  ASSERT_EQ(nocsv.size(), 1u);
  EXPECT_NE(nocsv[0].find("imu.parameters.file: a sensor-log folder without imu.csv"),
            std::string::npos)
      << nocsv[0];
  const auto nofile = with("      source: replay\n");
  ASSERT_EQ(nofile.size(), 1u);
  EXPECT_NE(nofile[0].find("imu.parameters.file: required with source replay"), std::string::npos)
      << nofile[0];
  std::filesystem::remove_all(dir);
}

TEST(LaunchValidation, ARecorderOutputDirThatIsAFileIsFoundAtCheckTime) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("fusion-outdir-check-" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/runs") << "a file where the runs folder should be\n";
  auto with = [&](const std::string& out) {
    return problems("vehicle: car\ncomponents:\n  rec: {type: recorder, parameters: {output_dir: " +
                    out + "}}\nnodes:\n  a: {components: [rec]}\n");
  };
  const auto file = with(dir + "/runs");
  ASSERT_EQ(file.size(), 1u);
  EXPECT_NE(file[0].find("rec.parameters.output_dir: is a file, not a folder"), std::string::npos)
      << file[0];
  const auto below = with(dir + "/runs/today");
  ASSERT_EQ(below.size(), 1u);
  EXPECT_NE(below[0].find("cannot be made: " + dir + "/runs is a file"), std::string::npos)
      << below[0];
  EXPECT_TRUE(with(dir + "/new/runs").empty());  // to be created: fine
  std::filesystem::remove_all(dir);
}

TEST(LaunchValidation, AFileOfManyProblemsPrintsTheFirstHundredAndAHugeValueItsStart) {
  std::string yaml = "vehicle: car\ncomponents:\n  t:\n    type: example_ticker\n    parameters:\n";
  for (int k = 0; k < 250; ++k)
    yaml += "      no_such_key_" + std::to_string(k) + ": 1\n";
  yaml += "nodes:\n  a: {components: [t]}\n";
  try {
    loadLaunchString(yaml, "many.yaml");
    FAIL();
  } catch (const LaunchError& e) {
    EXPECT_EQ(e.issues().size(), 250u);  // every one is kept
    const std::string w = e.what();
    EXPECT_NE(w.find("250 problems in the launch configuration"), std::string::npos);
    EXPECT_NE(w.find("... and 150 more (the first 100 are shown"), std::string::npos) << w;
    EXPECT_EQ(w.find("no_such_key_100"), std::string::npos);
  }
  const std::string huge(50000, 'v');
  const auto p = problems(
      "vehicle: car\ncomponents:\n  t: {type: example_ticker, parameters: "
      "{rate_hz: " +
      huge + "}}\nnodes:\n  a: {components: [t]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_LT(p[0].size(), 400u) << p[0].size();
  EXPECT_NE(p[0].find("(50000 characters)"), std::string::npos) << p[0];
}

// The topic graph DDS-Security permissions are made from: each node publishes what its
// components publish (and their heartbeats) and subscribes to what they subscribe to; a missing
// security folder is a located problem that says how to make it.
TEST(LaunchValidation, SecurityTopicGraphAndMissingFolder) {
  unsetenv("FUSION_DOMAIN_ID");
  const LaunchConfig cfg =
      loadLaunchString(replace(kValid, "vehicle: car\n",
                               "vehicle: car\nsecurity:\n  directory: /nonexistent/sec\n"
                               "  protection: {health: sign}\n"),
                       "car.yaml");
  ASSERT_TRUE(cfg.security.enabled);
  EXPECT_EQ(cfg.security.protection.at(QosRole::kHealth), Protection::kSign);
  EXPECT_EQ(cfg.security.protection.at(QosRole::kSensor), Protection::kNone);
  EXPECT_EQ(cfg.security.rtps, Protection::kEncrypt);
  EXPECT_EQ(cfg.node("a")->transport.security.certificate, "/nonexistent/sec/nodes/a/cert.pem");
  const auto g = topicGraph(cfg);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g.at("a").publish, (std::set<std::string>{"car/imu", "car/t/heartbeat"}));
  EXPECT_TRUE(g.at("a").subscribe.empty());
  EXPECT_EQ(g.at("b").subscribe, (std::set<std::string>{"car/imu"}));
  EXPECT_EQ(g.at("b").publish, (std::set<std::string>{"car/imu_relayed", "car/r/heartbeat"}));
  const auto issues = checkSecurity(cfg);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].str(),
            "car.yaml:3:14: security.directory: no such folder (make it with `fusion security "
            "init car.yaml --out /nonexistent/sec`) (got /nonexistent/sec)");
  // The governance: whole messages encrypted, the health class signed per sample on top, the
  // sensor class (the ticks) only access-controlled.
  const std::string gov = governanceXml(cfg);
  EXPECT_NE(gov.find("<rtps_protection_kind>ENCRYPT</rtps_protection_kind>"), std::string::npos);
  EXPECT_NE(gov.find("<allow_unauthenticated_participants>false"), std::string::npos);
  const auto rule = [&](const std::string& topic) {
    const auto at = gov.find("<topic_expression>" + topic + "</topic_expression>");
    return at == std::string::npos ? std::string()
                                   : gov.substr(at, gov.find("</topic_rule>", at) - at);
  };
  EXPECT_NE(rule("car/t/heartbeat").find("<data_protection_kind>SIGN"), std::string::npos);
  EXPECT_NE(rule("car/imu").find("<data_protection_kind>NONE"), std::string::npos);
  EXPECT_NE(rule("car/imu").find("<enable_write_access_control>true"), std::string::npos);
}

// Shapes the checks did not expect (found by tests/fuzz/fuzz_scenario: a key looked up in a
// scalar threw YAML::BadSubscript out of the loader) end as located errors, and a scenario
// that is a device is not read for ever.
TEST(LaunchValidation, AScenarioOfAnUnexpectedShapeOrADeviceIsALocatedError) {
  try {
    fusion::scenario::loadScenarioString(
        "name: x\nsegments:\n  - {type: stationary, duration_s: 10}\nimu:\n"
        "  rate_hz: 100\n  gyro: 5\n",
        "s.yaml");
    FAIL() << "accepted";
  } catch (const LaunchError& e) {
    ASSERT_FALSE(e.issues().empty());
    EXPECT_NE(e.issues()[0].str().find("s.yaml:6:"), std::string::npos) << e.issues()[0].str();
  }
  try {
    fusion::scenario::loadScenarioFile("/dev/zero");
    FAIL() << "accepted";
  } catch (const LaunchError& e) {
    EXPECT_NE(e.issues()[0].str().find("not a regular file"), std::string::npos)
        << e.issues()[0].str();
  }
}

// Hostile launch files, each refused at once with its location: an alias bomb (ten levels of
// nine aliases: 577 bytes that a walk of the tree visits 9^10 times), a device, a FIFO, a path
// of 10^6 characters, a run folder outside output_dir, a relay onto its own input.
TEST(LaunchValidation, HostileFilesAreRefusedAtOnceWithTheirLocation) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 10; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k)
      bomb += (k ? ", *a" : "*a") + std::to_string(i - 1);
    bomb += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto p = problems(bomb + "vehicle: car\ncomponents: {}\nnodes: {}\n");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("car.yaml:7:"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("more than 1,000,000 YAML nodes once its aliases are expanded"),
            std::string::npos)
      << p[0];
  std::string deep = "vehicle: car\nx: ";
  for (int i = 0; i < 100; ++i)
    deep += "[";
  for (int i = 0; i < 100; ++i)
    deep += "]";
  p = problems(deep + "\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("nested deeper than 64 levels"), std::string::npos) << p[0];

  const std::string fifo = "/tmp/fusion-test-fifo-" + std::to_string(getpid());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto replay = [](const std::string& file) {
    return "vehicle: car\ncomponents:\n  imu: {type: imu, parameters: {source: replay, file: " +
           file + ", columns: {time: t}}}\nnodes:\n  a: {components: [imu]}\n";
  };
  for (const std::string& f : {std::string("/dev/zero"), fifo}) {
    p = problems(replay(f));
    ASSERT_EQ(p.size(), 1u) << f;
    EXPECT_EQ(p[0],
              "car.yaml:3:55: components.imu.parameters.file: is not a regular file or "
              "folder (a device, FIFO or socket would never end or would block): " +
                  f + " (got '" + f + "')");
  }
  std::filesystem::remove(fifo);
  p = problems(replay(std::string(1'000'000, 'a')));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("car.yaml:3:55: components.imu.parameters.file: path longer than 4095 "
                      "characters (1000000)"),
            std::string::npos)
      << p[0].substr(0, 300);
  p = problems(replay(std::string(300, 'b') + "/x.csv"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("a name in the path is longer than 255 characters (300)"), std::string::npos)
      << p[0].substr(0, 300);

  p = problems(
      "vehicle: car\ncomponents:\n  t: {type: example_ticker}\n  rec: {type: recorder, "
      "parameters: {record: imu, run_name: ../../x}}\nnodes:\n  a: {components: [t, rec]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("components.rec.parameters.run_name: must be one folder name inside "
                      "output_dir"),
            std::string::npos)
      << p[0];

  p = problems(
      "vehicle: car\ncomponents:\n  t: {type: example_ticker}\n  r: {type: example_relay, topics: "
      "{in: loop, out: loop}}\nnodes:\n  a: {components: [t, r]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0],
            "car.yaml:4:6: components.r: its data topics form a cycle: r -> (car/loop) -> r "
            "(each would wait for the other's data, or feed back its own): break it");
}

// What `launch` refuses, `check` refuses: a recorder asked for a heartbeat (the runtime's, not a
// recordable topic) is refused at check, naming it and what is published.
TEST(LaunchValidation, CheckRefusesARecordedTopicThatLaunchWouldRefuse) {
  const auto p = problems(
      "vehicle: car\ncomponents:\n  t: {type: example_ticker}\n  rec: {type: recorder, "
      "parameters: {record: t/heartbeat}}\nnodes:\n  a: {components: [t, rec]}\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("components.rec.parameters.record: no component of this launch file "
                      "publishes 'car/t/heartbeat' (a heartbeat is the runtime's"),
            std::string::npos)
      << p[0];
}

// A live_view in a secured vehicle reads with its node's identity: that node may publish nothing
// but heartbeats (its permissions then grant no write into the vehicle), else a located error
// that says to give it a node of its own. Its node subscribes to every topic and heartbeat of
// the file (the topic graph the permissions are made from).
TEST(LaunchValidation, ASecuredLiveViewReadsWithAReadOnlyIdentity) {
  unsetenv("FUSION_DOMAIN_ID");
  const std::string secured =
      replace(kValid, "vehicle: car\n", "vehicle: car\nsecurity:\n  directory: /nonexistent/sec\n");
  const std::string with_view =
      replace(replace(secured, "  r:\n", "  live: {type: live_view}\n  r:\n"), "components: [t]",
              "components: [t, live]");
  const auto p = problems(with_view);
  ASSERT_EQ(p.size(), 1u) << (p.empty() ? "" : p[0]);
  EXPECT_NE(p[0].find("components.live.type: in a launch file with security:, a live_view reads "
                      "with a read-only identity, but its node 'a' also holds 't', which "
                      "publishes car/imu: put the live_view in a node of its own"),
            std::string::npos)
      << p[0];
  const std::string own = replace(replace(secured, "  r:\n", "  live: {type: live_view}\n  r:\n"),
                                  "nodes:\n", "nodes:\n  view:\n    components: [live]\n");
  const LaunchConfig cfg = loadLaunchString(own, "car.yaml");
  const auto g = topicGraph(cfg);
  EXPECT_EQ(g.at("view").publish, (std::set<std::string>{"car/live/heartbeat"}));
  EXPECT_EQ(g.at("view").subscribe, (std::set<std::string>{"car/imu", "car/imu_relayed",
                                                           "car/r/heartbeat", "car/t/heartbeat"}));
  // Without security the view may share any node; a topic it cannot serve is refused.
  EXPECT_TRUE(problems(replace(replace(kValid, "  r:\n", "  live: {type: live_view}\n  r:\n"),
                               "components: [t]", "components: [t, live]"))
                  .empty());
  const auto q = problems(replace(replace(kValid, "  r:\n",
                                          "  live: {type: live_view, parameters: {topics: "
                                          "\"imu,nope\"}}\n  r:\n"),
                                  "components: [t]", "components: [t, live]"));
  ASSERT_EQ(q.size(), 1u);
  EXPECT_NE(q[0].find("components.live.parameters.topics: 'nope' is not published"),
            std::string::npos)
      << q[0];
}
