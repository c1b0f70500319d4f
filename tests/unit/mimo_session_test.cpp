// The multi-axis engine (mimo_session.hpp) on the config's stages: one axis is the one-axis
// engine bit for bit, the gantry converges to within 1.25 lambda on every axis, and each axis's
// guard decides on its own entries.
#include "ffrig/mimo_session.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/session.hpp"

namespace ffrig {
namespace {

const std::string kGantry = std::string(FFRIG_SOURCE_DIR) + "/examples/gantry/gantry.toml";
const std::string kGantry3 = std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/gantry3.toml";

// The paper's stage as one [[axes]] table and its entry (config/paper.toml's values).
const std::string kOneAxis = std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/one_axis.toml";

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TEST(MimoSession, OneAxisIsTheOneAxisEngineBitForBit) {
  for (const char* method : {"prop", "m1", "m2"}) {
    RigConfig one = load_rig_config(kOneAxis);
    RigConfig paper = load_rig_config(default_config_path());
    one.estimator.method = paper.estimator.method = parse_method(method);
    MimoSession mimo(one);
    InProcessSession siso(paper);
    for (int j = 0; j < 4; ++j) {
      const MimoTaskOutcome a = mimo.run_next_task();
      const TaskOutcome b = siso.run_next_task();
      ASSERT_TRUE(same_bits(a.theta, b.theta)) << method << " task " << j;
      EXPECT_EQ(a.error[0].rms, b.error.rms) << method << " task " << j;
      ASSERT_EQ(a.update.has_value(), b.update.has_value());
      if (a.update) {
        EXPECT_TRUE(same_bits(a.update->update.theta_next, b.update->theta_next)) << method;
        EXPECT_TRUE(same_bits(a.update->update.std, b.update->std)) << method;
        EXPECT_EQ(a.decisions[0].accepted, b.decision.accepted);
      }
      EXPECT_TRUE(same_bits(a.theta_after, b.theta_after)) << method << " task " << j;
    }
  }
}

TEST(MimoSession, TheGantryConvergesToLambdaOnEveryAxis) {
  for (const std::string& file : {kGantry, kGantry3}) {
    RigConfig c = load_rig_config(file);
    c.tasks = 3;
    MimoSession s(c);
    MimoTaskOutcome t;
    for (int j = 0; j < 3; ++j) t = s.run_next_task();
    for (std::size_t a = 0; a < c.mimo->size(); ++a) {
      const double ratio = t.error[a].rms / c.mimo->axes[a].lambda;
      EXPECT_LT(ratio, 1.25) << file << " axis " << c.mimo->axes[a].name;
      // The residual is the noise: lambda_hat near each axis's lambda.
      EXPECT_GT(t.update->lambda_hat[a], 0.5 * c.mimo->axes[a].lambda);
    }
    EXPECT_EQ(s.converged_after(), 1) << file;
    const Eigen::VectorXd rel = (s.theta() - s.theta0()).cwiseQuotient(s.theta0());
    EXPECT_LT(rel.cwiseAbs().maxCoeff(), 1e-3) << file;
  }
}

TEST(MimoSession, WithoutTheCouplingEntriesCrossTalkStays) {
  RigConfig c = load_rig_config(kGantry, {"tuning.coupling=false"});
  c.tasks = 3;
  MimoSession s(c);
  EXPECT_EQ(s.names(), (std::vector<std::string>{"v[x,x]", "a[x,x]", "v[y,y]", "a[y,y]"}));
  MimoTaskOutcome t;
  for (int j = 0; j < 3; ++j) t = s.run_next_task();
  for (std::size_t a = 0; a < 2; ++a)
    EXPECT_GT(t.error[a].rms, 100 * c.mimo->axes[a].lambda) << c.mimo->axes[a].name;
}

TEST(MimoSession, EachAxisGuardsTheEntriesThatFeedItsDrive) {
  RigConfig c = load_rig_config(kGantry);
  // y <- x (entry 2) may leave 0 by 0.1 kg only: y's update is refused, x's applied.
  c.mimo->feedforward[2].min_step[0] = 0.1;
  MimoSession s(c);
  const MimoTaskOutcome t = s.run_next_task();
  ASSERT_EQ(t.decisions.size(), 2u);
  EXPECT_TRUE(t.decisions[0].accepted) << t.decisions[0].reason;
  EXPECT_FALSE(t.decisions[1].accepted);
  EXPECT_NE(t.decisions[1].reason.find("a[y,x]"), std::string::npos) << t.decisions[1].reason;
  EXPECT_NE(t.decisions[1].reason.find("min_step[0] of its [[feedforward]] entry"),
            std::string::npos)
      << t.decisions[1].reason;
  EXPECT_FALSE(t.applied());
  // x's entries (v[x,x], a[x,x], a[x,y]) moved, y's (a[y,x], v[y,y], a[y,y]) kept theta_init.
  const Eigen::VectorXd init = mimo_theta_init(*c.mimo);
  for (Eigen::Index i = 0; i < 3; ++i) EXPECT_EQ(s.theta()[i], t.update->update.theta_next[i]);
  for (Eigen::Index i = 3; i < 6; ++i) EXPECT_EQ(s.theta()[i], init[i]);
}

TEST(MimoSession, TheOneAxisEngineRefusesAxes) {
  const RigConfig c = load_rig_config(kGantry);
  EXPECT_THROW(InProcessSession{c}, ConfigError);
  EXPECT_THROW(MimoSession{load_rig_config(default_config_path())}, ConfigError);
}

}  // namespace
}  // namespace ffrig
