#include "fusion/runlog/smoother.hpp"

#include <cstring>
#include <filesystem>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace fusion::runlog {

namespace {

constexpr int N = nav::InsEkf::N;
using nav::NavEstimate;
using nav::Quat;
using nav::SmootherRecord;
using nav::Vec3;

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

void writeSmootherRecord(std::ostream& out, const SmootherRecord& r) {
  const char flag = r.output ? 1 : 0;
  out.write(&flag, 1);
  putEstimate(out, r.prior);
  putEstimate(out, r.posterior);
  for (int i = 0; i < N * N; ++i)
    put(out, r.phi.data()[i]);
}

std::vector<SmootherRecord> readSmootherRecords(std::istream& in, const std::string& name) {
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

SmootherWriter::SmootherWriter(const std::string& path) : path_(path) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot create " + path);
  writeSmootherHeader(out_);
}

void SmootherWriter::write(const SmootherRecord& r) {
  writeSmootherRecord(out_, r);
  if (!out_) throw std::runtime_error("cannot write " + path_);
}

std::vector<SmootherRecord> readSmootherRecords(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  return readSmootherRecords(in, path);
}

}  // namespace fusion::runlog
