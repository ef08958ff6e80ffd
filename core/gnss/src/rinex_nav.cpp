// RINEX 2.xx and 3.0x navigation files: the header (ionosphere coefficients, leap seconds)
// and every GPS broadcast ephemeris.
#include "rinex_lines.hpp"

namespace fusion::gnss {
namespace {

using namespace rinex_detail;  // NOLINT: the readers' shared helpers

struct NavReader {
  const Lines& L;
  RinexNav out;
  std::size_t i = 0;
  explicit NavReader(const Lines& lines) : L(lines) {}

  void header() {
    const FirstLine f = firstLine(L, "navigation");
    out.version = f.version;
    if (f.version < 3 && f.type != 'N')
      L.fail(0, 20,
             std::string("file type '") + f.type +
                 "' is not a GPS navigation file ('N'; GLONASS 'G' files are not read)");
    if (f.version >= 3 && f.type != 'N')
      L.fail(0, 20, std::string("file type '") + f.type + "' is not a navigation file ('N')");
    bool end = false;
    for (i = 1; i < L.size(); ++i) {
      const std::string label = L.label(i);
      if (label == "END OF HEADER") {
        end = true;
        ++i;
        break;
      }
      if (label == "ION ALPHA" || label == "ION BETA") {
        auto& a = label == "ION ALPHA" ? out.klobuchar.alpha : out.klobuchar.beta;
        for (int k = 0; k < 4; ++k)
          a[k] = L.number(i, static_cast<std::size_t>(2 + 12 * k), 12, "a Klobuchar coefficient");
        out.klobuchar.valid = true;
      } else if (label == "IONOSPHERIC CORR") {
        const std::string which = L.field(i, 0, 4);
        if (which == "GPSA" || which == "GPSB") {
          auto& a = which == "GPSA" ? out.klobuchar.alpha : out.klobuchar.beta;
          for (int k = 0; k < 4; ++k)
            a[k] = L.number(i, static_cast<std::size_t>(5 + 12 * k), 12, "a Klobuchar coefficient");
          out.klobuchar.valid = true;
        }
      } else if (label == "LEAP SECONDS") {
        out.leap_seconds = static_cast<int>(L.integer(i, 0, 6, "the leap seconds"));
      }
    }
    if (!end) L.fail(L.size() - 1, 60, "no \"END OF HEADER\" line: the header never ends");
  }

