#include "fusion/nav/ins_smoother.hpp"

#include <Eigen/Cholesky>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace fusion::nav {

namespace {

constexpr int N = InsEkf::N;

void put(std::ostream& out, double v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
double get(std::istream& in) {
  double v = 0;
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  return v;
}

void putEstimate(std::ostream& out, const NavEstimate& e) {
  const int64_t t = e.t_ns;
  out.write(reinterpret_cast<const char*>(&t), sizeof t);
  for (double v : {e.s.pos.lat_rad, e.s.pos.lon_rad, e.s.pos.h_m, e.s.v_n.x(), e.s.v_n.y(),
                   e.s.v_n.z(), e.s.q_nb.w(), e.s.q_nb.x(), e.s.q_nb.y(), e.s.q_nb.z(), e.bg.x(),
                   e.bg.y(), e.bg.z(), e.ba.x(), e.ba.y(), e.ba.z()})
    put(out, v);
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j)
      put(out, e.P(i, j));
}

bool getEstimate(std::istream& in, NavEstimate* e) {
  int64_t t = 0;
  in.read(reinterpret_cast<char*>(&t), sizeof t);
  if (!in) return false;
  double v[16];
  for (double& x : v)
    x = get(in);
  e->t_ns = t;
  e->s.pos = {v[0], v[1], v[2]};
  e->s.v_n = Vec3(v[3], v[4], v[5]);
  e->s.q_nb = Quat(v[6], v[7], v[8], v[9]);
  e->bg = Vec3(v[10], v[11], v[12]);
  e->ba = Vec3(v[13], v[14], v[15]);
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j)
      e->P(i, j) = e->P(j, i) = get(in);
  return static_cast<bool>(in);
}

}  // namespace

void writeSmootherHeader(std::ostream& out) {
  out << kSmootherMagic;
}

void writeRecord(std::ostream& out, const SmootherRecord& r) {
  const char flag = r.output ? 1 : 0;
  out.write(&flag, 1);
  putEstimate(out, r.prior);
  putEstimate(out, r.posterior);
  for (int i = 0; i < N * N; ++i)
    put(out, r.phi.data()[i]);
}

std::vector<SmootherRecord> readRecords(std::istream& in, const std::string& name) {
  std::string magic(std::strlen(kSmootherMagic), '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic != kSmootherMagic)
    throw std::runtime_error(name + ": not a smoother record file (ins_filter smoother_file)");
  std::vector<SmootherRecord> out;
  for (;;) {
    char flag = 0;
    in.read(&flag, 1);
    if (!in) break;  // the end
    SmootherRecord r;
    r.output = flag != 0;
    if (!getEstimate(in, &r.prior) || !getEstimate(in, &r.posterior))
      throw std::runtime_error(name + ": cut short after " + std::to_string(out.size()) +
                               " records (the filter did not stop cleanly?)");
    for (int i = 0; i < N * N; ++i)
      r.phi.data()[i] = get(in);
    if (!in)
      throw std::runtime_error(name + ": cut short after " + std::to_string(out.size()) +
                               " records");
    out.push_back(r);
  }
  return out;
}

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
