#include "ffrig/study/figures.hpp"

#include <fmt/format.h>
#include <plplot.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace ffrig::study {

const char* const kFigureFiles[3] = {"fig4_theta.png", "fig5_worst_case_error.png",
                                     "fig6_cumulative_spectrum.png"};

namespace {

// The end of the mathtext atom starting at i: "{...}" (to its matching brace), "\cmd{...}",
// "\cmd" or one character.
std::size_t atom_end(const std::string& s, std::size_t i) {
  if (i >= s.size()) return i;
  if (s[i] == '{') {
    int depth = 0;
    for (std::size_t k = i; k < s.size(); ++k) {
      depth += s[k] == '{' ? 1 : s[k] == '}' ? -1 : 0;
      if (depth == 0) return k + 1;
    }
    return s.size();
  }
  if (s[i] == '\\') {
    std::size_t k = i + 1;
    if (k < s.size() && !std::isalpha(static_cast<unsigned char>(s[k]))) return k + 1;  // "\_"
    while (k < s.size() && std::isalpha(static_cast<unsigned char>(s[k]))) ++k;
    return k < s.size() && s[k] == '{' ? atom_end(s, k) : k;
  }
  return i + 1;
}

// The mathtext between $...$, as PLplot text.
std::string math_text(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t end = atom_end(s, i);
    const std::string atom = s.substr(i, end - i);
    if (atom == "_" || atom == "^") {
      const std::size_t arg_end = atom_end(s, end);
      const std::string inner = math_text(s.substr(end, arg_end - end));
      o += atom == "_" ? "#d" + inner + "#u" : "#u" + inner + "#d";
      i = arg_end;
      continue;
    }
    if (atom == "\\theta") {
      o += "θ";
    } else if (atom == "\\_") {
      o += "_";
    } else if (atom.front() == '{') {
      o += math_text(atom.substr(1, atom.size() - 2));
    } else if (atom.front() == '\\' && atom.find('{') != std::string::npos) {  // \mathrm{...}
      o += math_text(atom.substr(atom.find('{')));
    } else if (atom == "#") {
      o += "##";
    } else {
      o += atom;
    }
    i = end;
  }
  return o;
}

}  // namespace

std::string plplot_text(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size();) {
    if (s[i] == '$') {
      std::size_t end = s.find('$', i + 1);
      if (end == std::string::npos) end = s.size();
      o += math_text(s.substr(i + 1, end - i - 1));
      i = end + 1;
      continue;
    }
    o += s[i] == '#' ? std::string("##") : std::string(1, s[i]);
    ++i;
  }
  return o;
}

void write_png(const std::string& path, int width, int height, const unsigned char* rgba);

namespace {

// ---- PLplot ------------------------------------------------------------------------------------

struct Rgb {
  int r, g, b;
};
// matplotlib's tab10 blue and red, as the reference rendering draws Fig. 5 and 6's lines.
constexpr Rgb kBlue{31, 119, 180}, kRed{214, 39, 40}, kBlack{0, 0, 0};

// "#rrggbb" (the instrument table's colours) as RGB; anything else is black.
Rgb hex_colour(const std::string& hex) {
  unsigned r = 0, g = 0, b = 0;
  if (hex.size() != 7 || hex[0] != '#' ||
      std::sscanf(hex.c_str() + 1, "%2x%2x%2x", &r, &g, &b) != 3)
    return kBlack;
  return {static_cast<int>(r), static_cast<int>(g), static_cast<int>(b)};
}

// PLplot ends the process on an error of its own (plexit, after this handler): the study says
// so, with the exit code of a plotting failure.
int plplot_exit(const char* message) {
  std::fprintf(stderr, "ffrig-study: plotting failed (PLplot: %s); the figures are not complete\n",
               message);
  return 3;
}

constexpr double kPtPerInch = 72.0;
constexpr double kMmPerInch = 25.4;
// PLplot's character height is that of a capital letter, matplotlib's font size the em: text
// of matplotlib's size comes out at this many times PLplot's height for the same number.
constexpr double kFontScale = 1.2;

// Text of matplotlib's size pt from here on.
void font(double pt) { plschr(pt * kFontScale / kPtPerInch * kMmPerInch, 1.0); }
// Major tick length in points (matplotlib's 3.5).
void tick_length(double pt) { plsmaj(pt / kPtPerInch * kMmPerInch, 1.0); }

// One figure: PLplot's memcairo device draws into an RGBA buffer, which write_png encodes.
// PLplot's own errors end the process (plexit), so the device is checked before plinit.
class Canvas {
 public:
  Canvas(int width, int height, int dpi) : w_(width), h_(height), dpi_(dpi) {
    std::vector<const char*> menu_buf(128), name_buf(128);
    const char** menu = menu_buf.data();
    const char** names = name_buf.data();
    int n = static_cast<int>(name_buf.size());
    plgDevs(&menu, &names, &n);
    bool found = false;
    for (int i = 0; i < n; ++i) found = found || std::strcmp(names[i], "memcairo") == 0;
    if (!found)
      throw FigureError(
          "PLplot has no memcairo device (Debian: plplot-driver-cairo; PLPLOT_DRV_DIR?)");
    plsexit(plplot_exit);
    pixels_.assign(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_) * 4, 255);
    plsdev("memcairo");
    plsmema(w_, h_, pixels_.data());
    plspage(dpi_, dpi_, w_, h_, 0, 0);
    plinit();
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
    pladv(0);
    open_ = true;
  }
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas() {
    if (open_) plend1();
  }

