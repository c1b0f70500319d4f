// A rational basis Cff = B/A through the importer (issue 25): a task of the two-mass stage of
// tests/unit/two_mass_setup.hpp, run by the in-process engine (ffrig-session's), written as a
// recording, imported and read back as the tuner reads a task file, gives the engine's own
// update bit for bit; a theta of the wrong length names the numerator and the denominator, and
// one whose A(theta) is unstable is refused naming the task, the config and its key.
#include <fmt/format.h>

#include "../unit/two_mass_setup.hpp"
#include "ffrig/import/csv_recording.hpp"
#include "ffrig/import/task_file_writer.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/session.hpp"
#include "import_fixture.hpp"

namespace ffrig::import::testing {
namespace {

class RationalImport : public ImportTest {
 protected:
  void SetUp() override {
    config_ = test::two_mass_setup();
    columns_ = example_columns(config_);
    settings_.theta = config_.theta_init;
  }
};

// t, r, y, e and u of a task as a recording (fmt's shortest round-trip form: exact).
Columns recording_of(const TaskData& d, double Ts) {
  Columns c;
  c.names = {"t", "r", "y", "e", "u"};
  c.values = {std::vector<double>(d.samples()), d.r, d.y, d.e, d.u};
  for (std::size_t k = 0; k < d.samples(); ++k) c.values[0][k] = static_cast<double>(k) * Ts;
  return c;
}

TEST_F(RationalImport, AnImportedTaskGivesTheInProcessEnginesUpdateBitForBit) {
  InProcessSession session(config_);
  const TaskOutcome outcome = session.run_next_task();
  ASSERT_TRUE(outcome.update.has_value()) << outcome.estimator_error;
  const TaskData& ran = session.last_task();
  ASSERT_EQ(ran.u.size(), ran.samples());

  settings_.theta = ran.theta;
  const ImportedTask t = check_recording(
      read_csv_recording(write_csv("two_mass.csv", recording_of(ran, config_.Ts)), {}), settings_,
      config_, "stage.toml");
  EXPECT_TRUE(t.config_reference);
  const std::string file = path("task_0000.lcmlog");
  write_task_file(file, t, config_, {}, "two_mass.csv");
  const TaskData back = rig::read_task_file(file, config_, {}, nullptr);
  ASSERT_EQ(back.theta, ran.theta);
  ASSERT_EQ(back.y, ran.y);

  const Update u = estimate_update(loop_model(config_), config_.estimator, back);
  const Update& expected = *outcome.update;
  EXPECT_EQ(u.theta_next, expected.theta_next);
  EXPECT_EQ(u.covariance, expected.covariance);
  EXPECT_EQ(u.theta_next.size(), 5);
  EXPECT_NE(u.theta_next, ran.theta);  // the update moves theta
}

TEST_F(RationalImport, AThetaOfTheWrongLengthNamesNumeratorAndDenominator) {
  settings_.theta = config_.theta_init.head(3);
  const std::string why = error_of([&] {
    check_recording(read_csv_recording(write_csv("rec.csv", columns_), {}), settings_, config_,
                    "stage.toml");
  });
  EXPECT_NE(why.find("--theta has 3 entries, the basis of stage.toml has 5 (a, j, s, d1, d2)"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("numerator (a, j, s) first, then denominator (d1, d2)"), std::string::npos)
      << why;
}

TEST_F(RationalImport, AThetaWhoseDenominatorIsUnstableIsRefused) {
  // A = 1 + d1 phi_1 + d2 phi_2 with phi_2 = (-2 q^-1 + q^-2) / Ts^2: d2 = -Ts^2 puts a root
  // of A = 1 + 2 q^-1 - q^-2 outside the unit circle (1 + sqrt 2).
  settings_.task = 7;
  settings_.theta[4] = -config_.Ts * config_.Ts;
  const std::string why = error_of([&] {
    check_recording(read_csv_recording(write_csv("rec.csv", columns_), {}), settings_, config_,
                    "stage.toml");
  });
  EXPECT_NE(why.find("--theta (task 7): A(theta) = 1 + sum phi_j theta_j of the [basis] "
                     "denominator of stage.toml (d1 = 0, d2 = -2.5"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("has a root of magnitude 2.414214 (on or outside the unit circle)"),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("the recording cannot have run with this theta"), std::string::npos) << why;
  // A stable one passes.
  settings_.theta[4] = 0.1 * config_.Ts * config_.Ts;
  EXPECT_EQ(check_recording(read_csv_recording(write_csv("rec2.csv", columns_), {}), settings_,
                            config_, "stage.toml")
                .data.theta,
            settings_.theta);
}

}  // namespace
}  // namespace ffrig::import::testing
