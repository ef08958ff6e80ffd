// WGS-84 conversions against station coordinates and RTKLIB's own conversions
// (tests/data/rtklib_geonet_0759_3040, see its SOURCES.md).
#include <gtest/gtest.h>

#include "fusion/nav/wgs84.hpp"
#include "test_data.hpp"

using namespace fusion::nav;
using fusion::test::dataPath;
using fusion::test::readRtklibPos;

TEST(Wgs84, Station0759PreciseCoordinates) {
  // GIVEN the kinematic RTK solution of station 0759 (115 fixed epochs)
  const auto rows = readRtklibPos(dataPath("rtklib_geonet_0759_3040/kin_0759_vs_3040_ecef.pos"));
  ASSERT_EQ(rows.size(), 115u);
  Vec3 mean = Vec3::Zero();
  for (const auto& r : rows)
    mean += Vec3(r[0], r[1], r[2]) / rows.size();
  // THEN its mean is the SOURCES.md table value...
  EXPECT_LT((mean - Vec3(-3976219.1875, 3382371.6043, 3652511.1414)).cwiseAbs().maxCoeff(), 1e-3);
  // ...and converts to the stated lat 35.160865960, lon 139.613843021, h 68.382 m.
  const wgs84::Geodetic g = wgs84::ecefToGeodetic(mean);
  EXPECT_NEAR(g.lat_rad * kRadToDeg, 35.160865960, 2e-9);
  EXPECT_NEAR(g.lon_rad * kRadToDeg, 139.613843021, 2e-9);
  EXPECT_NEAR(g.h_m, 68.382, 1e-3);
  EXPECT_LT((wgs84::geodeticToEcef(g) - mean).norm(), 1e-6);
}

TEST(Wgs84, EveryEpochMatchesRtklibGeodetic) {
  // rnx2rtkp printed the same SPP solution as ECEF (0.1 mm) and as lat/lon (1e-9 deg)/h (0.1 mm).
  const auto ecef = readRtklibPos(dataPath("rtklib_geonet_0759_3040/spp_0759_ecef.pos"));
  const auto llh = readRtklibPos(dataPath("rtklib_geonet_0759_3040/spp_0759_llh.pos"));
  ASSERT_EQ(ecef.size(), 115u);
  ASSERT_EQ(llh.size(), ecef.size());
  double worst_deg = 0, worst_h = 0;
  for (std::size_t i = 0; i < ecef.size(); ++i) {
    const wgs84::Geodetic g = wgs84::ecefToGeodetic(Vec3(ecef[i][0], ecef[i][1], ecef[i][2]));
    worst_deg = std::max({worst_deg, std::abs(g.lat_rad * kRadToDeg - llh[i][0]),
                          std::abs(g.lon_rad * kRadToDeg - llh[i][1])});
    worst_h = std::max(worst_h, std::abs(g.h_m - llh[i][2]));
  }
  // Rounding of the two printouts: 5e-10 deg and 5e-5 m each, plus 0.1 mm of ECEF rounding.
  EXPECT_LT(worst_deg, 3e-9);
  EXPECT_LT(worst_h, 2e-4);
  RecordProperty("worst_latlon_deg", fusion::test::sci(worst_deg));
  RecordProperty("worst_height_m", fusion::test::sci(worst_h));
}

TEST(Wgs84, BaselineBetweenStations) {
  // 3040 (makefile coordinate) to 0759: about 3.3 km; NED of one relative to the other.
  const Vec3 r0759(-3976219.1875, 3382371.6043, 3652511.1414);
  const Vec3 r3040(-3978241.958, 3382840.234, 3649900.853);
  const wgs84::Geodetic ref = wgs84::ecefToGeodetic(r3040);
  const Vec3 ned = wgs84::ecefToNed(r0759, ref);
  EXPECT_NEAR(ned.norm(), (r0759 - r3040).norm(), 1e-6);
  EXPECT_NEAR(ned.head<2>().norm(), 3300, 200);
  EXPECT_GT(ned.x(), 0);  // 0759 lies north of 3040 (larger latitude)
  EXPECT_LT((wgs84::nedToEcef(ned, ref) - r0759).norm(), 1e-6);
}

TEST(Wgs84, RoundTripsEverywhereIncludingPoles) {
  for (double lat : {-90.0, -89.9999, -45.0, 0.0, 35.16, 60.0, 89.99999, 90.0})
    for (double lon : {-180.0, -20.0, 0.0, 139.6})
      for (double h : {-400.0, 0.0, 68.382, 10000.0}) {
        const auto g = wgs84::fromDegrees(lat, lon, h);
        const auto back = wgs84::ecefToGeodetic(wgs84::geodeticToEcef(g));
        EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-12) << lat << " " << lon << " " << h;
        EXPECT_NEAR(back.h_m, h, 1e-6) << lat << " " << lon << " " << h;
        if (std::abs(lat) < 90.0) {
          EXPECT_NEAR(wrapAngle(back.lon_rad - g.lon_rad), 0, 1e-12) << lat << " " << lon;
        }
      }
}

TEST(Wgs84, NedFrameAxes) {
  const auto ref = wgs84::fromDegrees(35.0, 139.0, 0.0);
  const Mat3 C = wgs84::nedFromEcefRotation(ref.lat_rad, ref.lon_rad);
  EXPECT_TRUE((C * C.transpose()).isIdentity(1e-15));
  EXPECT_NEAR(C.determinant(), 1.0, 1e-15);
  // Moving 1 m up along the normal is -1 m down.
  const Vec3 up = wgs84::geodeticToEcef({ref.lat_rad, ref.lon_rad, 1.0});
  const Vec3 ned = wgs84::ecefToNed(up, ref);
  EXPECT_NEAR(ned.z(), -1.0, 1e-9);
  EXPECT_NEAR(ned.head<2>().norm(), 0.0, 1e-9);
  // A small step in latitude moves north by M dlat.
  const double dlat = 1e-6;
  const Vec3 n = wgs84::geodeticToNed({ref.lat_rad + dlat, ref.lon_rad, 0.0}, ref);
  EXPECT_NEAR(n.x(), wgs84::meridianRadius(ref.lat_rad) * dlat, 1e-6);
}

TEST(Wgs84, NormalGravity) {
  EXPECT_NEAR(wgs84::normalGravity(0, 0), wgs84::kGravityEquator_mps2, 1e-10);
  EXPECT_NEAR(wgs84::normalGravity(kPi / 2, 0), wgs84::kGravityPole_mps2, 1e-10);
  // Somigliana at 45 deg evaluated independently with mpmath (30 digits).
  EXPECT_NEAR(wgs84::normalGravity(45 * kDegToRad, 0), 9.80619776934378, 1e-12);
  // Free-air gradient about -3.086e-6 s^-2.
  const double g0 = wgs84::normalGravity(0.6, 0), g1 = wgs84::normalGravity(0.6, 1000);
  EXPECT_NEAR((g1 - g0) / 1000, -3.086e-6, 0.01e-6);
}
