#pragma once
// GPS time as week and time of week: one double of seconds since 1980 would resolve only 0.2 us,
// which is a millimetre of satellite motion; week + time of week keeps nanoseconds.

#include <cstdint>

namespace fusion::gnss {

inline constexpr double kSecondsPerWeek = 604800.0;

struct GpsTime {
  int week = 0;      // weeks since 1980-01-06 00:00:00 GPST (not modulo 1024)
  double tow_s = 0;  // time of week, [0, 604800)

  /// GPST calendar date and time (as RINEX writes it) to week and time of week.
  static GpsTime fromCalendar(int year, int month, int day, int hour, int minute, double second);
  /// This time moved by dt_s seconds, normalised to a time of week in [0, 604800).
  GpsTime plus(double dt_s) const;
  /// Seconds from `other` to this time.
  double minus(const GpsTime& other) const {
    return (week - other.week) * kSecondsPerWeek + (tow_s - other.tow_s);
  }
  /// Nanoseconds since 1970-01-01 00:00:00 on the UTC scale (GPST minus the leap seconds).
  std::int64_t unixUtcNs(int leap_seconds) const;
};

/// Nanoseconds since 1970-01-01 00:00:00 UTC to GPS time (the inverse of unixUtcNs).
GpsTime gpsTimeFromUnixUtcNs(std::int64_t unix_ns, int leap_seconds);

}  // namespace fusion::gnss
