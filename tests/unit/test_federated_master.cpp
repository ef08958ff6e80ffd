// core/nav FederatedMaster: the master's decisions are a function of the locals' streams alone.
// Three synthetic locals publish at 10 Hz on the master's 1 s grid: one aligns late (markers
// first), one has a 40 m fault for 12 s (isolated, then re-admitted), one re-centres, and one
// restarts (sequence numbers begin again: probation). Hundreds of random interleavings of the
// three streams, with decide() called at random moments, must give byte-identical decisions; a
// killed local is waited for until the caller marks it dead, and the verdicts say which.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <sstream>

#include "fusion/nav/federated_master.hpp"

namespace fn = fusion::nav;
using fn::Vec3;

namespace {

constexpr int64_t kSec = 1'000'000'000;

struct Stream {
  std::vector<fn::LocalSample> samples;
};

fn::NavEstimate truthAt(int64_t t) {
  fn::NavEstimate e;
  e.t_ns = t;
  e.s.pos = fn::wgs84::fromDegrees(47.4, 8.5, 400);
  e.s.v_n = Vec3(5, 1, 0);
  fn::ErrorVector d = fn::ErrorVector::Zero();
  d.segment<3>(0) = e.s.v_n * (static_cast<double>(t) * 1e-9);
  e = fn::applyError(e, d);
  e.t_ns = t;
  return e;
}

// A local: estimates with errors drawn from its covariance from `aligned_s` on (markers before),
// an offset of `fault_m` north during [fault_from_s, fault_to_s), a restart at `restart_s`.
Stream local(uint64_t seed, double sigma, double aligned_s, double fault_m, double fault_from_s,
             double fault_to_s, double restart_s, double recentre_s, double end_s) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Stream st;
  uint64_t seq = 0;
  uint32_t recentred = 0;
  for (int64_t t = 0; t <= static_cast<int64_t>(end_s * kSec); t += kSec / 10) {
    const double ts = static_cast<double>(t) * 1e-9;
    if (restart_s > 0 && std::abs(ts - restart_s) < 1e-9) seq = 0;
    if (recentre_s > 0 && std::abs(ts - recentre_s) < 1e-9) ++recentred;
    fn::LocalSample s;
    s.t_ns = t;
    s.seq = seq++;
    s.recentred = recentred;
    s.has_estimate = ts >= aligned_s;
    if (s.has_estimate) {
      fn::ErrorVector d;
      for (int i = 0; i < 15; ++i)
        d(i) = sigma * n(rng) * (i < 3 ? 1.0 : 0.01);
      if (ts >= fault_from_s && ts < fault_to_s) d(0) += fault_m;
      s.estimate = fn::applyError(truthAt(t), d);
      s.estimate.t_ns = t;
      fn::ErrorVector sd;
      for (int i = 0; i < 15; ++i)
        sd(i) = sigma * (i < 3 ? 1.0 : 0.01);
      s.estimate.P = sd.array().square().matrix().asDiagonal();
    }
    st.samples.push_back(s);
  }
  return st;
}

std::vector<Stream> streams() {
  return {local(1, 1.0, 5.0, 0, 0, 0, 0, 0, 80),            // a: aligned at 5 s
          local(2, 2.0, 12.0, 40.0, 30.0, 42.0, 0, 0, 80),  // b: late, faulty 30-42 s
          local(3, 1.5, 5.0, 0, 0, 0, 55.0, 20.0, 80)};  // c: re-centres at 20 s, restarts at 55 s
}

fn::FederatedMasterConfig config() {
  fn::FederatedMasterConfig c;
  c.locals = {"a", "b", "c"};
  c.period_ns = kSec;
  return c;
}

// Every bit of every decision, as text.
std::string serialize(const std::vector<fn::MasterDecision>& ds) {
  std::ostringstream os;
  auto bits = [&](double v) {
    uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    os << std::hex << u << std::dec << ' ';
  };
  for (const auto& d : ds) {
    os << d.t_ns << ' ' << d.fused << ' ' << d.status << ' ' << d.detail << '\n';
    if (d.fused) {
      bits(d.estimate.s.pos.lat_rad);
      bits(d.estimate.s.pos.lon_rad);
      bits(d.estimate.s.pos.h_m);
      for (int i = 0; i < 3; ++i)
        bits(d.estimate.s.v_n[i]);
      for (int i = 0; i < 15 * 15; ++i)
        bits(d.estimate.P.data()[i]);
      os << '\n';
    }
    for (const auto& v : d.locals) {
      os << v.used << v.isolated << v.dead << v.has_estimate << ' ';
      bits(v.statistic);
      os << v.why << '\n';
    }
    for (const auto& e : d.events)
      os << "event " << e << '\n';
  }
  return os.str();
}

// Pushes the streams in a random interleaving (each stream in its own order), calling decide()
// at random moments.
std::string interleaved(const std::vector<Stream>& in, uint64_t seed) {
  fn::FederatedMaster m(config());
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> next(in.size(), 0);
  std::vector<fn::MasterDecision> out;
  for (;;) {
    std::vector<std::size_t> open;
    for (std::size_t i = 0; i < in.size(); ++i)
      if (next[i] < in[i].samples.size()) open.push_back(i);
    if (open.empty()) break;
    // Bursts: one local may run far ahead of the others (delays of any length).
    const std::size_t k = open[rng() % open.size()];
    const std::size_t burst = 1 + rng() % 40;
    for (std::size_t b = 0; b < burst && next[k] < in[k].samples.size(); ++b)
      EXPECT_EQ(m.push(k, in[k].samples[next[k]++]), fn::FederatedMaster::Take::kTaken);
    if (rng() % 3 == 0)
      for (auto& d : m.decide())
        out.push_back(std::move(d));
  }
  for (auto& d : m.decide())
    out.push_back(std::move(d));
  return serialize(out);
}

}  // namespace

