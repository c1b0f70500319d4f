// The data Fig. 4-6 show (figure_data.hpp): labels and units as figure_labels.py writes them,
// ticks, layout, the envelope thinning and the cumulative spectrum against their definitions.
#include "ffrig/study/figure_data.hpp"

#include <gtest/gtest.h>

#include "ffrig/config_file.hpp"

#include <cmath>
#include <random>

namespace ffrig::study {
namespace {

TEST(FigureLabels, UnitsFollowTheBasisOrderUnlessTheConfigNamesOne) {
  EXPECT_EQ(unit_of_order(0), "N/m");
  EXPECT_EQ(unit_of_order(2), "kg");
  EXPECT_EQ(unit_of_order(3), "kg s");
  EXPECT_EQ(unit_of_order(4), "kg s^2");
  for (int k = 0; k <= 8; ++k)
    EXPECT_EQ(zeros_at_one(difference_basis("x", k, 2.5e-4).psi.coefficients()), k) << k;
  EXPECT_EQ(zeros_at_one({1.6e7, -3.2e7, 1.6e7}), 2);
  EXPECT_EQ(zeros_at_one({1.0, 0.5}), 0);
  // The config's unit is the basis function's, carried by the loaded basis to the figures; a
  // coefficients entry without one gets the unit of its zeros at q = 1 (snap at Ts = 0.5 ms).
  const std::string config = R"(
[basis]
functions = [
  { name = "a", difference = 2, unit = "N s^2/m" },
  { name = "c", coefficients = [1.6e13, -6.4e13, 9.6e13, -6.4e13, 1.6e13] },
]
)";
  EXPECT_EQ(parse_rig_config(config, "config").basis.units(),
            (std::vector<std::string>{"N s^2/m", "kg s^2"}));
  EXPECT_EQ(Basis({difference_basis("a", 2, 1e-3), {"c", Polynomial({1.0, -1.0})}}).units(),
            (std::vector<std::string>{"kg", "N s/m"}));
}

TEST(FigureLabels, AxisLabelsAreTheReferenceRenderingsMathtext) {
  EXPECT_EQ(theta_symbol("a"), "$\\theta_\\mathrm{a}$");
  EXPECT_EQ(theta_symbol("d_5"), "$\\theta_\\mathrm{d\\_5}$");
  EXPECT_EQ(theta_symbol("µ"), "theta_µ");
  EXPECT_EQ(axis_label("$\\theta_\\mathrm{s}$", "kg s^2", -5),
            "$\\theta_\\mathrm{s}$ [10$^{-5}$ kg s$^{2}$]");
  EXPECT_EQ(axis_label("x", "kg"), "x [kg]");
  EXPECT_EQ(axis_label("x", "", 3), "x [10$^{3}$]");
  EXPECT_EQ(axis_label("x", ""), "x");
}

TEST(FigureLabels, ScalePowerAndPaddedLimits) {
  EXPECT_EQ(scale_power(21.9, 22.1), 0);
  EXPECT_EQ(scale_power(2.99e-5, 3.01e-5), -5);
  EXPECT_EQ(scale_power(0, 0), 0);
  EXPECT_EQ(scale_power(1, 2e5), 5);
  // Every value the anchor: a window around it all the same, also at 0.
  auto [lo, hi] = padded_limits({5.0, 5.0}, 5.0);
  EXPECT_LT(lo, 5.0);
  EXPECT_GT(hi, 5.0);
  std::tie(lo, hi) = padded_limits({}, 0.0);
  EXPECT_LT(lo, 0.0);
  EXPECT_GT(hi, 0.0);
  // The bulk (0.5 to 99.5 percentile by rank) and the anchor, padded by 0.6 of the span; an
  // outlier and a NaN left out.
  std::vector<double> v;
  for (int i = 0; i <= 1000; ++i) v.push_back(i);
  v.push_back(1e9);
  v.push_back(NAN);
  std::tie(lo, hi) = padded_limits(v, 500.0);
  const double first = 5,
               last = 996;  // ranks int(0.005 * 1001), ceil(0.995 * 1001) of 0..1000, 1e9
  EXPECT_DOUBLE_EQ(lo, first - 0.6 * (last - first));
  EXPECT_DOUBLE_EQ(hi, last + 0.6 * (last - first));
}

TEST(FigureAxes, TicksAreFewMultiplesOfANiceStepInsideTheLimits) {
  for (auto [lo, hi, nbins] : std::vector<std::tuple<double, double, int>>{
           {21.99985, 22.00012, 4}, {2.98, 3.02, 4}, {-117, 125, 5}, {0, 3.0, 4}, {-40, 780, 5}}) {
    const Ticks t = nice_ticks(lo, hi, nbins);
    ASSERT_GE(t.values.size(), 2u) << lo << " " << hi;
    EXPECT_LE(t.values.size(), static_cast<std::size_t>(nbins + 1));
    for (double v : t.values) {
      EXPECT_GE(v, lo - 1e-9 * std::abs(lo));
      EXPECT_LE(v, hi + 1e-9 * std::abs(hi));
      EXPECT_NEAR(v / t.step, std::round(v / t.step), 1e-6);
    }
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step)));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 2.5) < 1e-9 || std::abs(mantissa - 5) < 1e-9)
        << t.step;
    // The decimals write the step exactly, and no more of them than needed.
    const double scaled = t.step * std::pow(10.0, t.decimals);
    EXPECT_NEAR(scaled, std::round(scaled), 1e-6 * scaled);
  }
  EXPECT_EQ(nice_ticks(0, 10, 5, true).values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(0, 2, 5, true).values, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(nice_ticks(0, 2, 5, true).decimals, 0);
  EXPECT_EQ(nice_ticks(2.96, 3.04, 4).decimals, 2);
}

