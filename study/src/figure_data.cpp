#include "ffrig/study/figure_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <regex>
#include <unsupported/Eigen/FFT>

namespace ffrig::study {

// ---- labels and units -------------------------------------------------------------------------

std::string theta_symbol(const std::string& name) {
  const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
    return ch == '_' || (static_cast<unsigned char>(ch) < 128 && std::isalnum(ch));
  }) && name.find_first_not_of('_') != std::string::npos;
  if (!plain) return "theta_" + name;
  std::string escaped;
  for (char ch : name) escaped += ch == '_' ? std::string("\\_") : std::string(1, ch);
  return "$\\theta_\\mathrm{" + escaped + "}$";
}

std::string axis_label(const std::string& what, const std::string& unit, int power) {
  const std::string scale = power != 0 ? fmt::format("10$^{{{}}}$ ", power) : "";
  const std::string u = std::regex_replace(unit, std::regex(R"(\^(-?\d+))"), "$$^{$1}$$");
  if (scale.empty() && u.empty()) return what;
  std::string label = what + " [" + scale + u + "]";
  const auto gap = label.find(" ]");
  if (gap != std::string::npos) label.erase(gap, 1);
  return label;
}

int scale_power(double lo, double hi) {
  const double big = std::max(std::abs(lo), std::abs(hi));
  if (!std::isfinite(big) || big == 0.0) return 0;
  const int p = static_cast<int>(std::floor(std::log10(big)));
  return p >= -2 && p <= 4 ? 0 : p;
}

std::pair<double, double> padded_limits(std::vector<double> values, double anchor, double rel_pad) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  std::sort(values.begin(), values.end());
  double lo = anchor, hi = anchor;
  if (!values.empty()) {
    const double last = static_cast<double>(values.size() - 1);
    lo = values[static_cast<std::size_t>(0.005 * last)];
    hi = values[static_cast<std::size_t>(std::ceil(0.995 * last))];
  }
  lo = std::min(lo, anchor), hi = std::max(hi, anchor);
  double span = hi - lo;
  if (span <= 1e-12 * std::max(std::abs(lo), std::abs(hi)))
    span = std::max(std::abs(anchor) * 1e-6, 1e-12);
  const double pad = span * rel_pad;
  return {lo - pad, hi + pad};
}

// ---- axes -------------------------------------------------------------------------------------

Ticks nice_ticks(double lo, double hi, int nbins, bool integer) {
  Ticks t;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    t.values = {lo};
    return t;
  }
  const double raw = (hi - lo) / nbins;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  std::vector<double> steps;
  for (double d : {decade / 10, decade, decade * 10})
    for (double s : {1.0, 2.0, 2.5, 5.0}) {
      const double step = s * d;
      if (integer && (step < 1.0 || std::abs(step - std::round(step)) > 1e-9)) continue;
      steps.push_back(step);
    }
  if (integer) steps.push_back(std::max(1.0, std::ceil(raw)));
  std::sort(steps.begin(), steps.end());
  for (double step : steps) {
    if (step < raw * (1 - 1e-9)) continue;
    const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
    if (last - first < 1 && step != steps.back()) continue;  // at least two ticks if possible
    t.step = step;
    for (double k = first; k <= last; ++k) t.values.push_back(k * step);
    break;
  }
  // The decimals that write step (and so every multiple of it) exactly: 2.5e-5 needs 6.
  t.decimals = 0;
  while (t.decimals < 15) {
    const double scaled = t.step * std::pow(10.0, t.decimals);
    if (std::abs(scaled - std::round(scaled)) <= 1e-6 * scaled) break;
    ++t.decimals;
  }
  return t;
}

int FigureLayout::width_px() const { return static_cast<int>(std::lround(width_in * dpi)); }
int FigureLayout::height_px() const { return static_cast<int>(std::lround(height_in * dpi)); }

PanelBox FigureLayout::panel(int row, int col) const {
  const double l = left / width_in, r = 1 - right / width_in;
  const double b = bottom / height_in, t = 1 - top / height_in;
  const double w = (r - l) / (cols + wspace * (cols - 1));
  const double h = (t - b) / (rows + hspace * (rows - 1));
  PanelBox p;
  p.x0 = l + col * w * (1 + wspace);
  p.x1 = p.x0 + w;
  p.y1 = t - row * h * (1 + hspace);
  p.y0 = p.y1 - h;
  return p;
}

