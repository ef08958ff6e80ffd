// A sample whose payload does not decode must not take its reader's process down. A participant
// of the test's own, with a type support of its own named "fusion::msg::Imu" (so that DDS matches
// it with the vehicle's readers) that writes a bad CDR encapsulation byte, publishes on the
// relay's input: fastcdr throws out of the generated deserialize(), which Fast DDS 2.9 does not
// catch (found by tests/fuzz/fuzz_wire). The runtime drops such a sample and counts it; the
// relay goes on relaying good samples.
#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "dds_probe.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using namespace fusion;
using namespace fusion::runtime;

namespace {

// "fusion::msg::Imu" on the wire, but every payload starts with encapsulation byte 0x07.
class MalformedImuType : public fdds::TopicDataType {
 public:
  MalformedImuType() {
    setName("fusion::msg::Imu");
    m_typeSize = 16;
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, SerializedPayload_t* payload) override {
    // Odd samples: a bad encapsulation byte (fastcdr throws); even ones: little-endian CDR,
    // four bytes where an Imu needs some 200 (the generated code returns false, and Fast DDS
    // 2.9 used to hand out the half-filled sample all the same).
    const unsigned char bytes[8] = {
        static_cast<unsigned char>(++n_ % 2 ? 0x07 : 0x00), 0x01, 0, 0, 1, 2, 3, 4};
    std::memcpy(payload->data, bytes, sizeof bytes);
    payload->length = sizeof bytes;
    return true;
  }
  bool deserialize(SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return 8u; };
  }
  void* createData() override { return new unsigned char[8]; }
  void deleteData(void* data) override { delete[] static_cast<unsigned char*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  int n_ = 0;
};

}  // namespace

TEST(Undecodable, AMalformedPayloadIsDroppedAndCountedAndTheReaderGoesOn) {
  fusion::test::testDomain();
  Node node(loadLaunchString(R"(vehicle: car
components:
  r:
    type: example_relay
    heartbeat_period_s: 0.1
nodes:
  n: {components: [r]}
)",
                             "test.yaml"),
            "n");
  node.start();

  // The malformed writer: loopback only, like the runtime's participants.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos pq = fdds::PARTICIPANT_QOS_DEFAULT;
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pq.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  fdds::DomainParticipant* dp = factory->create_participant(fusion::test::testDomain(), pq);
  ASSERT_NE(dp, nullptr);
  fdds::TypeSupport type(new MalformedImuType());
  ASSERT_EQ(type.register_type(dp), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = dp->create_topic("car/imu", "fusion::msg::Imu", fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = dp->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.history().depth = 100;
  fdds::DataWriter* bad = pub->create_datawriter(topic, wq);
  ASSERT_NE(bad, nullptr);

  fusion::test::Injector<msg::Imu> good(fusion::test::probe(), "car/imu");
  fusion::test::Collector<msg::Imu> out(fusion::test::probe(), "car/imu_relayed");
  fusion::test::Collector<msg::Heartbeat> hb(fusion::test::probe(), "car/r/heartbeat",
                                             defaultQos(QosRole::kHealth));
  ASSERT_TRUE(waitFor(
      [&] {
        fdds::PublicationMatchedStatus st;
        bad->get_publication_matched_status(st);
        // Both ends of both hops: a relayed sample written before the relay's writer has
        // matched the collector is lost (volatile), whatever the collector's side says (a CI
        // run lost all 5 that way).
        return st.current_count > 0 && node.matched("r", "in") >= 2 && out.matched() > 0 &&
               node.matched("r", "out") > 0 && good.waitMatched(1, std::chrono::milliseconds(1));
      },
      std::chrono::seconds(15)));

  unsigned char dummy[8] = {};
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE(bad->write(dummy));
  for (int i = 0; i < 5; ++i) {
    msg::Imu m;
    m.header().stamp_ns(1000 + i);
    ASSERT_TRUE(good.write(m));
  }
  // Every good sample relayed, every malformed one counted, the process alive.
  ASSERT_TRUE(out.waitFor(5, std::chrono::seconds(10)));
  EXPECT_TRUE(waitFor(
      [&] {
        auto h = hb.samples();
        return !h.empty() && fusion::test::counterOf(h.back(), "in_rejected_undecodable") == 20;
      },
      std::chrono::seconds(10)))
      << (hb.samples().empty()
              ? -1
              : fusion::test::counterOf(hb.samples().back(), "in_rejected_undecodable"));
  EXPECT_EQ(out.size(), 5u);
  dp->delete_contained_entities();
  factory->delete_participant(dp);
  node.stop();
}
