#include "fusion/nav/ins_smoother.hpp"

#include <Eigen/Cholesky>

namespace fusion::nav {

estimation::Status smooth(const std::vector<SmootherRecord>& rec, std::vector<NavEstimate>* out) {
  std::vector<NavEstimate> s(rec.size());
  if (rec.empty()) {
    out->clear();
    return estimation::Status::kOk;
  }
  s.back() = rec.back().posterior;
  for (std::size_t k = rec.size() - 1; k-- > 0;) {
    const NavEstimate& post = rec[k].posterior;
    const NavEstimate& prior_next = rec[k + 1].prior;
    Eigen::LDLT<InsEkf::Cov> ldlt(prior_next.P);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive())
      return estimation::Status::kNotPositiveDefinite;
    // C = P+ Phi' (P-)^-1, as the solve (P-)^-1 (Phi P+) transposed (P symmetric).
    const InsEkf::Cov C = ldlt.solve(rec[k + 1].phi * post.P).transpose();
    const ErrorVector d = errorDifference(s[k + 1], prior_next);
    NavEstimate e = applyError(post, C * d);
    e.t_ns = post.t_ns;
    e.P = post.P + C * (s[k + 1].P - prior_next.P) * C.transpose();
    e.P = 0.5 * (e.P + e.P.transpose());
    s[k] = e;
  }
  *out = std::move(s);
  return estimation::Status::kOk;
}

}  // namespace fusion::nav