TEST(FigureAxes, PanelsTileTheFigureWithinItsMargins) {
  FigureLayout L;
  L.width_in = 14.5, L.height_in = 5.3, L.rows = 2, L.cols = 5, L.left = 0.95, L.top = 0.75;
  EXPECT_EQ(L.width_px(), 1450);
  EXPECT_EQ(L.height_px(), 530);
  const PanelBox a = L.panel(0, 0), b = L.panel(0, 1), e = L.panel(1, 4);
  EXPECT_DOUBLE_EQ(a.x0, 0.95 / 14.5);
  EXPECT_NEAR(e.x1, 1 - 0.15 / 14.5, 1e-12);
  EXPECT_NEAR(e.y0, 0.5 / 5.3, 1e-12);
  EXPECT_NEAR(a.y1, 1 - 0.75 / 5.3, 1e-12);
  EXPECT_NEAR(b.x0 - a.x1, 0.06 * (a.x1 - a.x0), 1e-12);
  EXPECT_NEAR(a.y0 - L.panel(1, 0).y1, 0.1 * (a.y1 - a.y0), 1e-12);
  EXPECT_NEAR(L.panel_width_px(), (a.x1 - a.x0) * 1450, 1e-9);
}

TEST(FigureThinning, TheEnvelopeKeepsEachColumnsFirstLowestHighestAndLast) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise;
  std::vector<double> x, y;
  for (int i = 0; i < 6000; ++i) x.push_back(i * 5e-4), y.push_back(noise(rng));
  y[100] = y[101];  // a tie
  const std::vector<long> col = pixel_columns(x, 270.0);
  EXPECT_EQ(col.front(), 0);
  EXPECT_EQ(col.back(), 540);
  const std::vector<std::size_t> idx = envelope(y, col);
  ASSERT_FALSE(idx.empty());
  EXPECT_LT(idx.size(), 4 * 541u + 1);
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), y.size() - 1);
  for (std::size_t i = 1; i < idx.size(); ++i) EXPECT_LT(idx[i - 1], idx[i]);
  // Per column: the kept samples' range is the whole run's, and its ends are kept.
  for (long c = 0; c <= col.back(); ++c) {
    double lo = INFINITY, hi = -INFINITY, klo = INFINITY, khi = -INFINITY;
    std::size_t first = y.size(), last = 0;
    for (std::size_t i = 0; i < y.size(); ++i)
      if (col[i] == c)
        lo = std::min(lo, y[i]), hi = std::max(hi, y[i]), first = std::min(first, i), last = i;
    if (first == y.size()) continue;
    bool has_first = false, has_last = false;
    for (std::size_t i : idx)
      if (col[i] == c) {
        klo = std::min(klo, y[i]), khi = std::max(khi, y[i]);
        has_first = has_first || i == first, has_last = has_last || i == last;
      }
    EXPECT_EQ(klo, lo) << c;
    EXPECT_EQ(khi, hi) << c;
    EXPECT_TRUE(has_first && has_last) << c;
  }
  // On a log axis the columns follow log10(x).
  const std::vector<long> lc = pixel_columns({1, 10, 100}, 100.0, 2, true);
  EXPECT_EQ(lc, (std::vector<long>{0, 100, 200}));
  EXPECT_EQ(pixel_columns({3, 3}, 100.0), (std::vector<long>{0, 0}));
}

