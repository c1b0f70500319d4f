// The study's setup of a test stage of tests/unit/mimo_setup.hpp (its first `samples` samples;
// 0: all).
#pragma once

#include "ffrig/study/mimo_study.hpp"
#include "mimo_setup.hpp"

namespace ffrig::study {

inline MimoStudySetup study_setup(const test::HDrive& h, std::size_t samples = 0) {
  MimoStudySetup s;
  s.model = h.model;
  s.noise = h.noise;
  for (const auto& r : h.reference)
    s.reference.emplace_back(
        r.begin(), r.begin() + static_cast<std::ptrdiff_t>(samples > 0 ? samples : r.size()));
  s.theta0 = h.theta0;
  s.theta_init = h.theta_init;
  s.Ts = h.Ts;
  s.seed = h.seed;
  return s;
}

}  // namespace ffrig::study
