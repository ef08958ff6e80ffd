// integration_filter: the federated master. At its own rate (a sample-time grid) it fuses the
// local filters' NavStates in information form over the locals that are alive, fresh and
// consistent:  P_f^-1 = sum P_i^-1,  x_f = x_ref (+) P_f sum P_i^-1 (x_i (-) x_ref),
// tests each local against the fused estimate (chi-square on position, velocity, attitude),
// isolates a local that fails or falls silent and re-admits it after it recovers, and in
// fusion-reset mode sends x_f and P_f back (each local keeps P_f / beta_i). Sample time drives
// every decision, so the same locals' streams give the same fused estimates at any speed.
#include <cmath>
#include <map>
#include <sstream>

#include "fusion/estimation/consistency.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "nav_state.hpp"

namespace fusion::components {
namespace {

using nav::InsEkf;
using nav::Vec3;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

class IntegrationFilter : public runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "federated master: information-weighted fusion of local filters, isolation, resets";
    s.params = {
        ParamSpec::String("locals", "")
            .mandatory()
            .doc("comma-separated instance names of the local filters (ins_filter)"),
        ParamSpec::DoubleList("betas", {})
            .mandatory()
            .range(1e-6, 1)
            .doc("information share of each local, in the order of `locals`"),
        ParamSpec::Double("beta_master", 0.0)
            .range(0, 1)
            .doc("the master's own share; sum(betas) + beta_master must be 1"),
        ParamSpec::String("mode", "no_reset")
            .oneOf({"no_reset", "fusion_reset"})
            .doc("no_reset: locals never reset (most fault tolerant); fusion_reset: x_f, P_f go "
                 "back"),
        ParamSpec::Double("rate_hz", 1.0)
            .range(0.01, 100)
            .withUnit("Hz")
            .doc("fusion rate, on a sample-time grid (a multiple of the locals' publish period)"),
        ParamSpec::Double("max_age_s", 1.5)
            .range(0.01, 3600)
            .withUnit("s")
            .doc("a local without a state for a fusion time once another local is this far past it "
                 "is silent"),
        ParamSpec::Double("consistency_probability", 0.999)
            .range(0.5, 1)
            .doc("chi-square test of each local against the fused estimate (9 dof)"),
        ParamSpec::Int("isolate_after", 3)
            .range(1, 1000)
            .doc("consecutive failed tests that isolate a local"),
        ParamSpec::Int("readmit_after", 5)
            .range(1, 1000)
            .doc("consecutive passed tests that re-admit it"),
        ParamSpec::Double("suspect_s", 30)
            .range(0, 3600)
            .withUnit("s")
            .doc("a local that re-centred on a measurement its gate had rejected (its reset rule; "
                 "NavState.recentred_counter) within this long is blamed first: when it fails "
                 "the consistency test it is left out at once and the others fused without it "
                 "(with two locals the test alone cannot tell which one is wrong)"),
    };
    s.topics = {
        {"nav", Direction::kPublish, runtime::WireTraits<msg::NavState>::name, "{instance}/nav",
         QosRole::kEstimate, "fused estimate"},
        {"health", Direction::kPublish, runtime::WireTraits<msg::FilterHealth>::name,
         "{instance}/health", QosRole::kHealth, "which locals were used and why any was not"},
        {"reset", Direction::kPublish, runtime::WireTraits<msg::FusionCommand>::name,
         "{instance}/reset", QosRole::kCommand, "fusion resets (fusion_reset mode)"},
    };
    s.check = [](const runtime::LaunchConfig& cfg, const std::string& inst) {
      std::vector<std::pair<std::string, std::string>> out;
      const auto& p = cfg.components.at(inst).params;
      const auto locals = runtime::splitList(p.getString("locals"));
      const auto& betas = p.getDoubleList("betas");
      if (betas.size() != locals.size())
        out.push_back({"parameters.betas", "needs one beta per local (" +
                                               std::to_string(locals.size()) + " locals, " +
                                               std::to_string(betas.size()) + " betas)"});
      double sum = p.getDouble("beta_master");
      for (double b : betas)
        sum += b;
      if (std::abs(sum - 1.0) > 1e-6)
        out.push_back({"parameters.betas",
                       "sum(betas) + beta_master must be 1 (got " + std::to_string(sum) + ")"});
      for (std::size_t i = 0; i < locals.size(); ++i) {
        const auto it = cfg.components.find(locals[i]);
        if (it == cfg.components.end()) {
          out.push_back({"parameters.locals", "unknown component '" + locals[i] + "'"});
          continue;
        }
        if (it->second.type != "ins_filter") {
          out.push_back({"parameters.locals",
                         "'" + locals[i] + "' is a " + it->second.type + ", not an ins_filter"});
          continue;
        }
        if (i < betas.size() && std::abs(it->second.params.getDouble("beta") - betas[i]) > 1e-9)
          out.push_back({"parameters.betas",
                         "beta of " + locals[i] + " is " +
                             std::to_string(it->second.params.getDouble("beta")) +
                             " in its own parameters but " + std::to_string(betas[i]) + " here"});
      }
      return out;
    };
    return s;
  }