TEST(FigureSpectrum, TheFftAgreesWithTheDftAndEndsAtTheMeanSquare) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise;
  for (std::size_t n : {6000u, 601u, 2u, 1u}) {
    std::vector<double> e(n);
    for (double& v : e) v = 4e-8 * noise(rng);
    const std::vector<double> fast = cumulative_spectrum(e), slow = cumulative_spectrum_dft(e);
    ASSERT_EQ(fast.size(), n / 2 + 1);
    ASSERT_EQ(slow.size(), n / 2 + 1);
    double ms = 0;
    for (double v : e) ms += v * v;
    ms /= static_cast<double>(n);
    EXPECT_NEAR(fast.back(), ms, 1e-12 * ms) << n;  // Parseval
    for (std::size_t k = 0; k < fast.size(); ++k) ASSERT_NEAR(fast[k], slow[k], 1e-10 * ms) << k;
  }
  const std::vector<double> f = rfft_frequencies(6000, 2.5e-4);
  EXPECT_EQ(f.size(), 3001u);
  EXPECT_DOUBLE_EQ(f.back(), 2000.0);
  EXPECT_EQ(rfft_frequencies(5, 0.1).back(), 2 * (1.0 / 0.5));
}

// A study of 2 methods, 3 realizations, 2 iterations, 2 parameters, by hand.
struct Fixture {
  StudySettings settings;
  StudySummary summary;
  std::vector<ThetaRow> rows;
  Fixture() {
    settings.methods = {Method::kMethod1, Method::kProposed};
    settings.iterations = 2;
    settings.realization_begin = 10;
    settings.realization_end = 13;
    summary.names = {"a", "s"};
    summary.theta0 = Eigen::Vector2d(22.0, 3e-5);
    for (Method m : settings.methods) {
      MethodStats ms;
      ms.method = m;
      for (int it = 0; it <= 2; ++it) {
        IterationStats s;
        s.iteration = it;
        s.mean = Eigen::Vector2d(22.0 + 0.01 * it, 3e-5 * (1 + 0.01 * it));
        s.std = it == 0 ? Eigen::Vector2d(NAN, NAN) : Eigen::Vector2d(0.001, 1e-8);
        ms.iterations.push_back(s);
      }
      summary.methods.push_back(ms);
      for (std::uint64_t l = 10; l < 13; ++l)
        for (int it = 0; it <= 2; ++it) {
          ThetaRow r;
          r.method = m;
          r.realization = l;
          r.iteration = it;
          r.theta = it == 0 ? Eigen::Vector2d(18.0, 2e-5)
                            : Eigen::Vector2d(22.0 + 0.001 * double(l), 3e-5 + 1e-9 * double(l));
          rows.push_back(r);
        }
    }
  }
};

