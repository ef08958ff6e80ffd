// core/live: the Foxglove WebSocket protocol's messages and a client's requests, subscriptions,
// the bounded send queue, the decimated paths and the dashboard's model. (The server itself is
// tested against Foxglove's own client and a browser: tests/live_view.)
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fusion/live/dashboard.hpp"
#include "fusion/live/protocol.hpp"
#include "fusion/live/send_queue.hpp"
#include "fusion/live/subscriptions.hpp"
#include "fusion/live/track.hpp"

using namespace fusion::live;
using nlohmann::json;

TEST(LiveProtocol, ServerMessagesAreTheSpecsShapes) {
  const json info = json::parse(serverInfoJson("s", {"time"}, {{"vehicle", "demo"}}, "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_EQ(info["metadata"]["vehicle"], "demo");
  EXPECT_EQ(info["sessionId"], "42");
  const json adv =
      json::parse(advertiseJson({{3, "/demo/imu", "cdr", "fusion/msg/Imu", "IDL", "ros2idl"}}));
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["id"], 3);
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "ros2idl");
  EXPECT_EQ(json::parse(statusJson(StatusLevel::kWarning, "x"))["level"], 1);
  // Invalid UTF-8 in a text is replaced, not thrown.
  EXPECT_NO_THROW(json::parse(statusJson(StatusLevel::kError, std::string("bad \xff byte"))));
  // Message data: opcode 1, u32 LE subscription, u64 LE time.
  const std::string h = messageDataHeader(0x01020304u, 0x1122334455667788ull);
  ASSERT_EQ(h.size(), 13u);
  EXPECT_EQ(static_cast<uint8_t>(h[0]), 1);
  EXPECT_EQ(static_cast<uint8_t>(h[1]), 0x04);
  EXPECT_EQ(static_cast<uint8_t>(h[4]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(h[5]), 0x88);
  EXPECT_EQ(static_cast<uint8_t>(h[12]), 0x11);
  const std::string t = timeFrame(5);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(static_cast<uint8_t>(t[0]), 2);
  EXPECT_EQ(static_cast<uint8_t>(t[1]), 5);
}

TEST(LiveProtocol, SubprotocolIsChosenFromTheOfferedList) {
  EXPECT_EQ(selectSubprotocol("foxglove.websocket.v1"), "foxglove.websocket.v1");
  EXPECT_EQ(selectSubprotocol("foxglove.sdk.v1, foxglove.websocket.v1"), "foxglove.websocket.v1");
  EXPECT_EQ(selectSubprotocol(" foxglove.sdk.v1 "), "foxglove.sdk.v1");
  EXPECT_EQ(selectSubprotocol("chat, superchat"), "");
  EXPECT_EQ(selectSubprotocol(""), "");
}

TEST(LiveProtocol, ClientRequestsParseOrAreRefusedWithTheirReason) {
  ClientRequest r;
  Refusal why;
  ASSERT_TRUE(parseClientRequest(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":5}]})", &r,
      &why));
  EXPECT_EQ(r.kind, ClientRequest::Kind::kSubscribe);
  ASSERT_EQ(r.subscribe.size(), 2u);
  EXPECT_EQ(r.subscribe[1].id, 7u);
  EXPECT_EQ(r.subscribe[1].channel, 5u);
  ASSERT_TRUE(parseClientRequest(R"({"op":"unsubscribe","subscriptionIds":[0, 7]})", &r, &why));
  EXPECT_EQ(r.unsubscribe, (std::vector<uint32_t>{0, 7}));
  const std::pair<const char*, const char*> bad[] = {
      {"{oops", "malformed_json"},
      {"[1,2]", "not_an_object"},
      {R"({"nop":1})", "no_op"},
      {R"({"op":7})", "no_op"},
      {R"({"op":"dance"})", "unknown_op"},
      {R"({"op":"advertise","channels":[]})", "unsupported_op"},
      {R"({"op":"setParameters","parameters":[]})", "unsupported_op"},
      {R"({"op":"fetchAsset","uri":"x","requestId":1})", "unsupported_op"},
      {R"({"op":"subscribe"})", "bad_field"},
      {R"({"op":"subscribe","subscriptions":[{"id":1}]})", "bad_field"},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "bad_field"},
      {R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", "bad_field"},
      {R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})", "bad_field"},
      {R"({"op":"unsubscribe","subscriptionIds":["a"]})", "bad_field"},
  };
  for (const auto& [text, reason] : bad) {
    EXPECT_FALSE(parseClientRequest(text, &r, &why)) << text;
    EXPECT_EQ(why.reason, reason) << text;
    EXPECT_FALSE(why.text.empty());
  }
}

