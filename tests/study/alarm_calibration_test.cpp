// Every alarm holds its level (issue 31): on stages in the model set with the noise as stated
// (the paper's S H = 1, white v, coloured v) the model-set alarm rejects at most at its level and
// the stop rule's Wald test at its level, at the first update and once converged; outside the
// model set the model-set alarm fires. The tolerances are the binomial sampling error of the
// counts (a count beyond the 99.9 % binomial quantile fails), not what the code happened to give.
// Labelled slow: ~ 8000 updates.
#include <gtest/gtest.h>

#include <boost/math/distributions/binomial.hpp>
#include <cmath>
#include <string>

#include "ffrig/config_file.hpp"
#include "ffrig/study/alarm_calibration.hpp"

namespace ffrig::study {
namespace {

constexpr std::size_t kRealizations = 400;
constexpr int kTasks = 3;

RigConfig stage(const std::string& relative) {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/" + relative);
}

// The largest count of Bin(n, p) that is not beyond its 99.9 % quantile.
double upper(std::size_t n, double p) {
  return boost::math::quantile(boost::math::binomial(static_cast<double>(n), p), 0.999);
}
double lower(std::size_t n, double p) {
  return boost::math::quantile(boost::math::binomial(static_cast<double>(n), p), 0.001);
}

const AlarmRow& row(const AlarmCalibration& c, const std::string& starts) {
  for (const AlarmRow& r : c.rows)
    if (r.alarm.rfind(starts, 0) == 0) return r;
  throw std::runtime_error("no row " + starts);
}

void expect_at_level(const std::string& config) {
  const AlarmCalibration c = calibrate_alarms(stage(config), kRealizations, kTasks);
  EXPECT_EQ(c.failed_updates, 0u) << config;
  // The model-set alarm and each of its tests: at most their level (they may be conservative).
  for (const AlarmRow& r : c.rows) {
    if (r.alarm.rfind("stop rule", 0) == 0 || r.alarm.rfind("instruments", 0) == 0) continue;
    for (const AlarmCount* a : {&r.first, &r.converged}) {
      if (a->trials > 0) {
        EXPECT_LE(static_cast<double>(a->rejections), upper(a->trials, r.level))
            << config << ": " << r.alarm << " " << a->rejections << " / " << a->trials;
      }
    }
  }
  const AlarmRow& ms = row(c, "model set");
  EXPECT_GE(ms.first.trials, kRealizations);
  EXPECT_GE(ms.converged.trials, kRealizations);
  // The stop rule: its size is its level, neither more nor less (two-sided).
  const AlarmRow& wald = row(c, "stop rule: update significant (first");
  for (const AlarmCount* a : {&wald.first, &wald.converged}) {
    EXPECT_LE(static_cast<double>(a->rejections), upper(a->trials, wald.level))
        << config << ": Wald " << a->rejections << " / " << a->trials;
    EXPECT_GE(static_cast<double>(a->rejections), lower(a->trials, wald.level))
        << config << ": Wald " << a->rejections << " / " << a->trials;
  }
  // Agreeing instruments disagree at most at the level.
  const AlarmRow& dis = row(c, "instruments disagree");
  EXPECT_LE(static_cast<double>(dis.converged.rejections), upper(dis.converged.trials, dis.level));
}

TEST(AlarmCalibration, ThePapersSetupHoldsEveryLevel) { expect_at_level("config/paper.toml"); }
TEST(AlarmCalibration, TheOwnStageWithWhiteNoiseHoldsEveryLevel) {
  expect_at_level("examples/own_stage/stage.toml");
}
TEST(AlarmCalibration, TheOwnStageWithColouredNoiseHoldsEveryLevel) {
  expect_at_level("tests/alarms/own_coloured.toml");
}

// Power: main's build flagged 400 of 400 prop updates of both stages (ffrig-study --methods prop
// --realizations 100 --diagnose 100 --tasks 4); at least as often now: a count of 50 not below
// Bin(50, 0.983)'s 0.1 % quantile (0.983: the 99.9 % Clopper-Pearson lower bound of 400 / 400).
void expect_flagged(const std::string& config) {
  const AlarmCalibration c = calibrate_alarms(stage(config), 50, 2);
  const AlarmRow& ms = row(c, "model set");
  for (const AlarmCount* a : {&ms.first, &ms.converged}) {
    ASSERT_EQ(a->trials, 50u) << config;
    EXPECT_GE(static_cast<double>(a->rejections), lower(a->trials, 0.983)) << config;
  }
}

TEST(AlarmCalibration, AResonanceIsFlagged) {
  expect_flagged("tests/alarms/own_resonance300.toml");
}
TEST(AlarmCalibration, AnUnmodelledDelayIsFlagged) {
  expect_flagged("tests/alarms/own_delay.toml");
}

}  // namespace
}  // namespace ffrig::study
