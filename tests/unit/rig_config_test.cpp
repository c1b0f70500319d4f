// The rig's configuration as plain values (rig_config.hpp): the paper's setup as documented
// (Sect. VI), the plant, loop model and reference it implies, and the cross-section checks
// naming the keys to blame.
#include "ffrig/rig_config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/config_location.hpp"

namespace ffrig {
namespace {

TEST(RigConfig, ThePapersSetupAsDocumented) {
  const RigConfig c = paper_setup();
  EXPECT_EQ(c.Ts, 5e-4);
  EXPECT_EQ(c.basis.names(), (std::vector<std::string>{"a", "s"}));
  EXPECT_EQ(c.theta0, Eigen::Vector2d(22.0, 3e-5));
  EXPECT_EQ(c.theta_init, Eigen::Vector2d(16.0, 1e-5));
  EXPECT_EQ(c.plant_form, PlantForm::kExact);
  EXPECT_EQ(c.noise.lambda, 2.5e-8);
  EXPECT_NO_THROW(validate(c));
}

TEST(RigConfig, TheExactPlantAndTheLoopModelFollowTheConfig) {
  const RigConfig c = paper_setup();
  const TransferFunction p = true_plant(c), exact = exact_plant(c.basis, c.theta0);
  EXPECT_EQ(p.num(), exact.num());
  EXPECT_EQ(p.den(), exact.den());
  const LoopModel m = loop_model(c);
  EXPECT_EQ(m.basis.names(), c.basis.names());
  EXPECT_EQ(m.feedback.num(), c.feedback.num());
  EXPECT_EQ(m.feedback.den(), c.feedback.den());
  ASSERT_TRUE(m.true_plant.has_value());
  EXPECT_EQ(m.true_plant->den(), exact.den());
  EXPECT_EQ(reference_signal(c).size(), c.samples);  // r(k), k = 0..N-1
}

// The first key validate() blames for config c.
ConfigKey blamed(const RigConfig& c) {
  try {
    validate(c);
  } catch (const MisconfiguredKey& e) {
    return e.keys().empty() ? ConfigKey{"(none)", ""} : e.keys().front();
  }
  return {"(nothing thrown)", ""};
}

TEST(RigConfig, EachInconsistencyBlamesItsKey) {
  RigConfig c = paper_setup();
  c.Ts = 0.0;
  EXPECT_EQ(blamed(c), (ConfigKey{"rig", "Ts"}));
  c = paper_setup();
  c.samples = 9;
  EXPECT_EQ(blamed(c), (ConfigKey{"rig", "samples"}));
  c = paper_setup();
  c.tasks = 0;
  EXPECT_EQ(blamed(c), (ConfigKey{"rig", "tasks"}));
  c = paper_setup();
  c.theta0 = Eigen::Vector3d(22.0, 3e-5, 0.0);  // three parameters for a basis of two
  EXPECT_EQ(blamed(c), (ConfigKey{"plant", "theta0"}));
  c = paper_setup();
  c.theta_init = Eigen::VectorXd::Ones(1);
  EXPECT_EQ(blamed(c), (ConfigKey{"tuning", "theta_init"}));
}

}  // namespace
}  // namespace ffrig