double FigureLayout::panel_width_px() const {
  const PanelBox p = panel(0, 0);
  return (p.x1 - p.x0) * width_in * dpi;
}

// ---- line thinning and spectra ----------------------------------------------------------------

std::vector<long> pixel_columns(const std::vector<double>& x, double width_px, int per_pixel,
                                bool log) {
  std::vector<double> u(x);
  if (log)
    for (double& v : u) v = std::log10(v);
  std::vector<long> col(u.size(), 0);
  if (u.empty()) return col;
  const double span = u.back() - u.front();
  if (!(span > 0)) return col;
  for (std::size_t i = 0; i < u.size(); ++i)
    col[i] = static_cast<long>((u[i] - u.front()) / span * (width_px * per_pixel));
  return col;
}

std::vector<std::size_t> envelope(const std::vector<double>& y, const std::vector<long>& column) {
  std::vector<std::size_t> idx;
  if (y.size() < 2) {
    for (std::size_t i = 0; i < y.size(); ++i) idx.push_back(i);
    return idx;
  }
  for (std::size_t first = 0; first < y.size();) {
    std::size_t last = first;
    while (last + 1 < y.size() && column[last + 1] == column[first]) ++last;
    // The run's lowest (first of equals) and highest (last of equals) sample, as a stable sort
    // by (column, y) puts them first and last.
    std::size_t lo = first, hi = first;
    for (std::size_t i = first; i <= last; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] >= y[hi]) hi = i;
    }
    std::size_t run[] = {first, lo, hi, last};
    std::sort(std::begin(run), std::end(run));
    for (std::size_t i : run)
      if (idx.empty() || idx.back() != i) idx.push_back(i);
    first = last + 1;
  }
  return idx;
}

std::vector<double> rfft_frequencies(std::size_t n, double Ts) {
  const double val = 1.0 / (static_cast<double>(n) * Ts);
  std::vector<double> f(n / 2 + 1);
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = static_cast<double>(k) * val;
  return f;
}

namespace {

// |E_k|^2 / n^2 doubled for the frequencies that stand for two (all but 0 and, n even, n/2),
// summed up: at the end, Parseval's mean(e^2).
std::vector<double> cumulate(const std::vector<std::complex<double>>& E, std::size_t n) {
  std::vector<double> p(n / 2 + 1);
  const double n2 = static_cast<double>(n) * static_cast<double>(n);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = std::norm(E[k]) / n2;
    if (k > 0 && !(n % 2 == 0 && k == n / 2)) p[k] *= 2.0;
  }
  std::partial_sum(p.begin(), p.end(), p.begin());
  return p;
}

}  // namespace

std::vector<double> cumulative_spectrum(const std::vector<double>& e) {
  if (e.size() < 2) return cumulative_spectrum_dft(e);  // Eigen's kissfft fails on 1 sample
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> E;
  fft.fwd(E, e);
  return cumulate(E, e.size());
}

std::vector<double> cumulative_spectrum_dft(const std::vector<double>& e) {
  const std::size_t n = e.size();
  std::vector<std::complex<double>> E(n / 2 + 1);
  const double pi = std::acos(-1.0);
  for (std::size_t k = 0; k < E.size(); ++k)
    for (std::size_t i = 0; i < n; ++i)
      E[k] += e[i] * std::polar(1.0, -2.0 * pi * static_cast<double>((k * i) % n) /
                                         static_cast<double>(n));
  return cumulate(E, n);
}

// ---- the figures ------------------------------------------------------------------------------

std::string method_title(Method m) { return instrument_title(m); }