  // Ends the page (memcairo copies it into pixels_) and writes the PNG.
  void save(const std::string& path) {
    plend1();
    open_ = false;
    write_png(path, w_, h_, pixels_.data());
  }

  // Line width in points.
  void width(double pt) { plwidth(pt * dpi_ / kPtPerInch); }
  void colour(Rgb c, double alpha = 1.0) {
    plscol0a(15, c.r, c.g, c.b, alpha);
    plcol0(15);
  }
  // A panel in fractions of the figure, with its data window (an empty or infinite one would
  // stall PLplot's tick loops: such data get a unit window instead).
  void panel(const PanelBox& p, double x0, double x1, double y0, double y1) {
    plvpor(p.x0, p.x1, p.y0, p.y1);
    if (!(x1 > x0) || !std::isfinite(x0) || !std::isfinite(x1)) x0 = 0, x1 = 1;
    if (!(y1 > y0) || !std::isfinite(y0) || !std::isfinite(y1)) y0 = 0, y1 = 1;
    plwind(x0, x1, y0, y1);
  }
  void line(const std::vector<double>& x, const std::vector<double>& y) {
    if (x.size() >= 2) plline(static_cast<PLINT>(x.size()), x.data(), y.data());
  }
  // A line broken where y is not finite (a failed or missing iteration).
  void broken_line(const std::vector<double>& x, const std::vector<double>& y) {
    std::size_t a = 0;
    while (a < y.size()) {
      while (a < y.size() && !std::isfinite(y[a])) ++a;
      std::size_t b = a;
      while (b < y.size() && std::isfinite(y[b])) ++b;
      if (b - a >= 2) plline(static_cast<PLINT>(b - a), x.data() + a, y.data() + a);
      a = b;
    }
  }
  // Text in the figure, (x, y) in its fractions; just 0 left, 0.5 centred, 1 right.
  void figure_text(double x, double y, double just, const std::string& text) {
    plvpor(0, 1, 0, 1);
    plwind(0, 1, 0, 1);
    plptex(x, y, 1, 0, just, plplot_text(text).c_str());
  }
  double line_height(double pt) const { return 1.2 * pt / kPtPerInch / (h_ / double(dpi_)); }

 private:
  int w_, h_, dpi_;
  std::vector<unsigned char> pixels_;
  bool open_ = false;
};

std::string tick_label(double v, int decimals) {
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos) s = fmt::format("{:.{}f}", 0.0, decimals);
  return s;
}

// Frame, ticks outward at the given values, labels where asked (sharex/sharey: the outer
// panels only), in the current window.
void axes(const Ticks& x, bool x_labels, const Ticks& y, bool y_labels, double x0, double x1,
          double y0, double y1, double pt) {
  tick_length(3.5);
  plsmin(0, 0);
  plbox("bit", x.step, 0, "bit", y.step, 0);  // ticks bottom and left, as matplotlib's
  plbox("c", 0, 0, "c", 0, 0);
  font(pt);
  if (x_labels)
    for (double v : x.values)
      plmtex("b", 1.5, (v - x0) / (x1 - x0), 0.5, tick_label(v, x.decimals).c_str());
  if (y_labels)
    for (double v : y.values)
      plmtex("lv", 0.7, (v - y0) / (y1 - y0), 1.0, tick_label(v, y.decimals).c_str());
}

