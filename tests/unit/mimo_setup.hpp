// The multi-axis test stage: an H-drive (x, y) whose y carriage loads x. Each axis has the
// paper's feedback controller; Cff has the diagonal entries {v, a} (viscous friction, mass) and
// two coupling entries {a}: the y carriage's acceleration pushes on x (Cff_xy) and the x
// motion on y (Cff_yx, through the carriage's yaw). theta = [v_xx, a_xx, a_xy, a_yx, v_yy, a_yy].
#pragma once

#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/reference.hpp"

namespace ffrig::test {

struct HDrive {
  double Ts = 5e-4;
  std::size_t samples = 3000;
  MimoLoopModel model;
  Eigen::VectorXd theta0, theta_init;
  std::vector<std::vector<double>> reference;
  MimoNoise noise;
  std::uint64_t seed = 7;
};

inline std::vector<double> hdrive_reference(double start, std::vector<double> moves, double Ts,
                                            std::size_t n) {
  ReferenceConfig rc;
  rc.start_time = start;
  rc.moves = std::move(moves);
  rc.dwell = 0.25;
  return sample_reference(ThirdOrderSetpoint(rc), Ts, n).r;
}

/// `coupled`: with the coupling entries (else the diagonal alone, a decoupled stage).
inline HDrive hdrive(bool coupled = true) {
  HDrive h;
  const auto v = [&] { return difference_basis("v", 1, h.Ts); };
  const auto a = [&] { return difference_basis("a", 2, h.Ts); };
  std::vector<CffEntry> entries = {{0, 0, Basis({v(), a()})}};
  if (coupled) {
    entries.push_back({0, 1, Basis({a()})});
    entries.push_back({1, 0, Basis({a()})});
  }
  entries.push_back({1, 1, Basis({v(), a()})});
  h.model.cff = CffStructure(2, entries);
  h.model.feedback = diagonal_matrix({paper_feedback_controller(), paper_feedback_controller()});
  h.model.axis_names = {"x", "y"};
  if (coupled) {
    h.theta0.resize(6);
    h.theta0 << 40.0, 22.0, 2.5, 1.2, 25.0, 14.0;
    h.theta_init.resize(6);
    h.theta_init << 0.0, 16.0, 0.0, 0.0, 0.0, 10.0;
  } else {
    h.theta0.resize(4);
    h.theta0 << 40.0, 22.0, 25.0, 14.0;
    h.theta_init.resize(4);
    h.theta_init << 0.0, 16.0, 0.0, 10.0;
  }
  h.model.true_plant = exact_stage(h.model.cff, h.theta0);
  h.reference = {hdrive_reference(0.1, {0.1, -0.1}, h.Ts, h.samples),
                 hdrive_reference(0.22, {-0.06, 0.06}, h.Ts, h.samples)};
  h.noise.model = NoiseModel::kInverseSensitivity;
  h.noise.lambda = {2.5e-8, 4e-8};
  return h;
}

/// Task `task` of `realization` of the stage with Cff(theta).
inline MimoTaskData hdrive_task(const HDrive& h, const Eigen::VectorXd& theta, std::int64_t task,
                                std::uint64_t realization, bool noisy = true) {
  MimoNoise noise = h.noise;
  if (!noisy) noise.model = NoiseModel::kNone;
  MimoLoop loop(*h.model.true_plant, h.model, noise, h.reference, h.seed);
  MimoTaskData d;
  loop.run_task(theta, task, realization, d);
  return d;
}

/// A three-axis stage (x, y, z of a printer head): the diagonal {a}, couplings x <- y, y <- z and
/// z <- x {a}; theta = [a[x,x], a[x,y], a[y,y], a[y,z], a[z,z], a[z,x]].
inline HDrive three_axis() {
  HDrive s;
  const Basis a({difference_basis("a", 2, s.Ts)});
  s.model.cff = CffStructure(3, {{0, 0, a}, {0, 1, a}, {1, 1, a}, {1, 2, a}, {2, 2, a}, {2, 0, a}});
  const TransferFunction c = paper_feedback_controller();
  s.model.feedback = diagonal_matrix({c, c, c});
  s.model.axis_names = {"x", "y", "z"};
  s.theta0.resize(6);
  s.theta0 << 22.0, 1.5, 18.0, -1.0, 12.0, 0.8;
  s.theta_init.resize(6);
  s.theta_init << 16.0, 0.0, 14.0, 0.0, 9.0, 0.0;
  s.model.true_plant = exact_stage(s.model.cff, s.theta0);
  s.reference = {hdrive_reference(0.1, {0.1, -0.1}, s.Ts, s.samples),
                 hdrive_reference(0.22, {-0.06, 0.06}, s.Ts, s.samples),
                 hdrive_reference(0.16, {0.03, -0.03}, s.Ts, s.samples)};
  s.noise.lambda = {2.5e-8, 2.5e-8, 2.5e-8};
  return s;
}

}  // namespace ffrig::test
