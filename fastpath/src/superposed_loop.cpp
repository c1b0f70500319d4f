#include "ffrig/superposed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "ffrig/closed_loop.hpp"
#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/random.hpp"
#include "target_clones.hpp"

namespace ffrig {

namespace {

std::atomic<std::uint64_t> next_loop_id{1};

typedef double V4 __attribute__((vector_size(32)));
typedef long long I4 __attribute__((vector_size(32)));

__attribute__((always_inline)) inline V4 load4(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

__attribute__((always_inline)) inline void store4(double* p, V4 v) { std::memcpy(p, &v, sizeof v); }

// What one pass of fill_task adds up beside e and y.
struct FillSums {
  bool finite;     // every e and y sample finite
  double squares;  // sum of e^2 in error_stats_fast's order
  double peak;     // max |e| (meaningful when finite)
};

// e(k) = e_unforced(k) - sum_i theta_i gain_i(k), y(k) = r(k) - e(k), four samples at a time,
// with in the same pass x * 0 summed over e and y (0 exactly when every sample is finite: NaN
// and +-Inf give NaN) and error_stats_fast's sum and maximum of e: its partial sum j holds the
// samples k = j mod 4 and ends as (p0 + p2) + (p1 + p3), then the tail in order, as its two
// SSE2 accumulators do. NB: basis functions (0: nb of them).
template <std::size_t NB>
__attribute__((always_inline)) inline FillSums fill_pass(const double* theta, std::size_t nb,
                                                         const double* g, const double* unforced,
                                                         const double* r, double* e, double* y,
                                                         std::size_t n) {
  const std::size_t count = NB > 0 ? NB : nb;
  const I4 magnitude = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                        0x7fffffffffffffffLL};
  V4 probe = {}, squares = {}, peak = {};
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    V4 v = load4(unforced + k);
    for (std::size_t i = 0; i < count; ++i) v -= theta[i] * load4(g + i * n + k);
    const V4 out = load4(r + k) - v;
    store4(e + k, v);
    store4(y + k, out);
    probe += v * 0.0 + out * 0.0;
    squares += v * v;
    const V4 a = (V4)((I4)v & magnitude);
    peak = a > peak ? a : peak;
  }
  double total = (squares[0] + squares[2]) + (squares[1] + squares[3]);
  double top = std::max(std::max(peak[0], peak[1]), std::max(peak[2], peak[3]));
  double tail_probe = 0.0;
  for (; k < n; ++k) {
    double v = unforced[k];
    for (std::size_t i = 0; i < count; ++i) v -= theta[i] * g[i * n + k];
    e[k] = v;
    y[k] = r[k] - v;
    tail_probe += v * 0.0 + y[k] * 0.0;
    total += v * v;
    top = std::max(top, std::abs(v));
  }
  const bool finite =
      tail_probe == 0.0 && probe[0] == 0.0 && probe[1] == 0.0 && probe[2] == 0.0 && probe[3] == 0.0;
  return {finite, total, top};
}

FFRIG_TARGET_CLONES
FillSums fill_kernel(const double* theta, std::size_t nb, const double* g, const double* unforced,
                     const double* r, double* e, double* y, std::size_t n) {
  switch (nb) {
    case 1:
      return fill_pass<1>(theta, nb, g, unforced, r, e, y, n);
    case 2:
      return fill_pass<2>(theta, nb, g, unforced, r, e, y, n);
    case 3:
      return fill_pass<3>(theta, nb, g, unforced, r, e, y, n);
    default:
      return fill_pass<0>(theta, nb, g, unforced, r, e, y, n);
  }
}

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
    : id_(next_loop_id++),
      reference_((validate(config), reference_signal(config))),
      noise_model_(config.noise.model),
      lambda_(config.noise.lambda),
      seed_(config.seed) {
  if (config.basis.rational())
    throw ConfigError(
        "the superposed loop needs Cff affine in theta, which a rational basis B/A is not: "
        "simulate the tasks sample by sample (ffrig-study --loop simulated)");
  reference_finite_ =
      std::all_of(reference_.begin(), reference_.end(), [](double x) { return std::isfinite(x); });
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
  if (noise_model_ == NoiseModel::kInverseSensitivity) {
    // noise_response's -(lambda eps) and the sum in one pass over out (the same two roundings).
    const std::size_t n = reference_.size();
    out.resize(n);
    GaussianSource gauss(stream_seed(seed_, realization, static_cast<std::uint64_t>(task)));
    gauss.fill(out.data(), n);
    for (std::size_t k = 0; k < n; ++k) out[k] = free_error_[k] + -(lambda_ * out[k]);
    return;
  }
  noise_response(realization, task, out);
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = free_error_[k] + out[k];
}

SuperposedLoop::Filled SuperposedLoop::fill_task(const Eigen::VectorXd& theta, std::int64_t task,
                                                 const std::vector<double>& unforced, TaskData& out,
                                                 bool r_in_place) const {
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
  // reads half of what copying moves (nothing at all when the caller knows it is there).
  if (!r_in_place &&
      (out.r.size() != n || std::memcmp(out.r.data(), reference_.data(), n * sizeof(double)) != 0))
    out.r.assign(reference_.begin(), reference_.end());
  out.u.clear();
  out.y.resize(n);
  out.e.resize(n);
  // One pass: e, y, and what a later pass over them would otherwise learn (Filled).
  const FillSums sums = fill_kernel(theta.data(), basis_size_, gain_.data(), unforced.data(),
                                    reference_.data(), out.e.data(), out.y.data(), n);
  Filled filled;
  filled.finite = sums.finite && reference_finite_;
  if (filled.finite) {
#if defined(__SSE2__)
    filled.error.max_abs = sums.peak;
    filled.error.rms = n == 0 ? 0.0 : std::sqrt(sums.squares / static_cast<double>(n));
#else
    filled.error = error_stats_fast(out.e);  // one sum in order there, not four partial sums
#endif
  }
  return filled;
}

}  // namespace ffrig