void suptitle(Canvas& c, const FigureLayout& L, const std::string& title) {
  font(9);
  const double lh = c.line_height(9);
  double y = 1 - 0.08 / L.height_in - 0.45 * lh;
  std::size_t at = 0;
  while (at <= title.size()) {
    std::size_t nl = title.find('\n', at);
    if (nl == std::string::npos) nl = title.size();
    c.figure_text(0.5, y, 0.5, title.substr(at, nl - at));
    y -= lh;
    at = nl + 1;
  }
}

// A panel title of one or two lines just above the frame.
void panel_title(const std::string& title, double pt) {
  font(pt);
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at <= title.size()) {
    std::size_t nl = title.find('\n', at);
    if (nl == std::string::npos) nl = title.size();
    lines.push_back(title.substr(at, nl - at));
    at = nl + 1;
  }
  double disp = 0.8;
  for (std::size_t i = lines.size(); i-- > 0; disp += 1.25)
    plmtex("t", disp, 0.5, 0.5, plplot_text(lines[i]).c_str());
}

struct LegendEntry {
  std::string text;
  Rgb colour;
  double alpha;
  double width_pt;  // 0: a filled box
  bool dashed;
};

// A legend box in the current panel's upper right (or left) corner.
void legend(const std::vector<LegendEntry>& entries, bool right) {
  const int n = static_cast<int>(entries.size());
  std::vector<PLINT> opt(n), text_colours(n, 1), box_colours(n), box_patterns(n, 0),
      line_colours(n), line_styles(n);
  std::vector<PLFLT> box_scales(n, 0.8), box_widths(n, 1), line_widths(n);
  std::vector<const char*> text(n);
  std::vector<std::string> texts(n);
  plscol0a(1, 0, 0, 0, 1.0);
  plscol0a(2, 255, 255, 255, 0.8);
  plscol0a(3, 204, 204, 204, 1.0);
  for (int i = 0; i < n; ++i) {
    const LegendEntry& e = entries[static_cast<std::size_t>(i)];
    plscol0a(4 + i, e.colour.r, e.colour.g, e.colour.b, e.alpha);
    opt[i] = e.width_pt > 0 ? PL_LEGEND_LINE : PL_LEGEND_COLOR_BOX;
    box_colours[i] = line_colours[i] = 4 + i;
    line_styles[i] = e.dashed ? 2 : 1;
    line_widths[i] = e.width_pt * 100 / kPtPerInch;
    texts[i] = plplot_text(e.text);
    text[i] = texts[i].c_str();
  }
  PLFLT w = 0, h = 0;
  font(6);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_TOP | PL_POSITION_INSIDE | (right ? PL_POSITION_RIGHT : PL_POSITION_LEFT),
           0.02, 0.03, 0.06, 2, 3, 1, 0, 0, n, opt.data(), 0.6, 1.0, 1.6, 0.0, text_colours.data(),
           text.data(), box_colours.data(), box_patterns.data(), box_scales.data(),
           box_widths.data(), line_colours.data(), line_styles.data(), line_widths.data(), nullptr,
           nullptr, nullptr, nullptr);
}

// The y axis label left of the longest tick label (matplotlib places it so too): its distance
// from the frame in character heights.
double y_label_distance(const Ticks& ticks) {
  std::size_t longest = 0;
  for (double v : ticks.values) longest = std::max(longest, tick_label(v, ticks.decimals).size());
  return 2.0 + 0.62 * static_cast<double>(longest);
}

void y_axis_label(const std::string& label, double pt, double disp) {
  font(pt);
  plmtex("l", disp, 0.5, 0.5, plplot_text(label).c_str());
}

void x_axis_label(const std::string& label, double pt) {
  font(pt);
  plmtex("b", 3.0, 0.5, 0.5, plplot_text(label).c_str());
}

}  // namespace

