// What the study's Fig. 4-6 show, computed from the study's results alone (no drawing, no I/O):
// the series, limits, ticks and texts that study/src/figures.cpp draws. The same choices as the
// reference rendering scripts/study_plots.py (and scripts/figure_labels.py for labels and units),
// so that tests/figures/test_study_figure_series.py can compare the two series by series.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/study/statistics.hpp"

namespace ffrig::study {

// ---- labels and units (figure_labels.py) ------------------------------------------------------

/// theta_<name> as mathtext, as figure_labels.theta_symbol writes it.
std::string theta_symbol(const std::string& name);
/// "what [10^power unit]" in mathtext, as figure_labels.axis_label writes it.
std::string axis_label(const std::string& what, const std::string& unit, int power = 0);
/// The power of ten the tick labels of [lo, hi] are written in (figure_labels.scale_power).
int scale_power(double lo, double hi);
/// y limits around the bulk of values and anchor (figure_labels.padded_limits).
std::pair<double, double> padded_limits(std::vector<double> values, double anchor,
                                        double rel_pad = 0.6);

// ---- axes -------------------------------------------------------------------------------------

/// Major ticks at multiples of step inside [lo, hi] (at most nbins intervals, matplotlib's
/// MaxNLocator steps 1, 2, 2.5, 5, 10 per decade; integer: 1, 2, 5, 10 and step >= 1), and the
/// decimals that write every tick exactly.
struct Ticks {
  double step = 1.0;
  int decimals = 0;
  std::vector<double> values;
};
Ticks nice_ticks(double lo, double hi, int nbins, bool integer = false);

/// A panel's place in the figure, in fractions of its width and height (y up from the bottom).
struct PanelBox {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
};
/// A grid of panels with fixed margins in inches and gaps as fractions of a panel
/// (study_plots.margins, matplotlib's subplots_adjust).
struct FigureLayout {
  double width_in = 7.0, height_in = 3.0;
  int dpi = 100;
  int rows = 1, cols = 1;
  double left = 0.8, right = 0.15, bottom = 0.5, top = 0.55, wspace = 0.06, hspace = 0.1;
  int width_px() const;
  int height_px() const;
  PanelBox panel(int row, int col) const;  ///< row 0 at the top
  double panel_width_px() const;
};

// ---- line thinning and spectra ----------------------------------------------------------------

/// per_pixel columns a pixel for the samples x on an axis width_px wide spanning x's range
/// (log: on a log axis); study_plots.pixel_columns.
std::vector<long> pixel_columns(const std::vector<double>& x, double width_px, int per_pixel = 2,
                                bool log = false);
/// Indices of the line through (x, y) reduced to the first, lowest, highest and last sample of
/// each run of equal column (nondecreasing), ascending: it covers the pixels the whole line
/// covers with a fraction of the points (study_plots.envelope).
std::vector<std::size_t> envelope(const std::vector<double>& y, const std::vector<long>& column);

/// Frequencies [Hz] of the one-sided spectrum of n samples at Ts (numpy.fft.rfftfreq).
std::vector<double> rfft_frequencies(std::size_t n, double Ts);
/// Cumulative one-sided power spectrum of e: at the last frequency it equals mean(e^2).
std::vector<double> cumulative_spectrum(const std::vector<double>& e);
/// The same by the O(n^2) DFT, the reference the FFT is tested against.
std::vector<double> cumulative_spectrum_dft(const std::vector<double>& e);

// ---- the figures ------------------------------------------------------------------------------

/// A line in data units: x, y of equal length.
struct Series {
  std::vector<double> x, y;
};

/// One panel of Fig. 4: parameter `row`, method `col`.
struct ThetaPanel {
  std::string method;                     ///< ls, m1, ...
  std::string colour;                     ///< the instrument's, "#rrggbb" (instrument_table.hpp)
  std::vector<std::vector<double>> runs;  ///< per realization, theta per iteration (scaled)
  double alpha = 0.15;                    ///< of the realization lines
  Series band;                            ///< closed polygon: mean - std forward, mean + std back
  Series mean;                            ///< mean per iteration (iterations with a mean)
  double theta0 = 0.0;                    ///< scaled
};
struct Fig4Data {
  FigureLayout layout;
  std::string title;  ///< two lines, '\n' between
  std::vector<std::string> methods;
  std::vector<std::string> column_titles;
  std::vector<std::string> y_labels;  ///< per parameter, mathtext as study_plots writes it
  std::vector<int> powers;            ///< per parameter: ticks in units of 10^power
  std::vector<std::pair<double, double>> y_limits;  ///< per parameter, scaled
  std::vector<Ticks> y_ticks;
  Ticks x_ticks;
  int iterations = 0;
  std::string x_label;
  std::vector<std::vector<ThetaPanel>> panels;  ///< [parameter][method]
};

/// One panel of Fig. 5 or 6: a method's worst case.
struct ErrorPanel {
  std::string method, title;  ///< title may have two lines
  /// One per legend entry. Fig. 5: e_wc and its reference-induced part [nm]; Fig. 6: the
  /// cumulative spectra with the mean theta and the worst-case theta [nm^2]. Thinned (envelope).
  std::vector<Series> lines;
};
struct ErrorFigureData {
  FigureLayout layout;
  std::string title, x_label, y_label;
  std::vector<std::string> legend;  ///< the panels' lines' names
  std::pair<double, double> x_limits{0, 1}, y_limits{0, 1};
  Ticks y_ticks, x_ticks;  ///< x_ticks unused on Fig. 6's log axis
  std::vector<ErrorPanel> panels;
  std::vector<long> columns;  ///< the pixel columns the lines were thinned by
};

/// The instrument's title from the table: "least squares", "Method 1: z = Psi r", ...
std::string method_title(Method m);
/// The paper's Fig. 4 from the study's rows and summary; units per parameter (Basis::units).
Fig4Data fig4_data(const StudySummary& summary, const StudySettings& settings,
                   const std::vector<ThetaRow>& rows, const std::vector<std::string>& units);
/// Fig. 5: e of the worst-case realization's task after the first update, and its reference part.
ErrorFigureData fig5_data(const StudySummary& summary);
/// Fig. 6: the cumulative power spectra of e with the mean and the worst-case theta.
ErrorFigureData fig6_data(const StudySummary& summary);

}  // namespace ffrig::study
