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
typedef double V8 __attribute__((vector_size(64)));
typedef long long I8 __attribute__((vector_size(64)));

template <typename V>
__attribute__((always_inline)) inline V load(const double* p) {
  V v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename V>
__attribute__((always_inline)) inline void store(double* p, V v) {
  std::memcpy(p, &v, sizeof v);
}

// What one pass of fill_task adds up beside e and y.
struct FillSums {
  bool finite;     // every e and y sample finite
  double squares;  // sum of e^2 in error_stats_fast's order
  double peak;     // max |e| (meaningful when finite)
};

// e(k) = e_unforced(k) - sum_i theta_i gain_i(k), y(k) = r(k) - e(k) of the W samples at k
// (W = 4 or 8, lane-wise the same operations), with x * 0 of e and y added to probe (0 exactly
// when every sample is finite: NaN and +-Inf give NaN), |e| into peak (a maximum: any order)
// and e^2 into error_stats_fast's four partial sums (partial j holds the samples k = j mod 4
// in order: the first four, then the next four).
template <typename V, typename I, std::size_t NB>
__attribute__((always_inline)) inline void fill_step(const double* theta, std::size_t count,
                                                     const double* g, const double* unforced,
                                                     const double* r, double* e, double* y,
                                                     std::size_t n, std::size_t k, V& probe,
                                                     V4& squares, V& peak) {
  constexpr std::size_t W = sizeof(V) / sizeof(double);
  I magnitude;
  for (std::size_t j = 0; j < W; ++j) magnitude[j] = 0x7fffffffffffffffLL;
  V v = load<V>(unforced + k);
  for (std::size_t i = 0; i < (NB > 0 ? NB : count); ++i) v -= theta[i] * load<V>(g + i * n + k);
  const V out = load<V>(r + k) - v;
  store(e + k, v);
  store(y + k, out);
  probe += v * 0.0 + out * 0.0;
  const V sq = v * v;
  for (std::size_t j = 0; j < W; j += 4) {
    V4 part;
    std::memcpy(&part, reinterpret_cast<const double*>(&sq) + j, sizeof part);
    squares += part;
  }
  const V a = (V)((I)v & magnitude);
  peak = a > peak ? a : peak;
}

// fill_step over all samples, eight at a time, then four, then the tail one by one; the four
// partial sums end as (p0 + p2) + (p1 + p3), then the tail in order, as error_stats_fast's two
// SSE2 accumulators do. NB: basis functions (0: nb of them).
template <std::size_t NB>
__attribute__((always_inline)) inline FillSums fill_pass(const double* theta, std::size_t nb,
                                                         const double* g, const double* unforced,
                                                         const double* r, double* e, double* y,
                                                         std::size_t n) {
  const std::size_t count = NB > 0 ? NB : nb;
  V8 probe = {}, peak = {};
  V4 squares = {}, probe4 = {}, peak4 = {};
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8)
    fill_step<V8, I8, NB>(theta, count, g, unforced, r, e, y, n, k, probe, squares, peak);
  if (k + 4 <= n) {
    fill_step<V4, I4, NB>(theta, count, g, unforced, r, e, y, n, k, probe4, squares, peak4);
    k += 4;
  }
  double total = (squares[0] + squares[2]) + (squares[1] + squares[3]);
  double top = 0.0;
  bool finite = true;
  for (std::size_t j = 0; j < 8; ++j) {
    top = std::max(top, peak[j]);
    finite = finite && probe[j] == 0.0;
  }
  for (std::size_t j = 0; j < 4; ++j) {
    top = std::max(top, peak4[j]);
    finite = finite && probe4[j] == 0.0;
  }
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
  return {finite && tail_probe == 0.0, total, top};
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
