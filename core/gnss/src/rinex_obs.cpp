// RINEX 2.xx and 3.0x observation files: the header, and every epoch's GPS observations by
// band with the preferred code of each.
#include <optional>

#include "rinex_lines.hpp"

namespace fusion::gnss {
namespace {

using namespace rinex_detail;  // NOLINT: the readers' shared helpers

enum class Kind { kCode, kPhase, kDoppler, kCn0 };

/// Where an observable code goes: band, kind and preference rank (lower is better); nullopt for
/// observables this reader does not use.
struct Slot {
  int band;
  Kind kind;
  int rank;
};

std::optional<Slot> slotOf(const std::string& code) {
  if (code.size() != 2 && code.size() != 3) return std::nullopt;
  const bool v2 = code.size() == 2;
  Kind kind;
  switch (code[0]) {
    case 'C':
      kind = Kind::kCode;
      break;
    case 'P':  // RINEX 2 only
      if (!v2) return std::nullopt;
      kind = Kind::kCode;
      break;
    case 'L':
      kind = Kind::kPhase;
      break;
    case 'D':
      kind = Kind::kDoppler;
      break;
    case 'S':
      kind = Kind::kCn0;
      break;
    default:
      return std::nullopt;
  }
  int band;
  switch (code[1]) {
    case '1':
      band = 0;
      break;
    case '2':
      band = 1;
      break;
    case '5':
      band = 2;
      break;
    default:
      return std::nullopt;
  }
  if (v2) {
    // C1 before P1 on L1 (the civil code the single-frequency TGD applies to); P2 before C2.
    int rank = 0;
    if (kind == Kind::kCode) rank = (code[0] == 'P') == (band == 0) ? 1 : 0;
    return Slot{band, kind, rank};
  }
  // RINEX 3 tracking modes, preferred first: C/A on L1, semi-codeless P(Y) (W) on L2 (the pair
  // the broadcast TGD and the dual-frequency combination are defined for), then the others.
  static const std::string l1 = "CWPYXSLMN", l2 = "WPYCDLSXMN", l5 = "QIX";
  const std::string& order = band == 0 ? l1 : band == 1 ? l2 : l5;
  const auto pos = order.find(code[2]);
  if (pos == std::string::npos) return std::nullopt;
  return Slot{band, kind, static_cast<int>(pos)};
}

struct ObsReader {
  const Lines& L;
  RinexObs out;
  std::vector<std::optional<Slot>> slots;  // per GPS observable
  std::size_t i = 0;

  explicit ObsReader(const Lines& lines) : L(lines) {}

  void header() {
    const FirstLine f = firstLine(L, "observation");
    if (f.type != 'O')
      L.fail(0, 20,
             std::string("file type '") + f.type +
                 "' is not an observation file ('O'); is this a navigation file?");
    out.header.version = f.version;
    out.header.system = f.system;
    bool end = false;
    std::vector<std::string> v2_types;
    long v2_count = -1;
    std::vector<std::string> v3_gps;
    long v3_gps_count = -1;
    char v3_sys = 0;
    long v3_count = 0, v3_seen = 0;
    for (i = 1; i < L.size(); ++i) {
      const std::string label = L.label(i);
      if (label == "END OF HEADER") {
        end = true;
        ++i;
        break;
      }
      if (label == "MARKER NAME") {
        out.header.marker_name = Lines::trim(L.field(i, 0, 60));
      } else if (label == "REC # / TYPE / VERS") {
        out.header.receiver_type = Lines::trim(L.field(i, 20, 20));
      } else if (label == "ANT # / TYPE") {
        out.header.antenna_type = Lines::trim(L.field(i, 20, 20));
      } else if (label == "APPROX POSITION XYZ") {
        for (int k = 0; k < 3; ++k)
          out.header.approx_position_ecef_m[k] =
              L.number(i, static_cast<std::size_t>(14 * k), 14, "an approximate ECEF coordinate");
      } else if (label == "ANTENNA: DELTA H/E/N") {
        for (int k = 0; k < 3; ++k)
          out.header.antenna_delta_hen_m[k] =
              L.number(i, static_cast<std::size_t>(14 * k), 14, "an antenna offset", 0.0);
      } else if (label == "INTERVAL") {
        out.header.interval_s = L.number(i, 0, 10, "the observation interval");
      } else if (label == "# / TYPES OF OBSERV" && f.version < 3) {
        if (v2_count < 0) v2_count = L.integer(i, 0, 6, "the number of observation types");
        for (int k = 0; k < 9 && static_cast<long>(v2_types.size()) < v2_count; ++k) {
          const std::string t = Lines::trim(L.field(i, static_cast<std::size_t>(6 + 6 * k), 6));
          if (t.empty())
            L.fail(i, static_cast<std::size_t>(6 + 6 * k), "expected an observation type");
          v2_types.push_back(t);
        }
      } else if (label == "SYS / # / OBS TYPES" && f.version >= 3) {
        const char sys = L.field(i, 0, 1)[0];
        if (sys != ' ') {
          v3_sys = sys;
          v3_count = L.integer(i, 3, 3, "the number of observation types");
          v3_seen = 0;
          if (sys == 'G') v3_gps_count = v3_count;
        } else if (v3_sys == 0) {
          L.fail(i, 0, "a continuation of SYS / # / OBS TYPES without a system letter before it");
        }
        for (int k = 0; k < 13 && v3_seen < v3_count; ++k, ++v3_seen) {
          const std::string t = Lines::trim(L.field(i, static_cast<std::size_t>(7 + 4 * k), 3));
          if (t.size() != 3)
            L.fail(i, static_cast<std::size_t>(7 + 4 * k),
                   "expected a 3-character observation code");
          if (v3_sys == 'G') v3_gps.push_back(t);
        }
      }
    }
    if (!end) L.fail(L.size() - 1, 60, "no \"END OF HEADER\" line: the header never ends");
    if (f.version < 3) {
      if (v2_count < 0) L.fail(i - 1, 60, "the header has no \"# / TYPES OF OBSERV\" line");
      if (static_cast<long>(v2_types.size()) != v2_count)
        L.fail(i - 1, 0,
               "\"# / TYPES OF OBSERV\" announces " + std::to_string(v2_count) +
                   " types but lists " + std::to_string(v2_types.size()));
      out.header.gps_observables = v2_types;
    } else {
      if (v3_gps_count < 0)
        L.fail(i - 1, 60, "the header has no \"SYS / # / OBS TYPES\" line for GPS ('G')");
      out.header.gps_observables = v3_gps;
    }
    for (const auto& code : out.header.gps_observables)
      slots.push_back(slotOf(code));
  }

