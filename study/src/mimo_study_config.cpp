#include "ffrig/study/mimo_study_config.hpp"

#include "ffrig/errors.hpp"
#include "ffrig/mimo_config.hpp"

namespace ffrig::study {

bool is_multi_axis(const RigConfig& rig) { return rig.mimo && rig.mimo->size() > 1; }

MimoStudySetup mimo_study_setup(const RigConfig& rig) {
  if (!is_multi_axis(rig)) throw ConfigError("multi-axis study: the config has one axis");
  const MimoConfig& m = *rig.mimo;
  MimoStudySetup s;
  s.model = mimo_loop_model(m);
  s.extended_plant = mimo_extended_plant(m);
  s.noise = mimo_noise(rig);
  s.reference = mimo_reference_signals(rig);
  s.theta0 = mimo_theta0(m);
  s.theta_init = mimo_theta_init(m);
  s.estimator = mimo_estimator_config(rig);
  s.Ts = rig.Ts;
  s.seed = rig.seed;
  validate(s);
  return s;
}

}  // namespace ffrig::study