  void records() {
    const bool v3 = out.version >= 3;
    const std::size_t cont_col = v3 ? 4 : 3;
    while (i < L.size()) {
      if (Lines::trim(L[i]).empty()) {
        ++i;
        continue;
      }
      const std::size_t start = i;
      char sys = 'G';
      if (v3) {
        sys = L[i][0];
        std::size_t lines = 0;
        switch (sys) {
          case 'G':
          case 'E':
          case 'C':
          case 'J':
          case 'I':
            lines = 8;
            break;
          case 'R':
          case 'S':
            lines = 4;
            break;
          default:
            L.fail(i, 0,
                   std::string("expected a navigation record starting with a system letter "
                               "(G, R, E, C, J, I, S), found '") +
                       sys + "'");
        }
        if (sys != 'G') {
          ++out.other_system_records;
          i += lines;
          continue;
        }
      }
      if (i + 8 > L.size())
        L.fail(L.size() - 1, 0,
               "the file ends inside the navigation record of line " + std::to_string(start + 1));
      GpsEphemeris e;
      e.line = static_cast<int>(start + 1);
      std::size_t col0;
      if (v3) {
        e.prn = static_cast<int>(L.integer(i, 1, 2, "the satellite number"));
        e.toc = epochTime(L, i, L.integer(i, 4, 4, "the year"), L.integer(i, 9, 2, "the month"),
                          L.integer(i, 12, 2, "the day"), L.integer(i, 15, 2, "the hour"),
                          L.integer(i, 18, 2, "the minute"),
                          static_cast<double>(L.integer(i, 21, 2, "the seconds")), 4);
        col0 = 23;
      } else {
        e.prn = static_cast<int>(L.integer(i, 0, 2, "the satellite number"));
        e.toc = epochTime(L, i, L.integer(i, 3, 2, "the year"), L.integer(i, 6, 2, "the month"),
                          L.integer(i, 9, 2, "the day"), L.integer(i, 12, 2, "the hour"),
                          L.integer(i, 15, 2, "the minute"), L.number(i, 17, 5, "the seconds"), 3);
        col0 = 22;
      }
      if (e.prn < 1 || e.prn > 63)
        L.fail(i, 0, "GPS satellite number " + std::to_string(e.prn) + " is not 1-63");
      double v[32];
      for (int k = 0; k < 3; ++k)
        v[k] = L.number(i, col0 + 19 * static_cast<std::size_t>(k), 19, "a clock coefficient");
      static const char* names[29] = {"IODE",
                                      "Crs",
                                      "Delta n",
                                      "M0",
                                      "Cuc",
                                      "e",
                                      "Cus",
                                      "sqrt(A)",
                                      "Toe",
                                      "Cic",
                                      "OMEGA0",
                                      "Cis",
                                      "i0",
                                      "Crc",
                                      "omega",
                                      "OMEGA DOT",
                                      "IDOT",
                                      "codes on L2",
                                      "GPS week",
                                      "L2 P flag",
                                      "SV accuracy",
                                      "SV health",
                                      "TGD",
                                      "IODC",
                                      "transmission time",
                                      "fit interval",
                                      "spare",
                                      "spare",
                                      "spare"};
      for (int k = 0; k < 28; ++k) {
        const std::size_t line = i + 1 + static_cast<std::size_t>(k / 4);
        // The last orbit line may end early (fit interval and spares blank).
        const bool optional = k >= 24;
        const double x = L.number(line, cont_col + 19 * static_cast<std::size_t>(k % 4), 19,
                                  names[k], optional ? 0.0 : kNaN);
        if (!std::isfinite(x))
          L.fail(line, cont_col + 19 * static_cast<std::size_t>(k % 4),
                 std::string("expected ") + names[k] + ", found blanks");
        v[3 + k] = x;
      }
      e.af0_s = v[0];
      e.af1_sps = v[1];
      e.af2_sps2 = v[2];
      e.iode = v[3];
      e.crs_m = v[4];
      e.delta_n_radps = v[5];
      e.m0_rad = v[6];
      e.cuc_rad = v[7];
      e.e = v[8];
      e.cus_rad = v[9];
      e.sqrt_a_sqrtm = v[10];
      const double toe_s = v[11];
      e.cic_rad = v[12];
      e.omega0_rad = v[13];
      e.cis_rad = v[14];
      e.i0_rad = v[15];
      e.crc_m = v[16];
      e.omega_rad = v[17];
      e.omega_dot_radps = v[18];
      e.idot_radps = v[19];
      const double week = v[21];
      e.sv_accuracy_m = v[23];
      // Cast to int only within range (fuzz_rinex: a week of 3e18 overflowed the cast).
      if (!(week >= 0 && week < 100000))
        L.fail(i + 5, cont_col + 38, "GPS week " + std::to_string(week) + " is not 0-99999");
      if (!(v[24] >= 0 && v[24] < 1e6))
        L.fail(i + 6, cont_col + 19, "SV health " + std::to_string(v[24]) + " is not 0-999999");
      e.health = static_cast<int>(v[24]);
      e.tgd_s = v[25];
      e.iodc = v[26];
      e.transmission_tow_s = v[27];
      e.fit_interval_h = v[28];
      if (!(e.sqrt_a_sqrtm > 1000.0))
        L.fail(i + 2, cont_col + 57,
               "sqrt(A) " + std::to_string(e.sqrt_a_sqrtm) +
                   " is not a GPS orbit's (about 5153.7 sqrt(m))");
      if (!(e.e >= 0 && e.e < 0.1))
        L.fail(i + 2, cont_col + 19, "eccentricity " + std::to_string(e.e) + " is not 0-0.1");
      if (!(toe_s >= 0 && toe_s < kSecondsPerWeek))
        L.fail(i + 3, cont_col, "Toe " + std::to_string(toe_s) + " s is not a time of week");
      // The week field is the toe's (continuous); a toe near the week's end may belong to the
      // week before the toc's.
      e.toe = GpsTime{static_cast<int>(week), toe_s};
      const double d = e.toe.minus(e.toc);
      if (d > kSecondsPerWeek / 2) e.toe.week -= 1;
      if (d < -kSecondsPerWeek / 2) e.toe.week += 1;
      out.gps.push_back(e);
      i += 8;
    }
  }
};

}  // namespace

RinexNav parseRinexNav(const std::string& text, const std::string& name) {
  const Lines lines(text, name);
  NavReader r(lines);
  r.header();
  r.records();
  return std::move(r.out);
}

RinexNav readRinexNav(const std::string& path) {
  return parseRinexNav(readWholeFile(path), path);
}

}  // namespace fusion::gnss