namespace {

std::string g2(double v) { return fmt::format("{:.2g}", v); }

// Matplotlib's automatic limits of data: its range widened by 5% each side.
std::pair<double, double> data_limits(double lo, double hi) {
  if (!(hi > lo)) return {lo - 1.0, hi + 1.0};
  const double pad = 0.05 * (hi - lo);
  return {lo - pad, hi + pad};
}

Series thinned(const std::vector<double>& x, const std::vector<double>& y, double factor,
               const std::vector<long>& columns) {
  Series s;
  for (std::size_t i : envelope(y, columns)) {
    s.x.push_back(x[i]);
    s.y.push_back(y[i] * factor);
  }
  return s;
}

void widen(std::pair<double, double>& lim, const Series& s) {
  for (double v : s.y)
    if (std::isfinite(v)) lim.first = std::min(lim.first, v), lim.second = std::max(lim.second, v);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

Fig4Data fig4_data(const StudySummary& summary, const StudySettings& settings,
                   const std::vector<ThetaRow>& rows, const std::vector<std::string>& units) {
  Fig4Data d;
  const std::size_t n = summary.names.size();
  const std::size_t k = settings.methods.size();
  const std::size_t m = settings.realization_end - settings.realization_begin;
  FigureLayout& L = d.layout;
  L.width_in = std::max(1.0 + 2.7 * static_cast<double>(k), 7.0);
  L.height_in = 1.1 + 2.1 * static_cast<double>(n);
  L.rows = static_cast<int>(n), L.cols = static_cast<int>(k);
  L.left = 0.95, L.top = 0.75, L.hspace = 0.1;
  d.iterations = settings.iterations;
  d.x_ticks = nice_ticks(0, settings.iterations, 5, true);
  d.x_label = fmt::format("iteration [{}s]", settings.count_tasks ? "task" : "update");
  d.title = fmt::format(
      "Fig. 4: θ per iteration, {} realizations per method\n(iteration 0 = θ_init, off scale; "
      "band: mean ± std over the realizations)",
      m);
  for (Method meth : settings.methods) {
    d.methods.push_back(method_name(meth));
    d.column_titles.push_back(method_title(meth));
  }
  // theta per method, realization and iteration (rows are sorted by method, realization,
  // iteration; a realization's rows need not all be there).
  const std::size_t its = static_cast<std::size_t>(settings.iterations) + 1;
  std::vector<std::vector<std::vector<const ThetaRow*>>> by(k);
  for (std::size_t c = 0; c < k; ++c) by[c].assign(m, std::vector<const ThetaRow*>(its, nullptr));
  for (const ThetaRow& r : rows) {
    const auto c = std::find(settings.methods.begin(), settings.methods.end(), r.method) -
                   settings.methods.begin();
    if (static_cast<std::size_t>(c) >= k || r.realization < settings.realization_begin ||
        r.realization >= settings.realization_end || r.iteration < 0 ||
        static_cast<std::size_t>(r.iteration) >= its)
      continue;
    by[c][r.realization - settings.realization_begin][static_cast<std::size_t>(r.iteration)] = &r;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double alpha =
      std::min(0.8, std::max(0.15, 10.0 / static_cast<double>(std::max<std::size_t>(m, 1))));
  d.panels.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Eigen::Index pi = static_cast<Eigen::Index>(p);
    std::vector<double> late;
    for (std::size_t c = 0; c < k; ++c)
      for (std::size_t l = 0; l < m; ++l)
        for (std::size_t it = 1; it < its; ++it)
          late.push_back(by[c][l][it] ? by[c][l][it]->theta[pi] : nan);
    const double theta0 = summary.theta0[pi];
    const auto [lo, hi] = padded_limits(late, theta0);
    const int power = scale_power(lo, hi);
    const double scale = std::pow(10.0, -power);
    d.powers.push_back(power);
    d.y_limits.push_back({lo * scale, hi * scale});
    d.y_ticks.push_back(nice_ticks(lo * scale, hi * scale, 4));
    d.y_labels.push_back(axis_label(theta_symbol(summary.names[p]), units[p], power));
    for (std::size_t c = 0; c < k; ++c) {
      ThetaPanel panel;
      panel.method = d.methods[c];
      panel.colour = instrument_colour(settings.methods[c]);
      panel.alpha = alpha;
      panel.theta0 = theta0 * scale;
      for (std::size_t l = 0; l < m; ++l) {
        std::vector<double> run(its, nan);
        for (std::size_t it = 0; it < its; ++it)
          if (by[c][l][it]) run[it] = by[c][l][it]->theta[pi] * scale;
        panel.runs.push_back(std::move(run));
      }
      const auto ms =
          std::find_if(summary.methods.begin(), summary.methods.end(),
                       [&](const MethodStats& s) { return s.method == settings.methods[c]; });
      std::vector<double> it, mu, sd;
      if (ms != summary.methods.end())
        for (const IterationStats& s : ms->iterations) {
          if (s.mean.size() <= pi || !std::isfinite(s.mean[pi])) continue;
          it.push_back(s.iteration);
          mu.push_back(s.mean[pi]);
          sd.push_back(s.std.size() > pi && std::isfinite(s.std[pi]) ? s.std[pi] : 0.0);
        }
      for (std::size_t i = 0; i < it.size(); ++i) {
        panel.band.x.push_back(it[i]);
        panel.band.y.push_back((mu[i] - sd[i]) * scale);
        panel.mean.x.push_back(it[i]);
        panel.mean.y.push_back(mu[i] * scale);
      }
      for (std::size_t i = it.size(); i-- > 0;) {
        panel.band.x.push_back(it[i]);
        panel.band.y.push_back((mu[i] + sd[i]) * scale);
      }
      d.panels[p].push_back(std::move(panel));
    }
  }
  return d;
}

namespace {

// A row of one panel per worst case, with the figure's texts.
ErrorFigureData error_figure(const StudySummary& summary, double top, const char* title,
                             const char* x_label, const char* y_label,
                             std::vector<std::string> legend) {
  ErrorFigureData d;
  const std::size_t k = summary.worst_cases.size();
  d.layout.width_in = 1.0 + 2.8 * static_cast<double>(k);
  d.layout.height_in = 3.0;
  d.layout.cols = static_cast<int>(std::max<std::size_t>(k, 1));
  d.layout.top = top;
  d.title = title, d.x_label = x_label, d.y_label = y_label, d.legend = std::move(legend);
  return d;
}

void finish_limits(ErrorFigureData& d) {
  std::pair<double, double> y{kInf, -kInf};
  for (const ErrorPanel& p : d.panels)
    for (const Series& s : p.lines) widen(y, s);
  d.y_limits = std::isfinite(y.first) ? data_limits(y.first, y.second) : std::make_pair(0.0, 1.0);
  d.y_ticks = nice_ticks(d.y_limits.first, d.y_limits.second, 5);
}

}  // namespace

ErrorFigureData fig5_data(const StudySummary& summary) {
  ErrorFigureData d =
      error_figure(summary, 0.65,
                   "Fig. 5: servo error in the task after the first update, worst-case realization",
                   "t [s]", "e [nm]", {"e_wc (measured)", "reference-induced part"});
  std::vector<double> t(summary.samples);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i) * summary.Ts;
  d.columns = pixel_columns(t, d.layout.panel_width_px());
  for (const WorstCase& w : summary.worst_cases) {
    ErrorPanel p;
    p.method = method_name(w.method);
    p.title = fmt::format("{}\nrealization {}{}", method_title(w.method), w.realization,
                          std::isfinite(w.distance) ? ", distance " + g2(w.distance) : "");
    p.lines = {thinned(t, w.e_wc, 1e9, d.columns), thinned(t, w.e_wc_reference, 1e9, d.columns)};
    d.panels.push_back(std::move(p));
  }
  if (!t.empty()) d.x_limits = {t.front(), t.back()};
  d.x_ticks = nice_ticks(d.x_limits.first, d.x_limits.second, 4);
  finish_limits(d);
  return d;
}

ErrorFigureData fig6_data(const StudySummary& summary) {
  ErrorFigureData d = error_figure(
      summary, 0.55, "Fig. 6: cumulative power spectrum of e in the task after the first update",
      "f [Hz]", "cumulative power of e [nm$^2$]", {"mean θ", "worst-case θ"});
  // Frequency 0 left out: it has no place on a log axis.
  std::vector<double> f = rfft_frequencies(summary.samples, summary.Ts);
  if (!f.empty()) f.erase(f.begin());
  d.columns = pixel_columns(f, d.layout.panel_width_px(), 2, true);
  for (const WorstCase& w : summary.worst_cases) {
    ErrorPanel p;
    p.method = method_name(w.method);
    p.title = method_title(w.method);
    std::vector<double> pm = cumulative_spectrum(w.e_mean), pw = cumulative_spectrum(w.e_wc);
    if (!pm.empty()) pm.erase(pm.begin()), pw.erase(pw.begin());
    p.lines = {thinned(f, pm, 1e18, d.columns), thinned(f, pw, 1e18, d.columns)};
    d.panels.push_back(std::move(p));
  }
  if (!f.empty()) d.x_limits = {f.front(), f.back()};
  finish_limits(d);
  return d;
}

}  // namespace ffrig::study
