#include "fusion/gnss/gps_time.hpp"

#include <cmath>

namespace fusion::gnss {
namespace {

// Days from 1970-01-01 to the given civil date (proleptic Gregorian).
std::int64_t daysFromCivil(int y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = static_cast<int>(y - era * 400);
  const int doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

const std::int64_t kGpsEpochUnixDays = daysFromCivil(1980, 1, 6);

}  // namespace

GpsTime GpsTime::fromCalendar(int year, int month, int day, int hour, int minute, double second) {
  const std::int64_t days = daysFromCivil(year, month, day) - kGpsEpochUnixDays;
  GpsTime t;
  t.week = static_cast<int>(days >= 0 ? days / 7 : (days - 6) / 7);
  t.tow_s = static_cast<double>(days - static_cast<std::int64_t>(t.week) * 7) * 86400.0 +
            hour * 3600.0 + minute * 60.0 + second;
  return t.plus(0.0);
}

GpsTime GpsTime::plus(double dt_s) const {
  GpsTime t{week, tow_s + dt_s};
  const double w = std::floor(t.tow_s / kSecondsPerWeek);
  t.week += static_cast<int>(w);
  t.tow_s -= w * kSecondsPerWeek;
  return t;
}

std::int64_t GpsTime::unixUtcNs(int leap_seconds) const {
  const double whole = std::floor(tow_s);
  const auto frac_ns = static_cast<std::int64_t>(std::llround((tow_s - whole) * 1e9));
  const std::int64_t s = kGpsEpochUnixDays * 86400 + static_cast<std::int64_t>(week) * 604800 +
                         static_cast<std::int64_t>(whole) - leap_seconds;
  return s * 1000000000 + frac_ns;
}

GpsTime gpsTimeFromUnixUtcNs(std::int64_t unix_ns, int leap_seconds) {
  const std::int64_t gps_ns = unix_ns + static_cast<std::int64_t>(leap_seconds) * 1000000000 -
                              kGpsEpochUnixDays * 86400 * static_cast<std::int64_t>(1000000000);
  const std::int64_t week_ns = 604800LL * 1000000000;
  std::int64_t week = gps_ns / week_ns;
  std::int64_t rem = gps_ns - week * week_ns;
  if (rem < 0) {
    rem += week_ns;
    --week;
  }
  return GpsTime{static_cast<int>(week), static_cast<double>(rem) * 1e-9};
}

}  // namespace fusion::gnss
