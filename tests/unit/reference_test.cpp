#include "ffrig/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

constexpr double kTs = 5e-4;

TEST(Reference, PaperDefaultReachesItsTargetsExactly) {
  const ReferenceConfig c;
  const ThirdOrderSetpoint sp(c);
  // By hand (Lambrechts et al.): tj = min(cbrt(0.1/2000), sqrt(0.5/1000), 10/1000) = 0.01 s,
  // ta = 0.5/(1000*0.01) - 0.01 = 0.04 s, cruise (0.1 - 0.5*0.06)/0.5 = 0.14 s: one move lasts
  // 0.26 s; two moves with 0.3 s dwell from t = 0.1 end at 0.92 s.
  EXPECT_NEAR(sp.end_time(), 0.92, 1e-12);
  EXPECT_EQ(sp.final_position(), 0.0);
  EXPECT_EQ(sp.at(0.3601).p, 0.1);  // just after the first move: exactly on target
  EXPECT_EQ(sp.at(0.5).p, 0.1);     // dwell
  EXPECT_EQ(sp.at(0.5).v, 0.0);
  EXPECT_EQ(sp.at(2.0).p, 0.0);   // after the last move
  EXPECT_EQ(sp.at(0.05).p, 0.0);  // before the start
  const ReferenceSignals s = sample_reference(sp, kTs, 6000);
  EXPECT_EQ(s.r.back(), 0.0);
  EXPECT_EQ(s.r[static_cast<std::size_t>(0.5 / kTs)], 0.1);
}

TEST(Reference, RespectsItsLimitsAndReachesThem) {
  const ReferenceConfig c;
  const ReferenceSignals s = sample_reference(ThirdOrderSetpoint(c), kTs, 6000);
  double vmax = 0, amax = 0, jmax = 0;
  for (std::size_t k = 0; k < s.r.size(); ++k) {
    vmax = std::max(vmax, std::abs(s.v[k]));
    amax = std::max(amax, std::abs(s.a[k]));
    jmax = std::max(jmax, std::abs(s.j[k]));
  }
  EXPECT_LE(vmax, c.v_max * (1 + 1e-12));
  EXPECT_LE(amax, c.a_max * (1 + 1e-12));
  EXPECT_LE(jmax, c.j_max);
  // This move is long enough to reach every limit (sampled, so to within one sample of jerk).
  EXPECT_GT(vmax, c.v_max * (1 - 1e-9));
  EXPECT_GT(amax, c.a_max * (1 - 0.06));
  EXPECT_EQ(jmax, c.j_max);
}

TEST(Reference, DerivativesAreConsistentWithPosition) {
  // Central differences of the exact samples approximate v and a to O(Ts^2).
  const ReferenceSignals s = sample_reference(ThirdOrderSetpoint(ReferenceConfig{}), kTs, 6000);
  for (std::size_t k = 1; k + 1 < s.r.size(); ++k) {
    EXPECT_NEAR((s.r[k + 1] - s.r[k - 1]) / (2 * kTs), s.v[k], 1e-3 * 0.5 + 1e-6) << k;
    EXPECT_NEAR((s.v[k + 1] - s.v[k - 1]) / (2 * kTs), s.a[k], 0.51) << k;
  }
}

TEST(Reference, ShortMoveIsJerkLimitedOnly) {
  ReferenceConfig c;
  c.moves = {1e-4};  // too short to reach a_max or v_max: tj = cbrt(d / 2j)
  const ThirdOrderSetpoint sp(c);
  const double tj = std::cbrt(1e-4 / 2000.0);
  EXPECT_NEAR(sp.end_time(), c.start_time + 4 * tj, 1e-12);
  EXPECT_EQ(sp.final_position(), 1e-4);
  EXPECT_NEAR(sp.at(c.start_time + 2 * tj).p, 0.5e-4, 1e-15);  // symmetric: half way at mid time
}

TEST(Reference, RejectsBadConfigs) {
  ReferenceConfig c;
  c.a_max = 0.0;
  EXPECT_THROW(ThirdOrderSetpoint{c}, ConfigError);
  c = ReferenceConfig{};
  c.dwell = -1.0;
  EXPECT_THROW(ThirdOrderSetpoint{c}, ConfigError);
  // A task too short for the setpoint.
  EXPECT_THROW(sample_reference(ThirdOrderSetpoint(ReferenceConfig{}), kTs, 1000), ConfigError);
}

}  // namespace
}  // namespace ffrig