TEST(LiveSubscriptions, OneSubscriptionPerChannelAndIdsNotReused) {
  Subscriptions s;
  auto exists = [](uint32_t c) { return c >= 1 && c <= 3; };
  ClientRequest r;
  r.subscribe = {{10, 1}, {11, 2}, {12, 9}, {10, 3}, {13, 1}};
  const auto refused = s.apply(r, exists);
  ASSERT_EQ(refused.size(), 3u);
  EXPECT_EQ(refused[0].reason, "unknown_channel");
  EXPECT_EQ(refused[1].reason, "subscription_id_in_use");
  EXPECT_EQ(refused[2].reason, "channel_already_subscribed");
  uint32_t id = 0;
  ASSERT_TRUE(s.find(2, &id));
  EXPECT_EQ(id, 11u);
  EXPECT_FALSE(s.find(3, &id));
  ClientRequest u;
  u.kind = ClientRequest::Kind::kUnsubscribe;
  u.unsubscribe = {11, 99};
  const auto r2 = s.apply(u, exists);
  ASSERT_EQ(r2.size(), 1u);
  EXPECT_EQ(r2[0].reason, "unknown_subscription");
  EXPECT_FALSE(s.find(2, &id));
  EXPECT_EQ(s.channels(), (std::vector<uint32_t>{1}));
  // An id is free again once unsubscribed.
  ClientRequest again;
  again.subscribe = {{11, 3}};
  EXPECT_TRUE(s.apply(again, exists).empty());
}

namespace {
Frame data(std::size_t bytes) {
  return Frame{true, true, std::string(13, 'h'), std::make_shared<const std::string>(bytes, 'x')};
}
Frame control() {
  return Frame{false, false, "{\"op\":\"status\"}", nullptr};
}
}  // namespace

TEST(LiveSendQueue, ASlowClientLosesTheOldestDataNeverTheFrameInFlightNorControl) {
  SendQueue q({4, 1 << 20, 3});
  EXPECT_EQ(q.push(control()).dropped, 0u);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(q.push(data(100)).dropped, 0u);
  const Frame* f = q.next();  // the control frame, in flight
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->droppable);
  const std::string* head = &f->head;
  // Full (4 frames, the one in flight counted): each new data frame displaces the oldest waiting.
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(q.push(data(100 + i)).dropped, 1u);
  EXPECT_EQ(q.dropped(), 10u);
  EXPECT_EQ(q.frames(), 4u);
  EXPECT_EQ(&f->head, head);     // the frame being written did not move
  EXPECT_EQ(q.next(), nullptr);  // one at a time
  q.done();
  // The newest three are what is left, in order.
  std::vector<std::size_t> sizes;
  while (const Frame* g = q.next()) {
    sizes.push_back(g->payload->size());
    q.done();
  }
  EXPECT_EQ(sizes, (std::vector<std::size_t>{107, 108, 109}));
  EXPECT_EQ(q.bytes(), 0u);
}

TEST(LiveSendQueue, BytesBoundTooAndControlOverflowClosesTheClient) {
  SendQueue q({1000, 1000, 2});
  EXPECT_EQ(q.push(data(400)).dropped, 0u);
  EXPECT_EQ(q.push(data(400)).dropped, 0u);
  EXPECT_EQ(q.push(data(400)).dropped, 1u);  // 3 x 413 > 1000: the oldest goes
  EXPECT_LE(q.bytes(), 1000u);
  EXPECT_EQ(q.push(data(2000)).dropped, 1u);  // can never fit: itself
  EXPECT_LE(q.peakBytes(), 1000u);
  EXPECT_FALSE(q.push(control()).overflow);
  EXPECT_FALSE(q.push(control()).overflow);
  EXPECT_TRUE(q.push(control()).overflow);
}