  void configure() override {
    const auto& p = params();
    const auto names = runtime::splitList(p.getString("locals"));
    const auto& betas = p.getDoubleList("betas");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& cc = launchConfig().components.at(names[i]);
      const runtime::TopicBinding* b = cc.topic("nav");
      Local l;
      l.name = names[i];
      l.beta = betas[i];
      locals_.push_back(l);
      const std::size_t k = i;
      subscribeTopic<msg::NavState>(b->topic, b->qos,
                                    [this, k](const msg::NavState& m) { onLocal(k, m); });
    }
    period_ns_ = std::llround(1e9 / p.getDouble("rate_hz"));
    max_age_ns_ = std::llround(p.getDouble("max_age_s") * 1e9);
    threshold_ = estimation::chiSquareQuantile(p.getDouble("consistency_probability"), 9);
    isolate_after_ = static_cast<int>(p.getInt("isolate_after"));
    suspect_ns_ = std::llround(p.getDouble("suspect_s") * 1e9);
    readmit_after_ = static_cast<int>(p.getInt("readmit_after"));
    fusion_reset_ = p.getString("mode") == "fusion_reset";
    nav_ = advertise<msg::NavState>("nav");
    health_ = advertise<msg::FilterHealth>("health");
    reset_ = advertise<msg::FusionCommand>("reset");
  }

 private:
  struct Local {
    std::string name;
    double beta = 1;
    std::map<int64_t, NavEstimate> states;  // by sample time, the last few seconds
    int64_t latest = INT64_MIN;
    bool isolated = false;
    int fails = 0, passes = 0;
    std::string why;
    bool heard = false;
    uint64_t last_seq = 0;
    uint32_t recentred = 0;
    std::vector<int64_t> recentred_at;  // sample times at which the counter grew (recent ones)
    bool suspectAt(int64_t t, int64_t window_ns) const {
      for (int64_t r : recentred_at)
        if (r <= t && r >= t - window_ns) return true;
      return false;
    }
  };

  void onLocal(std::size_t k, const msg::NavState& m) {
    const double c0 = threadCpuSeconds();
    handle(k, m);
    cpu_s_ += threadCpuSeconds() - c0;
  }
  void handle(std::size_t k, const msg::NavState& m) {
    NavEstimate e;
    if (!readNavState(m, &e)) {
      ++counter("rejected_invalid_state");
      return;
    }
    Local& l = locals_[k];
    // A local that (re)started is on probation: used again after readmit_after passed tests.
    if (!l.heard || m.header().seq() < l.last_seq) {
      if (l.heard) {
        ++counter("restarts_seen");
        log().warn(l.name, " restarted (its sequence numbers began again): on probation");
      }
      l.states.clear();
      l.latest = INT64_MIN;
      l.isolated = l.heard;
      l.passes = l.fails = 0;
      l.why = l.heard ? "restarted, on probation" : "";
    }
    if (m.recentred_counter() != l.recentred) {
      if (m.recentred_counter() > l.recentred) l.recentred_at.push_back(e.t_ns);
      l.recentred = m.recentred_counter();
    }
    while (!l.recentred_at.empty() &&
           l.recentred_at.front() < e.t_ns - suspect_ns_ - max_age_ns_ - 4 * period_ns_)
      l.recentred_at.erase(l.recentred_at.begin());
    l.heard = true;
    l.last_seq = m.header().seq();
    l.states[e.t_ns] = e;
    l.latest = std::max(l.latest, e.t_ns);
    while (!l.states.empty() && l.states.begin()->first < l.latest - 4 * max_age_ns_ - period_ns_)
      l.states.erase(l.states.begin());
    if (next_ns_ == INT64_MIN)
      next_ns_ = (e.t_ns / period_ns_ + (e.t_ns % period_ns_ ? 1 : 0)) * period_ns_;
    fuseDue();
  }

  // Information fusion of the locals' states at t; false (counted) when it fails.
  bool fuseLocals(const std::vector<std::size_t>& used, int64_t t, NavEstimate* f) {
    std::vector<const NavEstimate*> in;
    for (std::size_t i : used)
      in.push_back(&locals_[i].states.at(t));
    if (nav::fuseEstimates(in, f) != estimation::Status::kOk) {
      ++counter("fusion_failed");
      return false;
    }
    f->t_ns = t;
    return true;
  }

  // Fuses every grid time for which each local has either delivered its state or is past due.
  void fuseDue() {
    for (;;) {
      int64_t newest = INT64_MIN;
      for (const auto& l : locals_)
        newest = std::max(newest, l.latest);
      bool ready = true;
      for (const auto& l : locals_)
        if (!l.states.count(next_ns_) && newest - next_ns_ <= max_age_ns_ && !(l.latest > next_ns_))
          ready = false;
      if (!ready || newest < next_ns_) return;
      fuse(next_ns_);
      next_ns_ += period_ns_;
    }
  }

  void fuse(int64_t t) {
    const int N = InsEkf::N;
    std::vector<std::size_t> used;
    for (std::size_t i = 0; i < locals_.size(); ++i) {
      Local& l = locals_[i];
      if (!l.states.count(t)) {
        l.why = "silent (no state at t = " + std::to_string(t * 1e-9) + " s)";
        l.passes = 0;
        continue;
      }
      if (!l.isolated) used.push_back(i);
    }
    if (used.empty()) {  // nobody to fuse: try the isolated ones that are alive, or skip
      for (std::size_t i = 0; i < locals_.size(); ++i)
        if (locals_[i].states.count(t)) used.push_back(i);
      if (used.empty()) {
        ++counter("fusion_skipped_no_local");
        publishHealth(t, {}, "no local filter has a state");
        return;
      }
    }
    NavEstimate f;
    if (!fuseLocals(used, t, &f)) return;
    // A local that fails the test right after re-centring on a measurement its own gate had
    // rejected is blamed first: left out at once, the others fused without it.
    std::vector<std::size_t> blamed, rest;
    for (std::size_t i : used)
      (locals_[i].suspectAt(t, suspect_ns_) &&
               nav::consistencyStatistic(locals_[i].states.at(t), f) > threshold_
           ? blamed
           : rest)
          .push_back(i);
    if (!blamed.empty() && !rest.empty()) {
      for (std::size_t i : blamed) {
        Local& l = locals_[i];
        l.fails = std::max(l.fails, isolate_after_ - 1);  // the test below isolates it now
        log().warn(l.name, " at t = ", t * 1e-9,
                   " s: inconsistent right after re-centring on a rejected measurement: left out");
        ++counter("blamed_after_recentring");
      }
      used = rest;
      if (!fuseLocals(used, t, &f)) return;
    }
    // Consistency of every local with a state (isolated ones included: how they recover).
    for (std::size_t i = 0; i < locals_.size(); ++i) {
      Local& l = locals_[i];
      if (!l.states.count(t)) continue;
      const double stat = nav::consistencyStatistic(l.states.at(t), f);
      if (stat > threshold_) {
        l.passes = 0;
        if (++l.fails >= isolate_after_ && !l.isolated) {
          l.isolated = true;
          ++counter("isolations");
          log().warn("isolated ", l.name, " at t = ", t * 1e-9,
                     " s: inconsistent with the fused estimate (", stat, " > ", threshold_, ")");
        }
        l.why = "inconsistent (" + std::to_string(stat) + " > " + std::to_string(threshold_) + ")";
      } else {
        l.fails = 0;
        if (l.isolated && ++l.passes >= readmit_after_) {
          l.isolated = false;
          ++counter("readmissions");
          log().info("re-admitted ", l.name, " at t = ", t * 1e-9, " s");
        }
        l.why = l.isolated ? "isolated, recovering" : "";
      }
    }
    msg::NavState out;
    fillNavState(out, t, name(), resets_, f.s, f.bg, f.ba, f.P);
    nav_.publish(out);
    ++counter("fused");
    std::string detail = "used:";
    for (std::size_t i : used)
      detail += " " + locals_[i].name;
    for (const auto& l : locals_)
      if (!l.why.empty()) detail += "; " + l.name + ": " + l.why;
    publishHealth(t, used, detail);
    if (fusion_reset_) {
      msg::FusionCommand c;
      c.header().stamp_ns(t);
      c.target("");
      c.mode(1);
      c.beta(0);
      c.reset_counter(++resets_);
      c.state_dim(N);
      c.state({f.s.pos.lat_rad * nav::kRadToDeg, f.s.pos.lon_rad * nav::kRadToDeg, f.s.pos.h_m,
               f.s.v_n.x(), f.s.v_n.y(), f.s.v_n.z(), f.s.q_nb.w(), f.s.q_nb.x(), f.s.q_nb.y(),
               f.s.q_nb.z(), f.bg.x(), f.bg.y(), f.bg.z(), f.ba.x(), f.ba.y(), f.ba.z()});
      c.covariance().resize(std::size_t(N) * N);
      for (int r = 0; r < N; ++r)
        for (int k = 0; k < N; ++k)
          c.covariance()[static_cast<std::size_t>(r * N + k)] = f.P(r, k);
      reset_.publish(c);
    }
  }

  void publishHealth(int64_t t, const std::vector<std::size_t>& used, const std::string& detail) {
    msg::FilterHealth h;
    h.header().stamp_ns(t);
    h.instance(name());
    uint64_t isolated = 0;
    for (const auto& l : locals_)
      isolated += l.isolated;
    h.status(used.empty() ? 2 : (used.size() < locals_.size() ? 1 : 0));
    h.nis(NAN);
    h.nis_dof(9);
    h.last_accepted(!used.empty());
    h.accepted(static_cast<uint64_t>(counter("fused")));
    h.rejected(static_cast<uint64_t>(counter("fusion_skipped_no_local")));
    h.isolated(isolated);
    h.detail(detail);
    h.cpu_s(cpu_s_);
    health_.publish(h);
  }

  std::vector<Local> locals_;
  runtime::Publisher<msg::NavState> nav_;
  runtime::Publisher<msg::FilterHealth> health_;
  runtime::Publisher<msg::FusionCommand> reset_;
  int64_t period_ns_ = 0, max_age_ns_ = 0, next_ns_ = INT64_MIN;
  double threshold_ = 0;
  int isolate_after_ = 3, readmit_after_ = 5;
  int64_t suspect_ns_ = 0;
  bool fusion_reset_ = false;
  uint32_t resets_ = 0;
  double cpu_s_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::IntegrationFilter;
FUSION_REGISTER_COMPONENT("integration_filter", IntegrationFilter)
