#include "ffrig/loop_analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/plant.hpp"

namespace ffrig {
namespace {

using Complex = std::complex<long double>;
constexpr long double kPi = 3.141592653589793238462643383279502884L;
constexpr int kPointsPerDecade = 2000;
constexpr int kDecades = 5;

// p(q^-1) at q^-1 = w, by Horner in long double: the exact plant's (1 - q^-1)^2 factor
// cancels to ~1e-11 of its coefficients at the grid's lowest frequency.
Complex evaluate(const Polynomial& p, Complex w) {
  Complex acc = 0.0L;
  const auto& c = p.coefficients();
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * w + static_cast<long double>(*it);
  return acc;
}

// L = n / (d (1 - q^-1)^integrators) on the unit circle, as functions of the normalised angular
// frequency omega in [0, pi] (omega = 2 pi f Ts). The poles at z = 1 are kept apart, as the
// plant emulator realises them (realize_with_integrators): (1 - w)^m is exact and small near
// DC where the expanded polynomial would cancel, and exactly 0 at DC (S = 0, T = 1 there).
struct Loop {
  Polynomial n;
  Polynomial d;
  int integrators = 0;

  struct Value {
    Complex n, d;
  };
  Value at(long double omega) const {
    // q^-1 = e^{-j omega}; exactly real at 0 and Nyquist, where L is real (sinl(pi) is not 0).
    const Complex w = omega == kPi ? Complex(-1.0L, 0.0L)
                      : omega == 0 ? Complex(1.0L, 0.0L)
                                   : Complex(std::cos(omega), -std::sin(omega));
    Complex den = evaluate(d, w);
    for (int i = 0; i < integrators; ++i) den *= 1.0L - w;
    return {evaluate(n, w), den};
  }
  // The functions of L below, of a value of at(): feedback_checks evaluates at() once per grid
  // point and derives them all from it (the same operations, so the same bits as from at()).
  // Zero at a gain crossover (|L| = 1).
  static long double log_gain(const Value& v) {
    return std::log(std::abs(v.n)) - std::log(std::abs(v.d));
  }
  // Im(L) |d|^2, continuous (no poles): zero where L is real.
  static long double imaginary(const Value& v) { return (v.n * std::conj(v.d)).imag(); }
  static long double real(const Value& v) { return (v.n * std::conj(v.d)).real(); }
  static long double abs_s(const Value& v) { return std::abs(v.d) / std::abs(v.d + v.n); }
  static long double abs_t(const Value& v) { return std::abs(v.n) / std::abs(v.d + v.n); }
};

Loop make_loop(const TransferFunction& plant, const TransferFunction& controller) {
  const PlantRealization p = realize_with_integrators(plant);
  const PlantRealization c = realize_with_integrators(controller);
  return {p.rest.num() * c.rest.num(), p.rest.den() * c.rest.den(), p.integrators + c.integrators};
}

// The grid in omega: 0, then kPointsPerDecade per decade from 1e-kDecades pi to pi exactly.
// Computed once per process (10^4 powl calls; every study computes the checks twice).
const std::vector<long double>& omega_grid() {
  static const std::vector<long double> grid = [] {
    const int n = kPointsPerDecade * kDecades;
    std::vector<long double> w(static_cast<std::size_t>(n) + 2);
    w[0] = 0.0L;
    for (int i = 0; i <= n; ++i)
      w[static_cast<std::size_t>(i) + 1] =
          kPi * std::pow(10.0L, static_cast<long double>(i - n) / kPointsPerDecade);
    w.back() = kPi;
    return w;
  }();
  return grid;
}

template <class F>
long double bisect(const F& g, long double a, long double b) {
  long double ga = g(a);
  for (int i = 0; i < 200 && b - a > 1e-18L * b; ++i) {
    const long double m = 0.5L * (a + b);
    const long double gm = g(m);
    if (gm == 0.0L) return m;
    if ((gm < 0) == (ga < 0))
      a = m, ga = gm;
    else
      b = m;
  }
  return 0.5L * (a + b);
}

// The maximum of a unimodal h on [a, b] by golden-section search; returns (argmax, max), never
// below the values at the ends (a grid maximum stays a lower bound).
template <class F>
std::pair<long double, long double> golden_max(const F& h, long double a, long double b) {
  const long double r = (std::sqrt(5.0L) - 1.0L) / 2.0L;
  long double x1 = b - r * (b - a), x2 = a + r * (b - a);
  long double h1 = h(x1), h2 = h(x2);
  for (int i = 0; i < 200 && b - a > 1e-18L * b; ++i) {
    if (h1 < h2)
      a = x1, x1 = x2, h1 = h2, x2 = a + r * (b - a), h2 = h(x2);
    else
      b = x2, x2 = x1, h2 = h1, x1 = b - r * (b - a), h1 = h(x1);
  }
  std::pair<long double, long double> best{x1, h1};
  for (const long double x : {a, b, x2})
    if (const long double v = h(x); v > best.second) best = {x, v};
  return best;
}

// The largest value of h on the grid, refined between the grid neighbours of its index; on_grid
// holds h's values at w. NaN values (0/0: a zero and a pole of L both at z = 1 make S and T
// undefined at DC) never win.
template <class F>
std::pair<long double, long double> peak(const F& h, const std::vector<long double>& w,
                                         const std::vector<long double>& on_grid) {
  std::size_t best = 0;
  long double best_value = -std::numeric_limits<long double>::infinity();
  for (std::size_t i = 0; i < w.size(); ++i)
    if (const long double v = on_grid[i]; v > best_value) best = i, best_value = v;
  const long double a = w[best == 0 ? 0 : best - 1];
  const long double b = w[std::min(best + 1, w.size() - 1)];
  const auto refined = golden_max(h, a, b);
  return refined.second > best_value ? refined : std::make_pair(w[best], best_value);
}

long double degrees(long double rad) { return rad * 180.0L / kPi; }

}  // namespace

std::vector<double> loop_frequency_grid(double Ts) {
  if (!(std::isfinite(Ts) && Ts > 0))
    throw ConfigError(fmt::format("feedback checks: Ts = {} must be finite and > 0", Ts));
  std::vector<double> f;
  for (const long double w : omega_grid())
    f.push_back(static_cast<double>(w / (2.0L * kPi * static_cast<long double>(Ts))));
  return f;
}

LoopResponse loop_response(const TransferFunction& plant, const TransferFunction& controller,
                           double Ts, const std::vector<double>& f) {
  const Loop loop = make_loop(plant, controller);
  LoopResponse r;
  r.f = f;
  for (const double fi : f) {
    const Loop::Value v = loop.at(2.0L * kPi * fi * static_cast<long double>(Ts));
    const Complex closed = v.d + v.n;
    r.L.push_back(v.d == 0.0L ? std::complex<double>(std::numeric_limits<double>::infinity())
                              : std::complex<double>(v.n / v.d));
    r.S.push_back(std::complex<double>(v.d / closed));
    r.T.push_back(std::complex<double>(v.n / closed));
  }
  return r;
}

FeedbackChecks feedback_checks(const TransferFunction& plant, const TransferFunction& controller,
                               double Ts, const FeedbackLimits& limits) {
  loop_frequency_grid(Ts);  // checks Ts
  const Loop loop = make_loop(plant, controller);
  const std::vector<long double>& w = omega_grid();
  // L's value at every grid point once; the peaks and crossovers below read these.
  std::vector<Loop::Value> at_grid(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) at_grid[i] = loop.at(w[i]);
  auto on_grid = [&](long double (*f)(const Loop::Value&)) {
    std::vector<long double> v(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) v[i] = f(at_grid[i]);
    return v;
  };
  const long double to_hz = 1.0L / (2.0L * kPi * static_cast<long double>(Ts));
  FeedbackChecks c;
  c.Ts = Ts;
  c.nyquist = 0.5 / Ts;
  c.grid_points = w.size();
  c.limits = limits;

  // The closed loop's poles: the roots of den_P den_C + num_P num_C (as validate() checks).
  const TransferFunction closed(plant.num() * controller.num(),
                                plant.den() * controller.den() + plant.num() * controller.num());
  c.closed_loop_max_pole = closed.max_pole_magnitude();
  c.closed_loop_stable = schur_cohn_stable(closed.den());

  const auto s =
      peak([&](long double x) { return Loop::abs_s(loop.at(x)); }, w, on_grid(&Loop::abs_s));
  c.max_sensitivity = static_cast<double>(s.second);
  c.f_max_sensitivity = static_cast<double>(s.first * to_hz);
  c.modulus_margin = 1.0 / c.max_sensitivity;
  const auto t =
      peak([&](long double x) { return Loop::abs_t(loop.at(x)); }, w, on_grid(&Loop::abs_t));
  c.max_complementary = static_cast<double>(t.second);
  c.f_max_complementary = static_cast<double>(t.first * to_hz);

  // Crossovers: sign changes between grid neighbours (omega > 0: L is infinite at a pole of
  // z = 1), and grid points where the function is exactly 0 (omega = pi always has Im L = 0).
  auto gain = [&](long double x) { return Loop::log_gain(loop.at(x)); };
  auto imag = [&](long double x) { return Loop::imaginary(loop.at(x)); };
  auto add_gain_crossover = [&](long double x) {
    const Loop::Value v = loop.at(x);
    c.gain_crossovers.push_back(
        {static_cast<double>(x * to_hz),
         static_cast<double>(degrees(std::arg(-(v.n * std::conj(v.d)))))});  // 180 + arg L
  };
  auto add_phase_crossover = [&](long double x) {
    const Loop::Value v = loop.at(x);
    if (Loop::real(v) >= 0) return;  // arg L = 0, not -180 deg
    c.phase_crossovers.push_back(
        {static_cast<double>(x * to_hz), static_cast<double>(std::abs(v.d) / std::abs(v.n))});
  };
  const std::vector<long double> gains = on_grid(&Loop::log_gain);
  const std::vector<long double> imags = on_grid(&Loop::imaginary);
  for (std::size_t i = 1; i < w.size(); ++i) {
    const long double g0 = gains[i], h0 = imags[i];
    if (g0 == 0.0L) add_gain_crossover(w[i]);
    if (h0 == 0.0L) add_phase_crossover(w[i]);
    if (i + 1 == w.size()) break;
    const long double g1 = gains[i + 1], h1 = imags[i + 1];
    if (g0 != 0.0L && g1 != 0.0L && (g0 < 0) != (g1 < 0))
      add_gain_crossover(bisect(gain, w[i], w[i + 1]));
    if (h0 != 0.0L && h1 != 0.0L && (h0 < 0) != (h1 < 0))
      add_phase_crossover(bisect(imag, w[i], w[i + 1]));
  }
  for (const LoopCrossover& x : c.gain_crossovers)
    if (x.margin < c.phase_margin_deg) c.phase_margin_deg = x.margin, c.f_phase_margin = x.f;
  for (const LoopCrossover& x : c.phase_crossovers)
    if (std::abs(std::log(x.margin)) < std::abs(std::log(c.gain_margin)))
      c.gain_margin = x.margin, c.f_gain_margin = x.f;

  if (!c.closed_loop_stable)
    c.warnings.push_back(fmt::format(
        "the closed loop with this plant and Cfb is unstable (largest pole |z| = {:.6g}): the "
        "margins describe a loop that does not settle",
        c.closed_loop_max_pole));
  if (c.max_sensitivity > limits.max_sensitivity)
    c.warnings.push_back(fmt::format(
        "max|S| = {:.3g} ({:.1f} dB) at {:.4g} Hz is above {:.3g} ({:.1f} dB): modulus margin "
        "{:.3g}; disturbances there are amplified {:.3g} times and L passes close to -1",
        c.max_sensitivity, to_db(c.max_sensitivity), c.f_max_sensitivity, limits.max_sensitivity,
        to_db(limits.max_sensitivity), c.modulus_margin, c.max_sensitivity));
  if (std::isfinite(c.gain_margin) && std::abs(to_db(c.gain_margin)) < limits.min_gain_margin_db)
    c.warnings.push_back(fmt::format(
        "gain margin {:.3g} ({:.1f} dB) at {:.4g} Hz is within {:.1f} dB of 0 dB: a gain change "
        "by that factor reaches -1",
        c.gain_margin, to_db(c.gain_margin), c.f_gain_margin, limits.min_gain_margin_db));
  if (c.phase_margin_deg < limits.min_phase_margin_deg)
    c.warnings.push_back(fmt::format("phase margin {:.1f} deg at {:.4g} Hz is below {:.1f} deg",
                                     c.phase_margin_deg, c.f_phase_margin,
                                     limits.min_phase_margin_deg));
  return c;
}

std::vector<std::string> describe(const FeedbackChecks& c) {
  std::vector<std::string> lines;
  lines.push_back(fmt::format(
      "feedback checks of L = P Cfb up to Nyquist {:.6g} Hz ({} frequencies): closed loop {}, "
      "max|S| = {:.3g} ({:.1f} dB) at {:.4g} Hz (modulus margin {:.3g}), max|T| = {:.3g} "
      "({:.1f} dB) at {:.4g} Hz",
      c.nyquist, c.grid_points, c.closed_loop_stable ? "stable" : "UNSTABLE", c.max_sensitivity,
      to_db(c.max_sensitivity), c.f_max_sensitivity, c.modulus_margin, c.max_complementary,
      to_db(c.max_complementary), c.f_max_complementary));
  const std::string gm =
      std::isfinite(c.gain_margin)
          ? fmt::format("gain margin {:.3g} ({:.1f} dB) at {:.4g} Hz", c.gain_margin,
                        to_db(c.gain_margin), c.f_gain_margin)
          : std::string("gain margin infinite (arg L never reaches -180 deg up to Nyquist)");
  const std::string pm =
      std::isfinite(c.phase_margin_deg)
          ? fmt::format("phase margin {:.1f} deg at {:.4g} Hz", c.phase_margin_deg,
                        c.f_phase_margin)
          : std::string("phase margin infinite (|L| never crosses 1 up to Nyquist)");
  lines.push_back(fmt::format("feedback checks: {}, {}", gm, pm));
  for (const std::string& warning : c.warnings) lines.push_back("feedback warning: " + warning);
  return lines;
}

}  // namespace ffrig
