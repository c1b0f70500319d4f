// The flexibility study's engine on short tasks (N = 600): its rows, the identities that hold
// between methods, and the claims the ILC theory makes noise-free.
#include "ffrig/study/flexibility.hpp"

#include <gtest/gtest.h>

#include <map>
#include <tuple>

#include "ffrig/errors.hpp"

namespace ffrig::study {
namespace {

RigConfig short_rig(NoiseModel noise) {
  RigConfig c = paper_setup();
  c.samples = 600;  // 0.3 s
  c.reference.start_time = 0.02;
  c.reference.moves = {0.01};
  c.noise.model = noise;
  return c;
}

std::vector<NamedReference> others() {
  ReferenceConfig b;
  b.start_time = 0.05;
  b.moves = {0.02, -0.01};
  b.dwell = 0.02;
  b.v_max = 0.3;
  return {{"B", b}};
}

using Key = std::tuple<std::string, std::string, int>;
std::map<Key, FlexibilityRow> by_key(const std::vector<FlexibilityRow>& rows) {
  std::map<Key, FlexibilityRow> m;
  for (const FlexibilityRow& r : rows) m[{r.method, r.reference, r.tasks}] = r;
  return m;
}

FlexibilitySettings settings(int tasks, std::uint64_t m) {
  FlexibilitySettings s;
  s.methods = {Method::kProposed};
  s.tasks = tasks;
  s.realizations = m;
  return s;
}

TEST(Flexibility, RowsCoverEveryMethodReferenceAndTask) {
  const auto rows =
      run_flexibility(short_rig(NoiseModel::kInverseSensitivity), others(), settings(3, 2));
  // 1 IV + 3 norm-optimal + 3 basis-function methods, 2 references, tasks 0..3.
  ASSERT_EQ(rows.size(), 7u * 2u * 4u);
  EXPECT_EQ(rows.front().method, "prop");
  EXPECT_EQ(rows.front().reference, "A");
  EXPECT_EQ(rows.back().method, "ilc_bf_m-20");
  EXPECT_EQ(rows.back().reference, "B");
  EXPECT_EQ(rows.back().tasks, 3);
  const auto m = by_key(rows);
  // Every method starts from the same feedforward on A, Cff(theta_init) r_A (ILC's f^0 is that
  // signal): the same task-0 error, noise included, up to the S P model's rounding.
  const FlexibilityRow& iv = m.at({"prop", "A", 0});
  for (const char* method : {"ilc_no", "ilc_no_m+20", "ilc_bf", "ilc_bf_m-20"}) {
    EXPECT_NEAR(m.at({method, "A", 0}).rms, iv.rms, 1e-7 * iv.rms) << method;
    EXPECT_NEAR(m.at({method, "A", 0}).rms_ref, iv.rms_ref, 1e-7 * iv.rms_ref) << method;
  }
  for (const FlexibilityRow& r : rows) {
    EXPECT_GE(r.max_abs, r.rms);
    EXPECT_GE(r.max_abs_ref, r.rms_ref);
  }
}

TEST(Flexibility, NoiseFreeIlcLearnsAAndOnlyTheBasisCarriesOverToB) {
  // Noise-free: basis-function ILC with the true model reaches theta0 in one update, which
  // removes e_r on every reference (theta0 is in the model set); norm-optimal ILC drives e_r on
  // A towards 0 but its f is A's signal: on B it leaves most of B's error (here more than
  // half of what B has without feedforward learned for it, at task 0).
  const auto m = by_key(run_flexibility(short_rig(NoiseModel::kNone), others(), settings(4, 1)));
  for (const char* ref : {"A", "B"}) {
    const double start = m.at({"ilc_bf", ref, 0}).rms_ref;
    EXPECT_LT(m.at({"ilc_bf", ref, 1}).rms_ref, 1e-6 * start) << ref;
    EXPECT_LT(m.at({"prop", ref, 4}).rms_ref, 1e-6 * start) << ref;
  }
  EXPECT_LT(m.at({"ilc_no", "A", 4}).rms_ref, 1e-3 * m.at({"ilc_no", "A", 0}).rms_ref);
  EXPECT_GT(m.at({"ilc_no", "B", 4}).rms_ref, 1e3 * m.at({"ilc_bf", "B", 4}).rms_ref);
  // The perturbed basis-function models need more than one update (rate ~0.2 per update,
  // ilc_test.cpp) but get there.
  const double start = m.at({"ilc_bf_m+20", "B", 0}).rms_ref;
  EXPECT_GT(m.at({"ilc_bf_m+20", "B", 1}).rms_ref, 1e-3 * start);
  EXPECT_LT(m.at({"ilc_bf_m+20", "B", 4}).rms_ref, 1e-2 * m.at({"ilc_bf_m+20", "B", 1}).rms_ref);
}

TEST(Flexibility, RefusesWhatItCannotRun) {
  RigConfig big = short_rig(NoiseModel::kNone);
  big.samples = kMaxNormOptimalSamples + 1;
  EXPECT_THROW(run_flexibility(big, {}, settings(1, 1)), ConfigError);
  auto long_b = others();
  long_b[0].reference.moves = {1.0};  // seconds at 0.3 m/s: longer than a 0.3 s task
  try {
    run_flexibility(short_rig(NoiseModel::kNone), long_b, settings(1, 1));
    FAIL() << "a reference longer than the task was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("reference B"), std::string::npos) << e.what();
  }
  FlexibilitySettings bad = settings(1, 1);
  bad.mass_error = 1.5;
  EXPECT_THROW(run_flexibility(short_rig(NoiseModel::kNone), {}, bad), ConfigError);
}

}  // namespace
}  // namespace ffrig::study