TEST(FederatedMaster, DecisionsAreByteIdenticalUnderAnyInterleavingOfTheLocalsStreams) {
  const auto in = streams();
  const std::string reference = interleaved(in, 0);
  // The scenario did what it is for: fusion, isolation, re-admission, probation.
  EXPECT_NE(reference.find("isolated b"), std::string::npos);
  EXPECT_NE(reference.find("re-admitted b"), std::string::npos);
  EXPECT_NE(reference.find("c restarted"), std::string::npos);
  EXPECT_NE(reference.find("no estimate at t = 6.000 s"), std::string::npos);  // b aligning
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    const std::string got = interleaved(in, seed);
    if (got == reference) continue;
    std::size_t at = 0;
    while (at < got.size() && at < reference.size() && got[at] == reference[at])
      ++at;
    const std::size_t from =
        reference.rfind('\n', at) == std::string::npos ? 0 : reference.rfind('\n', at) + 1;
    FAIL() << "interleaving " << seed << " differs at byte " << at << ":\nexpected "
           << reference.substr(from, 300) << "\ngot      " << got.substr(from, 300);
  }
}

TEST(FederatedMaster, FusesOnlyGridTimesEveryLocalHasReachedAndSaysWhyALocalIsLeftOut) {
  fn::FederatedMaster m(config());
  const auto in = streams();
  for (std::size_t k = 0; k < 3; ++k)
    for (const auto& s : in[k].samples)
      if (s.t_ns <= 10 * kSec) m.push(k, s);
  auto d = m.decide();
  ASSERT_EQ(d.size(), 11u);  // 0..10 s
  EXPECT_FALSE(d[4].fused);  // nobody aligned before 5 s
  EXPECT_EQ(d[4].detail.rfind("no local has an estimate", 0), 0u) << d[4].detail;
  ASSERT_TRUE(d[5].fused);
  EXPECT_TRUE(d[5].locals[0].used);
  EXPECT_FALSE(d[5].locals[1].used);
  EXPECT_NE(d[5].locals[1].why.find("no estimate"), std::string::npos);
  EXPECT_EQ(d[5].status, 1);
  // Local a runs ahead alone: nothing more is decided until b and c reach the next grid time.
  for (const auto& s : in[0].samples)
    if (s.t_ns > 10 * kSec) m.push(0, s);
  EXPECT_TRUE(m.decide().empty());
  EXPECT_TRUE(m.waitingFor(1));
  EXPECT_TRUE(m.waitingFor(2));
  EXPECT_FALSE(m.waitingFor(0));
}

TEST(FederatedMaster, AKilledLocalIsWaitedForUntilMarkedDeadThenLeftOutAndNamed) {
  const auto in = streams();
  fn::FederatedMaster m(config());
  // c is killed at 25 s; a and b go on to the end.
  for (std::size_t k = 0; k < 3; ++k)
    for (const auto& s : in[k].samples)
      if (k != 2 || s.t_ns <= 25 * kSec) m.push(k, s);
  auto before = m.decide();
  ASSERT_EQ(before.back().t_ns, 25 * kSec);  // nothing past c's last sample
  EXPECT_TRUE(m.waitingFor(2));
  m.setDead(2, true, "nothing received for 5 s of wall time");
  auto after = m.decide();
  ASSERT_EQ(after.size(), 55u);  // 26..80 s
  for (const auto& d : after) {
    EXPECT_FALSE(d.locals[2].used);
    EXPECT_TRUE(d.locals[2].dead);
    EXPECT_NE(d.detail.find("c: dead (nothing received for 5 s"), std::string::npos) << d.detail;
  }
  // The same decisions as with every stream up to the kill.
  const std::string ref = interleaved(in, 7);
  EXPECT_EQ(ref.substr(0, serialize(before).size()), serialize(before));
  // c comes back: late samples are dropped and counted by the caller, new ones used again.
  EXPECT_EQ(m.push(2, in[2].samples[300]), fn::FederatedMaster::Take::kLate);
  EXPECT_FALSE(m.dead(2));
}

TEST(FederatedMaster, BackwardsSamplesAreDroppedAndARestartPutsTheLocalOnProbation) {
  fn::FederatedMasterConfig c = config();
  c.locals = {"a", "b"};
  fn::FederatedMaster m(c);
  const auto in = streams();
  for (std::size_t i = 0; i < 200; ++i) {
    m.push(0, in[0].samples[i]);
    m.push(1, in[0].samples[i]);  // two equal locals
  }
  fn::LocalSample old = in[0].samples[150];
  old.seq = 500;  // a higher sequence number with an older stamp: not a restart, backwards
  EXPECT_EQ(m.push(0, old), fn::FederatedMaster::Take::kBackwards);
  auto d = m.decide();
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d.back().status, 0);
  // b restarts (sequence back to 0) at 20 s: used again only after readmit_after passed tests.
  fn::LocalSample s = in[0].samples[200];
  s.seq = 0;
  m.push(0, in[0].samples[200]);
  m.push(1, s);
  for (std::size_t i = 201; i < 300; ++i) {
    m.push(0, in[0].samples[i]);
    fn::LocalSample r = in[0].samples[i];
    r.seq = i - 200;
    m.push(1, r);
  }
  const auto p = m.decide();
  ASSERT_GE(p.size(), 7u);
  EXPECT_NE(p[0].events.size(), 0u);
  for (int k = 0; k < 5; ++k)
    EXPECT_FALSE(p[static_cast<std::size_t>(k)].locals[1].used) << k;
  EXPECT_TRUE(p[5].locals[1].used);
}
