// Inside a node the runtime is what keeps a component to its own topics (a node's DDS identity
// grants what all its components publish): a component publishes only on the roles its
// describe() declares as published, with the declared type. A component that asks for a writer
// on any other role fails to configure, with its name and the role in the message, and its node
// does not start.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "dds_probe.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"

using namespace fusion;
using namespace fusion::runtime;

namespace {

// Reads GNSS fixes ("in") and publishes IMU samples ("out"); `attempt` says which writer it
// then asks for besides its own.
class Forger : public Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "test: asks the runtime for a writer it has no right to";
    s.params = {ParamSpec::String("attempt", "none").doc("none | undeclared | subscribed | type")};
    s.topics = {
        {"in", Direction::kSubscribe, WireTraits<msg::GnssFix>::name, "gnss", QosRole::kSensor,
         "fixes it reads"},
        {"out", Direction::kPublish, WireTraits<msg::Imu>::name, "forged_imu", QosRole::kSensor,
         "what it may publish"},
    };
    return s;
  }
  void configure() override {
    out_ = advertise<msg::Imu>("out");
    subscribe<msg::GnssFix>("in", [](const msg::GnssFix&) {});
    const std::string& attempt = params().getString("attempt");
    if (attempt == "undeclared") fix_ = advertise<msg::GnssFix>("gnss");
    if (attempt == "subscribed") fix_ = advertise<msg::GnssFix>("in");
    if (attempt == "type") fix_ = advertise<msg::GnssFix>("out");
  }

 private:
  Publisher<msg::Imu> out_;
  Publisher<msg::GnssFix> fix_;
};

std::string startWith(const std::string& attempt) {
  Node node(
      loadLaunchString(R"(vehicle: car
components:
  gnss: {type: gnss, parameters: {source: sim, scenario: )" +
                           std::string(FUSION_TEST_LAUNCH_DIR) + R"(/scenarios/short_drive.yaml}}
  forger: {type: test_forger, parameters: {attempt: )" +
                           attempt + R"(}}
nodes:
  n: {components: [gnss, forger]}
)",
                       "test.yaml"),
      "n");
  try {
    node.start();
  } catch (const std::exception& e) {
    return e.what();
  }
  node.stop();
  return "";
}

}  // namespace

FUSION_REGISTER_COMPONENT("test_forger", Forger)

TEST(WriterRights, AComponentPublishesOnlyOnTheRolesItDeclaresAsPublished) {
  fusion::test::testDomain();
  EXPECT_EQ(startWith("none"), "");  // its own role: the node starts
  const std::string undeclared = startWith("undeclared");
  EXPECT_NE(undeclared.find("component 'forger' (test_forger) failed to configure"),
            std::string::npos)
      << undeclared;
  EXPECT_NE(undeclared.find("topic role 'gnss' is not declared"), std::string::npos) << undeclared;
  const std::string subscribed = startWith("subscribed");
  EXPECT_NE(subscribed.find("role 'in' is declared as subscribed fusion::msg::GnssFix, but the "
                            "code uses it as published"),
            std::string::npos)
      << subscribed;
  const std::string type = startWith("type");
  EXPECT_NE(type.find("role 'out' is declared as published fusion::msg::Imu, but the code uses "
                      "it as published fusion::msg::GnssFix"),
            std::string::npos)
      << type;
}
