// What a user can do when the basis cannot hold the stage (basis_advice.hpp).
#include "ffrig/basis_advice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ffrig {

namespace {

constexpr std::size_t kSegment = 512;
constexpr double kCoherent = 0.5;

// The functions' order of derivative, as the length of psi_i tells it (a difference of order n
// has n + 1 taps; a FIR of the user's own is ranked the same way).
std::vector<std::size_t> by_length(const Basis& basis) {
  std::vector<std::size_t> order(basis.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return basis[a].psi.size() < basis[b].psi.size();
  });
  return order;
}

}  // namespace

double basis_sample_time(const Basis& basis) {
  for (const BasisFunction& f : basis.functions()) {
    const std::vector<double>& c = f.psi.coefficients();
    const int n = static_cast<int>(c.size()) - 1;
    if (n < 1 || !(c[0] > 0.0) || !std::isfinite(c[0])) continue;
    const double ts = std::pow(c[0], -1.0 / n);
    const std::vector<double> d = difference_basis(f.name, n, ts).psi.coefficients();
    bool same = d.size() == c.size();
    for (std::size_t i = 0; same && i < c.size(); ++i)
      same = std::abs(d[i] - c[i]) <= 1e-9 * std::abs(c[i]);
    if (same) return ts;
  }
  return 0.0;
}

ResidualPeak residual_peak(const std::vector<double>& w, const std::vector<double>& r,
                           double sample_time) {
  ResidualPeak peak;
  const std::size_t n = std::min(w.size(), r.size());
  const std::size_t len = std::min(kSegment, n);
  if (len < 8) return peak;
  const std::size_t bins = len / 2 + 1;
  const double pi = std::acos(-1.0);
  std::vector<double> window(len), c(len), s(len), x(len), y(len);
  std::vector<double> sww(bins, 0.0), srr(bins, 0.0), swr_re(bins, 0.0), swr_im(bins, 0.0);
  for (std::size_t t = 0; t < len; ++t) {
    const double a = 2.0 * pi * static_cast<double>(t) / static_cast<double>(len);
    window[t] = 0.5 - 0.5 * std::cos(a);
    c[t] = std::cos(a);
    s[t] = std::sin(a);
  }
  // r is a position: each segment less its least-squares line, so that a ramp's leakage does not
  // swamp the bins (the transfer estimate is not changed where r has content of its own).
  const double tm = 0.5 * static_cast<double>(len - 1);
  double stt = 0.0;
  for (std::size_t t = 0; t < len; ++t) stt += (static_cast<double>(t) - tm) * (t - tm);
  for (std::size_t start = 0; start + len <= n; start += len / 2) {
    double mean = 0.0, slope = 0.0;
    for (std::size_t t = 0; t < len; ++t) mean += r[start + t];
    mean /= static_cast<double>(len);
    for (std::size_t t = 0; t < len; ++t) slope += (static_cast<double>(t) - tm) * r[start + t];
    slope /= stt;
    for (std::size_t t = 0; t < len; ++t) {
      x[t] = window[t] * w[start + t];
      y[t] = window[t] * (r[start + t] - mean - slope * (static_cast<double>(t) - tm));
    }
    for (std::size_t k = 1; k < bins; ++k) {
      double xr = 0.0, xi = 0.0, yr = 0.0, yi = 0.0;
      std::size_t phase = 0;  // k t mod len: the table's index of the twiddle
      for (std::size_t t = 0; t < len; ++t) {
        xr += x[t] * c[phase], xi -= x[t] * s[phase];
        yr += y[t] * c[phase], yi -= y[t] * s[phase];
        phase += k;
        if (phase >= len) phase -= len;
      }
      sww[k] += xr * xr + xi * xi;
      srr[k] += yr * yr + yi * yi;
      swr_re[k] += xr * yr + xi * yi;  // X conj(Y)
      swr_im[k] += xi * yr - xr * yi;
    }
  }
  // Among the bins where r explains most of the residual (coherence above kCoherent), the one
  // with the largest gain |S_wr| / S_rr from r to the residual: a mode of the stage that the
  // basis misses shows there, whatever the reference's own spectrum.
  double best = 0.0;
  std::size_t at = 0;
  for (std::size_t k = 1; k < bins; ++k) {
    const double cross2 = swr_re[k] * swr_re[k] + swr_im[k] * swr_im[k];
    if (!(sww[k] > 0.0 && srr[k] > 0.0) || !(cross2 > kCoherent * sww[k] * srr[k])) continue;
    const double gain = std::sqrt(cross2) / srr[k];
    if (gain > best) best = gain, at = k, peak.coherence = cross2 / (sww[k] * srr[k]);
  }
  if (at == 0) return peak;
  peak.found = true;
  const double cycles = static_cast<double>(at) / static_cast<double>(len);
  peak.frequency = sample_time > 0.0 ? cycles / sample_time : cycles;
  return peak;
}