TEST(FigureFour, EveryRealizationPerMethodAndParameterWithTheBandAndTheta0) {
  Fixture f;
  const Fig4Data d = fig4_data(f.summary, f.settings, f.rows, {"kg", "kg s^2"});
  EXPECT_EQ(d.layout.width_px(), 700);  // max(1 + 2.7 k, 7) in
  EXPECT_EQ(d.layout.height_px(), 530);
  EXPECT_EQ(d.column_titles, (std::vector<std::string>{"Method 1: z = Psi r", "proposed: z_p"}));
  EXPECT_EQ(d.x_label, "iteration [updates]");
  EXPECT_NE(d.title.find("3 realizations per method"), std::string::npos);
  EXPECT_EQ(d.powers, (std::vector<int>{0, -5}));
  EXPECT_EQ(d.y_labels[1], "$\\theta_\\mathrm{s}$ [10$^{-5}$ kg s$^{2}$]");
  ASSERT_EQ(d.panels.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r) {
    ASSERT_EQ(d.panels[r].size(), 2u);
    const double scale = std::pow(10.0, -d.powers[r]);
    const auto [lo, hi] = d.y_limits[r];
    EXPECT_LT(lo, f.summary.theta0[static_cast<Eigen::Index>(r)] * scale);
    EXPECT_GT(hi, f.summary.theta0[static_cast<Eigen::Index>(r)] * scale);
    for (const ThetaPanel& p : d.panels[r]) {
      ASSERT_EQ(p.runs.size(), 3u);
      for (std::size_t l = 0; l < 3; ++l) {
        ASSERT_EQ(p.runs[l].size(), 3u);
        EXPECT_DOUBLE_EQ(p.runs[l][2],
                         f.rows[l * 3 + 2].theta[static_cast<Eigen::Index>(r)] * scale);
      }
      EXPECT_DOUBLE_EQ(p.alpha, 0.8);  // few lines: dark
      EXPECT_DOUBLE_EQ(p.theta0, f.summary.theta0[static_cast<Eigen::Index>(r)] * scale);
      // The band: mean - std forward, mean + std back; a NaN std (m = 1, iteration 0) as 0.
      ASSERT_EQ(p.band.x, (std::vector<double>{0, 1, 2, 2, 1, 0}));
      EXPECT_DOUBLE_EQ(p.band.y[0], p.mean.y[0]);
      EXPECT_LT(p.band.y[1], p.mean.y[1]);
      EXPECT_GT(p.band.y[4], p.mean.y[1]);
      EXPECT_EQ(p.mean.x, (std::vector<double>{0, 1, 2}));
    }
  }
}

TEST(FigureFour, AMissingRowLeavesAGapNotAZero) {
  Fixture f;
  f.rows.erase(f.rows.begin() + 4);  // m1, realization 11, iteration 1
  const Fig4Data d = fig4_data(f.summary, f.settings, f.rows, {"kg", "kg s^2"});
  EXPECT_TRUE(std::isnan(d.panels[0][0].runs[1][1]));
  EXPECT_TRUE(std::isfinite(d.panels[0][0].runs[1][2]));
}

TEST(FigureFiveSix, WorstCasesThinnedPerPixelColumnWithTitlesAndLimits) {
  StudySummary s;
  s.Ts = 2.5e-4;
  s.samples = 6000;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise;
  for (Method m : {Method::kLeastSquares, Method::kOptimal}) {
    WorstCase w;
    w.method = m;
    w.realization = 154;
    w.distance = 0.0019;
    for (std::size_t k = 0; k < s.samples; ++k) {
      w.e_wc.push_back(3e-8 * noise(rng));
      w.e_mean.push_back(2e-8 * noise(rng));
      w.e_wc_reference.push_back(1e-9 * std::sin(0.01 * double(k)));
    }
    s.worst_cases.push_back(w);
  }
  const ErrorFigureData f5 = fig5_data(s);
  EXPECT_EQ(f5.layout.width_px(), 660);
  EXPECT_EQ(f5.panels[0].title, "least squares\nrealization 154, distance 0.0019");
  EXPECT_EQ(f5.x_limits, std::make_pair(0.0, 5999 * 2.5e-4));
  ASSERT_EQ(f5.panels[1].lines.size(), 2u);
  const Series& wc = f5.panels[1].lines[0];
  EXPECT_LT(wc.x.size(), 3000u);
  double peak = 0;
  for (double v : s.worst_cases[1].e_wc) peak = std::max(peak, std::abs(v) * 1e9);
  double kept = 0;
  for (double v : wc.y) kept = std::max(kept, std::abs(v));
  EXPECT_DOUBLE_EQ(kept, peak);  // in nm, the extremes kept
  EXPECT_LE(f5.y_limits.first, -peak * 0.99);
  const ErrorFigureData f6 = fig6_data(s);
  EXPECT_EQ(f6.panels[0].title, "least squares");
  EXPECT_DOUBLE_EQ(f6.x_limits.first, 1.0 / (6000 * 2.5e-4));
  EXPECT_DOUBLE_EQ(f6.x_limits.second, 2000.0);
  // The last point is mean(e^2) in nm^2, for the mean theta's line and the worst case's.
  double ms = 0;
  for (double v : s.worst_cases[0].e_wc) ms += v * v * 1e18;
  EXPECT_NEAR(f6.panels[0].lines[1].y.back(), ms / 6000, 1e-9 * ms);
}

}  // namespace
}  // namespace ffrig::study