TEST(LiveTrack, AnHourOfSamplesStaysBoundedAndSpansTheWholeRun) {
  Track t(500, 10'000'000);
  const int64_t n = 3600 * 100;  // an hour at 100 Hz
  for (int64_t k = 0; k < n; ++k)
    t.add({k * 10'000'000, std::cos(k * 1e-4) * 100, std::sin(k * 1e-4) * 100});
  const auto p = t.points();
  EXPECT_LE(p.size(), 501u);
  EXPECT_GE(p.size(), 250u);
  EXPECT_EQ(p.front().t_ns, 0);
  EXPECT_EQ(p.back().t_ns, (n - 1) * 10'000'000);  // the newest always there
  for (std::size_t i = 1; i < p.size(); ++i)
    EXPECT_GT(p[i].t_ns, p[i - 1].t_ns);
  // Evenly spread: no gap more than twice the spacing reached.
  int64_t gap = 0;
  for (std::size_t i = 1; i + 1 < p.size(); ++i)
    gap = std::max(gap, p[i].t_ns - p[i - 1].t_ns);
  EXPECT_LE(gap, 2 * t.spacingNs());
}

TEST(LiveTrack, SigmaEllipseOfACovariance) {
  const Ellipse a = sigmaEllipse(4, 1, 0, 2);  // east 2 m, north 1 m sigma
  EXPECT_NEAR(a.major_m, 4, 1e-12);
  EXPECT_NEAR(a.minor_m, 2, 1e-12);
  EXPECT_NEAR(a.angle_rad, 0, 1e-12);
  const Ellipse b = sigmaEllipse(1, 4, 0, 1);  // along north
  EXPECT_NEAR(b.major_m, 2, 1e-12);
  EXPECT_NEAR(std::abs(b.angle_rad), M_PI / 2, 1e-12);
  const Ellipse c = sigmaEllipse(2.5, 2.5, 1.5, 1);  // 45 deg: eigenvalues 4 and 1
  EXPECT_NEAR(c.major_m, 2, 1e-12);
  EXPECT_NEAR(c.minor_m, 1, 1e-12);
  EXPECT_NEAR(c.angle_rad, M_PI / 4, 1e-12);
  const Ellipse d = sigmaEllipse(NAN, 1, 0, 2);
  EXPECT_EQ(d.major_m, 0);
}