std::string residual_advice(const ResidualPeak& peak, double sample_time) {
  const std::string what =
      "an anti-resonance there (a load coupled to the driven mass, measured at the driven mass) "
      "is a pair of poles of P^-1 that no polynomial holds; a resonance there measured behind the "
      "mass needs the basis functions of the next differences";
  if (!peak.found)
    return "no frequency where r explains the residual (a delay or a wrong [noise] model "
           "spreads it): if the stage is flexible, it may need a rational basis ([basis] "
           "denominator)";
  const std::string where = sample_time > 0.0
                                ? fmt::format("{:.3g} Hz", peak.frequency)
                                : fmt::format("{:.3g} cycles per sample", peak.frequency);
  return fmt::format(
      "the residual is correlated with r near {} (the largest gain from r to the residual where "
      "r explains it, coherence {:.2f}): the stage may need a rational basis ([basis] "
      "denominator): {}",
      where, peak.coherence, what);
}

void advise_on_model_set_warnings(const std::vector<double>& w, const std::vector<double>& r,
                                  const Basis& basis, std::size_t from,
                                  std::vector<std::string>& warnings) {
  std::string advice;
  for (std::size_t i = from; i < warnings.size(); ++i) {
    if (warnings[i].find("model set: residual correlated with") == std::string::npos) continue;
    if (advice.empty()) {
      const double ts = basis_sample_time(basis);
      advice = residual_advice(residual_peak(w, r, ts), ts);
    }
    warnings[i] += "; " + advice;
  }
}

std::string unstable_loop_filter_advice(const Basis& basis, const Eigen::VectorXd& theta,
                                        double pole) {
  const std::string cannot = fmt::format(
      "with a pole at |z| = {:.4g} the estimators' filters diverge: no update from a task run "
      "with this theta (ls, m1, m2) and no bootstrap step to it (prop)",
      pole);
  if (static_cast<std::size_t>(theta.size()) != basis.size()) return cannot;
  if (basis.rational())  // the anti-resonance is the denominator's: theta is far from the stage
    return fmt::format(
        "{}. With a rational basis this theta is far from the stage's inverse: start nearer "
        "([tuning] theta_init, e.g. the stage's masses and its anti-resonance), bound the "
        "parameters ([limits] lower, upper, sign), or check that Cfb and [plant] describe the "
        "stage",
        cannot);
  if (basis.size() < 2) return cannot;
  // The lowest- and highest-order functions with a non-zero parameter.
  const std::vector<std::size_t> order = by_length(basis);
  std::size_t lo = basis.size(), hi = basis.size();
  for (std::size_t i : order)
    if (theta[static_cast<Eigen::Index>(i)] != 0.0) {
      if (lo == basis.size()) lo = i;
      hi = i;
    }
  const auto th = [&](std::size_t i) { return theta[static_cast<Eigen::Index>(i)]; };
  if (lo != basis.size() && basis[hi].psi.size() > basis[lo].psi.size() &&
      (th(hi) > 0.0) != (th(lo) > 0.0))
    return fmt::format(
        "{}. theta_{} = {:.4g} has the sign opposite to theta_{} = {:.4g}: that is how a "
        "polynomial fits the inverse of a flexible stage (an anti-resonance, e.g. a load coupled "
        "to a motor driven and measured at the motor, is a pair of poles of P^-1: "
        "1 / (1 + s^2 / w^2) ~ 1 - s^2 / w^2), and no polynomial basis holds that stage. It may "
        "need a rational basis ([basis] denominator = [{{ name = \"d1\", difference = 1 }}, "
        "{{ name = \"d2\", difference = 2 }}]); with this basis, leaving psi_{} out keeps the "
        "filter stable, at the cost of the error near the anti-resonance",
        cannot, basis[hi].name, th(hi), basis[lo].name, th(lo), basis[hi].name);
  return fmt::format(
      "{}. This theta is far from any stage the basis holds: start nearer ([tuning] theta_init), "
      "bound the parameters' signs ([limits] sign), or check that Cfb and [plant] describe the "
      "stage",
      cannot);
}

}  // namespace ffrig