void draw_fig4(const std::string& path, const Fig4Data& d) {
  const FigureLayout& L = d.layout;
  Canvas c(L.width_px(), L.height_px(), L.dpi);
  const std::size_t n = d.panels.size();
  const double x0 = 0, x1 = d.iterations;
  std::vector<double> its(static_cast<std::size_t>(d.iterations) + 1);
  for (std::size_t i = 0; i < its.size(); ++i) its[i] = static_cast<double>(i);
  for (std::size_t r = 0; r < n; ++r) {
    const auto [y0, y1] = d.y_limits[r];
    for (std::size_t k = 0; k < d.panels[r].size(); ++k) {
      const ThetaPanel& p = d.panels[r][k];
      c.panel(L.panel(static_cast<int>(r), static_cast<int>(k)), x0, x1, y0, y1);
      // Every realization, paler the more there are, under the band and the mean.
      pllsty(1);
      c.width(0.5);
      c.colour(hex_colour(p.colour), p.alpha);
      for (const std::vector<double>& run : p.runs) c.broken_line(its, run);
      if (p.band.x.size() >= 2) {
        c.colour(kBlack, 0.3);
        plfill(static_cast<PLINT>(p.band.x.size()), p.band.x.data(), p.band.y.data());
        c.width(0.6);
        std::vector<double> bx = p.band.x, by = p.band.y;
        bx.push_back(bx.front()), by.push_back(by.front());
        c.line(bx, by);
        c.colour(kBlack);
        c.width(1.2);
        c.line(p.mean.x, p.mean.y);
      }
      c.colour(kRed);
      c.width(1.0);
      pllsty(2);
      c.line({x0, x1}, {p.theta0, p.theta0});
      pllsty(1);
      c.colour(kBlack);
      c.width(0.8);
      axes(d.x_ticks, r + 1 == n, d.y_ticks[r], k == 0, x0, x1, y0, y1, 7);
      if (r == 0) panel_title(d.column_titles[k], 9);
      if (r + 1 == n) x_axis_label(d.x_label, 8);
      if (k == 0) y_axis_label(d.y_labels[r], 8, y_label_distance(d.y_ticks[r]));
      if (r == 0 && k + 1 == d.panels[r].size())
        legend({{"mean ± std", kBlack, 0.3, 0, false},
                {"mean", kBlack, 1.0, 1.2, false},
                {"θ0", kRed, 1.0, 1.0, true}},
               true);
    }
  }
  c.colour(kBlack);
  suptitle(c, L, d.title);
  c.save(path);
}

void draw_error_figure(const std::string& path, const ErrorFigureData& d, bool spectrum) {
  const FigureLayout& L = d.layout;
  Canvas c(L.width_px(), L.height_px(), L.dpi);
  const auto [y0, y1] = d.y_limits;
  double x0 = d.x_limits.first, x1 = d.x_limits.second;
  if (spectrum) {
    x0 = x0 > 0 ? std::log10(x0) : 0.0, x1 = x1 > 0 ? std::log10(x1) : 1.0;
    if (!(x1 > x0)) x0 = 0, x1 = 1;
  }
  const Rgb colours[2] = {spectrum ? kBlue : kRed, spectrum ? kRed : kBlack};
  const double widths[2] = {spectrum ? 1.5 : 0.5, spectrum ? 1.5 : 1.0};
  for (std::size_t k = 0; k < d.panels.size(); ++k) {
    const ErrorPanel& p = d.panels[k];
    c.panel(L.panel(0, static_cast<int>(k)), x0, x1, y0, y1);
    if (spectrum) {  // major grid, decades and y ticks
      c.colour({176, 176, 176}, 0.5);
      c.width(0.8);
      plbox("g", 0, 0, "g", d.y_ticks.step, 0);
    }
    for (std::size_t i = 0; i < p.lines.size() && i < 2; ++i) {
      std::vector<double> x = p.lines[i].x;
      if (spectrum)
        for (double& v : x) v = std::log10(v);
      c.colour(colours[i]);
      c.width(widths[i]);
      c.line(x, p.lines[i].y);
    }
    c.colour(kBlack);
    c.width(0.8);
    if (spectrum) {
      tick_length(3.5);
      plbox("bilt", 0, 0, "bit", d.y_ticks.step, 0);
      plbox("c", 0, 0, "c", 0, 0);
      font(7);
      for (double e = std::ceil(x0 - 1e-9); e <= x1 + 1e-9; ++e)
        plmtex("b", 1.6, (e - x0) / (x1 - x0), 0.5,
               fmt::format("10#u{}#d", std::lround(e)).c_str());
      if (k == 0)
        for (double v : d.y_ticks.values)
          plmtex("lv", 0.7, (v - y0) / (y1 - y0), 1.0, tick_label(v, d.y_ticks.decimals).c_str());
    } else {
      axes(d.x_ticks, true, d.y_ticks, k == 0, x0, x1, y0, y1, 7);
    }
    panel_title(p.title, spectrum ? 9 : 8);
    x_axis_label(d.x_label, 8);
    if (k == 0) {
      y_axis_label(d.y_label, 8, y_label_distance(d.y_ticks));
      legend({{d.legend.at(0), colours[0], 1.0, widths[0], false},
              {d.legend.at(1), colours[1], 1.0, widths[1], false}},
             !spectrum);
    }
  }
  c.colour(kBlack);
  suptitle(c, L, d.title);
  c.save(path);
}

}  // namespace ffrig::study