TEST(LiveDashboard, EstimatorsMasterViewAidingAndWarnings) {
  DashboardConfig dc;
  dc.history_points = 100;
  dc.max_warnings = 3;
  Dashboard d(dc);
  d.setOrigin(fusion::nav::wgs84::fromDegrees(47, 8, 500));
  EstimateInput e;
  e.estimator = "local_gnss";
  e.t_ns = 10'000'000'000;
  e.lat_deg = 47.0 + 10.0 / 111'200;  // ~10 m north
  e.lon_deg = 8;
  e.alt_m = 500;
  e.P_ned[0][0] = 4;
  e.P_ned[1][1] = 1;
  d.estimate(e);
  d.noEstimate("local_mag", 10'000'000'000);
  d.sensorTime(10'500'000'000);
  HealthInput m;
  m.instance = "master";
  m.from_master = true;
  m.detail = "used: local_gnss; local_mag: isolated, recovering";
  d.health(m);
  HealthInput h;
  h.instance = "local_gnss";
  h.t_ns = 10'000'000'000;
  h.nis = 30;
  h.dof = 3;
  h.gate = 21.1;
  h.accepted = false;
  h.detail = "gnss_pos rejected: gated";
  d.health(h);
  HeartbeatInput hb;
  hb.instance = "local_mag";
  hb.type = "ins_filter";
  hb.status = 1;
  hb.message = "mag silent";
  for (int i = 0; i < 5; ++i) {
    hb.message = "problem " + std::to_string(i);
    d.heartbeat(hb);  // each new text is a warning; 3 kept
  }
  d.heartbeat(hb);  // the same text again: no new warning
  const json s = json::parse(d.stateJson(R"({"clients":1})"));
  EXPECT_NEAR(s["data_time_s"].get<double>(), 10.5, 1e-12);
  const auto& est = s["estimators"];
  ASSERT_EQ(est.size(), 2u);
  EXPECT_EQ(est[0]["name"], "local_gnss");
  EXPECT_EQ(est[0]["state"], "estimating");
  EXPECT_EQ(est[0]["fusion"], "fused");
  EXPECT_NEAR(est[0]["n_m"].get<double>(), 10, 0.1);
  EXPECT_NEAR(est[0]["e_m"].get<double>(), 0, 1e-6);
  EXPECT_NEAR(est[0]["lag_s"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(est[0]["sigma_n_m"].get<double>(), 2, 1e-12);
  EXPECT_NEAR(est[0]["ellipse"]["major_m"].get<double>(), 4, 1e-12);  // 2 sigma north
  EXPECT_NEAR(std::abs(est[0]["ellipse"]["angle_rad"].get<double>()), M_PI / 2, 1e-12);
  EXPECT_EQ(est[1]["name"], "local_mag");
  EXPECT_EQ(est[1]["state"], "aligning");
  EXPECT_EQ(est[1]["fusion"], "probation");
  ASSERT_EQ(s["aiding"].size(), 1u);
  EXPECT_EQ(s["aiding"][0]["source"], "gnss_pos");
  EXPECT_EQ(s["aiding"][0]["accepted"], false);
  EXPECT_NEAR(s["aiding"][0]["gate"].get<double>(), 21.1, 1e-12);
  ASSERT_EQ(s["warnings"].size(), 3u);
  EXPECT_EQ(s["warnings"][2]["text"], "problem 4");
  EXPECT_EQ(s["warnings"][2]["seq"], 5);
  EXPECT_EQ(d.warningsAfter(4).size(), 1u);
  d.warning(0, "local_mag", "problem 4");  // the same, logged as well: once in the list
  EXPECT_EQ(d.warningsAfter(4).size(), 1u);
  EXPECT_EQ(s["server"]["clients"], 1);
  // An inconsistent local is isolated, a dead one dead.
  m.detail = "used: local_mag; local_gnss: inconsistent (40.2 > 21.7)";
  d.health(m);
  EXPECT_EQ(json::parse(d.stateJson("{}"))["estimators"][0]["fusion"], "isolated");
  EXPECT_EQ(json::parse(d.stateJson("{}"))["estimators"][1]["fusion"], "fused");
}

TEST(LiveDashboard, FiveEstimatorsOverAnHourStayASmallMessage) {
  DashboardConfig dc;
  dc.history_points = 2000;
  Dashboard d(dc);
  for (int k = 0; k < 5; ++k)
    for (int64_t t = 0; t < 3600LL * 1'000'000'000; t += 100'000'000) {
      EstimateInput e;
      e.estimator = "f" + std::to_string(k);
      e.t_ns = t;
      e.lat_deg = 47 + 1e-4 * std::sin(t * 1e-12);
      e.lon_deg = 8 + 1e-4 * std::cos(t * 1e-12);
      e.P_ned[0][0] = e.P_ned[1][1] = 1;
      d.estimate(e);
      d.sensorTime(t);
    }
  for (int64_t t = 0; t < 3600LL * 1'000'000'000; t += 500'000'000)
    d.truth(t, fusion::nav::wgs84::fromDegrees(47, 8, 0));
  const std::string tracks = d.tracksJson();
  const json j = json::parse(tracks);
  for (int k = 0; k < 5; ++k)
    EXPECT_LE(j["paths"]["f" + std::to_string(k)].size(), 2001u);
  EXPECT_LE(j["truth"].size(), 2001u);
  EXPECT_LT(tracks.size(), 600'000u);  // 5 paths + truth at 2000 points
  EXPECT_LT(d.stateJson("{}").size(), 20'000u);
}
