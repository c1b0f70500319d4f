#include "ffrig/superposed_loop.hpp"

#include <fmt/format.h>

#include <cstring>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/random.hpp"

namespace ffrig {

namespace {

// e of one noise-free task with Cff(theta), by the rig's own controller and plant objects.
std::vector<double> noise_free_error(const RigConfig& config, const Eigen::VectorXd& theta) {
  NoiseConfig quiet = config.noise;
  quiet.model = NoiseModel::kNone;
  FeedbackFeedforwardController controller(config.feedback, config.basis, reference_signal(config));
  PlantEmulator plant(true_plant(config), quiet, config.feedback, config.seed);
  TaskData data;
  run_task(controller, plant, theta, 0, 0, data);
  return data.e;
}

}  // namespace

SuperposedLoop::SuperposedLoop(const RigConfig& config)
    : reference_((validate(config), reference_signal(config))),
      noise_model_(config.noise.model),
      lambda_(config.noise.lambda),
      seed_(config.seed) {
  if (config.basis.rational())
    throw ConfigError(
        "the superposed loop needs Cff affine in theta, which a rational basis B/A is not: "
        "simulate the tasks sample by sample (ffrig-study --loop simulated)");
  const auto n = static_cast<Eigen::Index>(config.basis.size());
  free_error_ = noise_free_error(config, Eigen::VectorXd::Zero(n));
  // e_r is affine in theta: its slope along theta_i is what a unit theta_i takes off e_r(0).
  basis_size_ = static_cast<std::size_t>(n);
  gain_.resize(free_error_.size() * basis_size_);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::vector<double> e = noise_free_error(config, Eigen::VectorXd::Unit(n, i));
    for (std::size_t k = 0; k < e.size(); ++k)
      gain_[static_cast<std::size_t>(i) * e.size() + k] = free_error_[k] - e[k];
  }
  if (noise_model_ == NoiseModel::kWhite || noise_model_ == NoiseModel::kColoured) {
    quiet_controller_ = std::make_unique<FeedbackFeedforwardController>(
        config.feedback, config.basis, std::vector<double>(reference_.size(), 0.0));
    noisy_plant_ = std::make_unique<PlantEmulator>(true_plant(config), config.noise,
                                                   config.feedback, config.seed);
  }
}

SuperposedLoop::~SuperposedLoop() = default;

void SuperposedLoop::noise_response(std::uint64_t realization, std::int64_t task,
                                    std::vector<double>& out) {
  const std::size_t n = reference_.size();
  out.resize(n);
  switch (noise_model_) {
    case NoiseModel::kNone:
      std::fill(out.begin(), out.end(), 0.0);
      return;
    case NoiseModel::kInverseSensitivity: {
      // The plant emulator draws one eps per sample from this stream; with S H = 1 the loop
      // passes it to e unchanged: e = e_r - eps.
      GaussianSource gauss(stream_seed(seed_, realization, static_cast<std::uint64_t>(task)));
      gauss.fill(out.data(), n);
      for (std::size_t k = 0; k < n; ++k) out[k] = -(lambda_ * out[k]);
      return;
    }
    case NoiseModel::kWhite:
    case NoiseModel::kColoured: {
      TaskData data;
      const Eigen::VectorXd no_feedforward =
          Eigen::VectorXd::Zero(static_cast<Eigen::Index>(basis_size_));
      run_task(*quiet_controller_, *noisy_plant_, no_feedforward, task, realization, data);
      out = data.e;
      return;
    }
  }
}

void SuperposedLoop::unforced_error(std::uint64_t realization, std::int64_t task,
                                    std::vector<double>& out) {
  noise_response(realization, task, out);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = free_error_[k] + out[k];
}

void SuperposedLoop::fill_task(const Eigen::VectorXd& theta, std::int64_t task,
                               const std::vector<double>& unforced, TaskData& out) const {
  const std::size_t n = reference_.size();
  if (static_cast<std::size_t>(theta.size()) != basis_size_)
    throw LengthMismatchError(fmt::format("superposed loop: theta has {} entries, the basis {}",
                                          theta.size(), basis_size_));
  if (unforced.size() != n)
    throw LengthMismatchError(
        fmt::format("superposed loop: task {}: the unforced error has {} samples, the task {}",
                    task, unforced.size(), n));
  out.task = task;
  out.theta = theta;
  // The session's buffers are reused task after task: r is mostly there already, and comparing
  // reads half of what copying moves.
  if (out.r.size() != n || std::memcmp(out.r.data(), reference_.data(), n * sizeof(double)) != 0)
    out.r.assign(reference_.begin(), reference_.end());
  out.u.clear();
  out.y.resize(n);
  out.e.resize(n);
  // One pass: e(k) = e_unforced(k) - sum_i theta_i gain_i(k), y(k) = r(k) - e(k); unrolled
  // over the basis for the usual sizes, so that it vectorises along k.
  switch (basis_size_) {
    case 1:
      fill<1>(theta.data(), unforced.data(), out);
      break;
    case 2:
      fill<2>(theta.data(), unforced.data(), out);
      break;
    case 3:
      fill<3>(theta.data(), unforced.data(), out);
      break;
    default:
      fill<0>(theta.data(), unforced.data(), out);
  }
}

template <std::size_t NB>
void SuperposedLoop::fill(const double* theta, const double* unforced, TaskData& out) const {
  const std::size_t n = reference_.size();
  const std::size_t nb = NB > 0 ? NB : basis_size_;
  const double* g = gain_.data();
  const double* r = reference_.data();
  double* e = out.e.data();
  double* y = out.y.data();
  for (std::size_t k = 0; k < n; ++k) {
    double v = unforced[k];
    for (std::size_t i = 0; i < nb; ++i) v -= theta[i] * g[i * n + k];
    e[k] = v;
    y[k] = r[k] - v;
  }
}

}  // namespace ffrig