  void store(SatObservation& s, std::array<std::array<int, 4>, kBandCount>& ranks, std::size_t k,
             double value, int lli) {
    const std::string& code = out.header.gps_observables[k];
    if (!slots[k]) {
      if (std::isfinite(value)) ++out.skipped.observables[code];
      return;
    }
    if (!std::isfinite(value) || (value == 0.0 && slots[k]->kind != Kind::kDoppler)) return;
    const Slot& sl = *slots[k];
    int& rank = ranks[sl.band][static_cast<int>(sl.kind)];
    if (rank <= sl.rank) {
      ++out.skipped.duplicate_codes;
      return;
    }
    if (rank < 100) ++out.skipped.duplicate_codes;
    rank = sl.rank;
    Signal& sig = s.band[sl.band];
    switch (sl.kind) {
      case Kind::kCode:
        sig.code_m = value;
        sig.code_type = code;
        break;
      case Kind::kPhase:
        sig.phase_cycles = value;
        sig.phase_lli = lli;
        break;
      case Kind::kDoppler:
        sig.doppler_hz = value;
        break;
      case Kind::kCn0:
        sig.cn0_dbhz = value;
        break;
    }
  }

  /// Values of one satellite: `count` fields of 16 columns from column `col` of line `line`,
  /// wrapping every `per_line` fields (RINEX 2) or on one line (RINEX 3, per_line = 0).
  SatObservation values(int prn, std::size_t& line, std::size_t col, std::size_t per_line) {
    SatObservation s;
    s.prn = prn;
    std::array<std::array<int, 4>, kBandCount> ranks;
    for (auto& r : ranks)
      r.fill(1000);
    const std::size_t n = out.header.gps_observables.size();
    for (std::size_t k = 0; k < n; ++k) {
      if (per_line && k > 0 && k % per_line == 0) {
        ++line;
        if (line >= L.size()) L.fail(line - 1, 0, "the file ends inside an observation record");
      }
      const std::size_t c = per_line ? col + 16 * (k % per_line) : col + 16 * k;
      const double v = L.number(line, c, 14, "an observation value");
      const std::string lli_s = L.field(line, c + 14, 1);
      int lli = 0;
      if (lli_s[0] != ' ') {
        if (!std::isdigit(static_cast<unsigned char>(lli_s[0])))
          L.fail(line, c + 14, "expected a loss-of-lock digit or a blank, found '" + lli_s + "'");
        lli = lli_s[0] - '0';
      }
      store(s, ranks, k, v, lli);
    }
    return s;
  }

  static int prnOf(const std::string& id, char default_system, char* system) {
    *system = id[0] == ' ' ? default_system : id[0];
    return std::atoi(id.c_str() + 1);
  }

  /// The epoch record's flag and count (in columns flag_col and count_col of line i); true when
  /// it is an event or header record (flags 2-5), which is skipped with its `count` lines.
  bool skipEvent(std::size_t flag_col, std::size_t count_col, long* flag, long* count) {
    *flag = L.integer(i, flag_col, 1, "the epoch flag", 0);
    *count = L.integer(i, count_col, 3, "the number of satellites (or special records)");
    if (*count < 0) L.fail(i, count_col, "a negative number of satellites or records");
    if (*flag >= 2 && *flag <= 5) {
      ++out.skipped.event_records;
      i += 1 + static_cast<std::size_t>(*count);
      return true;
    }
    if (*flag < 0 || *flag > 6)
      L.fail(i, flag_col, "epoch flag " + std::to_string(*flag) + " is not 0-6");
    return false;
  }

