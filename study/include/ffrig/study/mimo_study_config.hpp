// The multi-axis study's setup from a multi-axis config ([[axes]], mimo_config.hpp).
#pragma once

#include "ffrig/rig_config.hpp"
#include "ffrig/study/mimo_study.hpp"

namespace ffrig::study {

/// True if the config is a stage of more than one axis (the study then runs mimo_study.hpp;
/// otherwise the one-axis study, unchanged).
bool is_multi_axis(const RigConfig& rig);

/// The stage, noise, references, theta0, theta_init, estimator settings, Ts and seed of a
/// multi-axis config (the tuned Cff: without the coupling entries if [tuning] coupling = false).
/// @throws ConfigError unless is_multi_axis(rig), or for a config the core refuses.
MimoStudySetup mimo_study_setup(const RigConfig& rig);

}  // namespace ffrig::study