  void epochsV2() {
    const std::size_t n_types = out.header.gps_observables.size();
    const std::size_t lines_per_sat = (n_types + 4) / 5;
    const char default_system = out.header.system == 'M' ? 'G' : out.header.system;
    while (i < L.size()) {
      if (Lines::trim(L[i]).empty()) {
        ++i;
        continue;
      }
      const std::size_t epoch_line = i;
      long flag = 0, count = 0;
      if (skipEvent(28, 29, &flag, &count)) continue;
      ObsEpoch e;
      e.line = static_cast<int>(epoch_line + 1);
      e.flag = static_cast<int>(flag);
      const long yy = L.integer(i, 1, 2, "the year");
      e.time = epochTime(L, i, yy, L.integer(i, 4, 2, "the month"), L.integer(i, 7, 2, "the day"),
                         L.integer(i, 10, 2, "the hour"), L.integer(i, 13, 2, "the minute"),
                         L.number(i, 15, 11, "the seconds"), 1);
      e.receiver_clock_offset_s = L.number(i, 68, 12, "the receiver clock offset");
      std::vector<std::string> ids;
      std::size_t line = i;
      for (long k = 0; k < count; ++k) {
        if (k > 0 && k % 12 == 0) {
          ++line;
          if (line >= L.size()) L.fail(line - 1, 0, "the file ends inside a satellite list");
        }
        const std::string id = L.field(line, static_cast<std::size_t>(32 + 3 * (k % 12)), 3);
        if (Lines::trim(id).empty() || !std::isdigit(static_cast<unsigned char>(id[2])))
          L.fail(line, static_cast<std::size_t>(32 + 3 * (k % 12)),
                 "expected satellite " + std::to_string(k + 1) + " of " + std::to_string(count) +
                     " (a system letter and a 2-digit number), found \"" + id + "\"");
        ids.push_back(id);
      }
      line += 1;
      for (const auto& id : ids) {
        if (line + lines_per_sat > L.size())
          L.fail(L.size() - 1, 0,
                 "the file ends inside the epoch record of line " + std::to_string(epoch_line + 1));
        char sys = 0;
        const int prn = prnOf(id, default_system, &sys);
        std::size_t l = line;
        if (sys == 'G' && flag != 6) {
          SatObservation s = values(prn, l, 0, 5);
          e.sats.push_back(std::move(s));
        } else if (sys != 'G') {
          ++out.skipped.other_system_satellites;
        }
        line += lines_per_sat;
      }
      i = line;
      if (flag == 6) {
        ++out.skipped.event_records;
        continue;
      }
      out.epochs.push_back(std::move(e));
    }
  }

  void epochsV3() {
    while (i < L.size()) {
      if (Lines::trim(L[i]).empty()) {
        ++i;
        continue;
      }
      if (L[i][0] != '>')
        L.fail(i, 0,
               "expected an epoch record starting with '>', found \"" +
                   Lines::trim(L.field(i, 0, 20)) + "\"");
      const std::size_t epoch_line = i;
      long flag = 0, count = 0;
      if (skipEvent(31, 32, &flag, &count)) continue;
      ObsEpoch e;
      e.line = static_cast<int>(epoch_line + 1);
      e.flag = static_cast<int>(flag);
      e.time = epochTime(L, i, L.integer(i, 2, 4, "the year"), L.integer(i, 7, 2, "the month"),
                         L.integer(i, 10, 2, "the day"), L.integer(i, 13, 2, "the hour"),
                         L.integer(i, 16, 2, "the minute"), L.number(i, 18, 11, "the seconds"), 2);
      e.receiver_clock_offset_s = L.number(i, 41, 15, "the receiver clock offset");
      ++i;
      for (long k = 0; k < count; ++k, ++i) {
        if (i >= L.size())
          L.fail(L.size() - 1, 0,
                 "the file ends inside the epoch record of line " + std::to_string(epoch_line + 1));
        const std::string id = L.field(i, 0, 3);
        if (!std::isalpha(static_cast<unsigned char>(id[0])) ||
            !std::isdigit(static_cast<unsigned char>(id[2])))
          L.fail(
              i, 0,
              "expected a satellite (a system letter and a 2-digit number), found \"" + id + "\"");
        if (id[0] != 'G') {
          ++out.skipped.other_system_satellites;
          continue;
        }
        if (flag == 6) continue;
        std::size_t l = i;
        e.sats.push_back(values(std::atoi(id.c_str() + 1), l, 3, 0));
      }
      if (flag == 6) {
        ++out.skipped.event_records;
        continue;
      }
      out.epochs.push_back(std::move(e));
    }
  }
};

}  // namespace

RinexObs parseRinexObs(const std::string& text, const std::string& name) {
  const Lines lines(text, name);
  ObsReader r(lines);
  r.header();
  if (r.out.header.version < 3)
    r.epochsV2();
  else
    r.epochsV3();
  return std::move(r.out);
}

RinexObs readRinexObs(const std::string& path) {
  return parseRinexObs(readWholeFile(path), path);
}

}  // namespace fusion::gnss
