// The drawing layer (figures.hpp): PLplot's figures come out as valid PNG files of the layout's
// size with something drawn in the methods' colours, and a figure that cannot be written is an
// error naming it (never a file left to pass for it).
#include "ffrig/study/figures.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>

namespace ffrig::study {
namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
};

Image read_png(const std::string& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  Image out;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return out;
  img.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr)) return Image{};
  out.width = static_cast<int>(img.width), out.height = static_cast<int>(img.height);
  return out;
}

// Pixels near a colour (each channel within tol).
std::size_t count_near(const Image& im, int r, int g, int b, int tol) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < im.rgb.size(); i += 3)
    n += std::abs(im.rgb[i] - r) <= tol && std::abs(im.rgb[i + 1] - g) <= tol &&
         std::abs(im.rgb[i + 2] - b) <= tol;
  return n;
}

std::string temp_dir() {
  char templ[] = "/tmp/ffrig-figures-XXXXXX";
  const char* d = mkdtemp(templ);
  return d ? d : "";
}

Fig4Data small_fig4() {
  Fig4Data d;
  d.layout.width_in = 7, d.layout.height_in = 3.2, d.layout.rows = 1, d.layout.cols = 2;
  d.layout.left = 0.95, d.layout.top = 0.75;
  d.iterations = 4;
  d.x_ticks = nice_ticks(0, 4, 5, true);
  d.x_label = "iteration [updates]";
  d.title = "Fig. 4: θ per iteration\nsecond line";
  d.methods = {"m1", "prop"};
  d.column_titles = {"Method 1: z = Psi r", "proposed: z_p"};
  d.y_labels = {"$\\theta_\\mathrm{a}$ [kg]"};
  d.powers = {0};
  d.y_limits = {{21.9, 22.1}};
  d.y_ticks = {nice_ticks(21.9, 22.1, 4)};
  std::mt19937 rng(2);
  std::normal_distribution<double> noise;
  d.panels.resize(1);
  for (const std::string& m : d.methods) {
    ThetaPanel p;
    p.method = m;
    p.colour = instrument_colour(parse_method(m));
    p.alpha = 0.8;
    p.theta0 = 22.0;
    for (int l = 0; l < 20; ++l) {
      std::vector<double> run{18.0};
      for (int it = 1; it <= 4; ++it) run.push_back(22.0 + 0.03 * noise(rng));
      p.runs.push_back(run);
    }
    p.band = {{0, 1, 2, 3, 4, 4, 3, 2, 1, 0},
              {18, 21.97, 21.97, 21.97, 21.97, 22.03, 22.03, 22.03, 22.03, 18}};
    p.mean = {{0, 1, 2, 3, 4}, {18, 22, 22, 22, 22}};
    d.panels[0].push_back(p);
  }
  return d;
}

TEST(StudyFigures, Fig4IsAPngOfTheLayoutsSizeWithTheRealizationsDrawn) {
  const std::string dir = temp_dir();
  const Fig4Data d = small_fig4();
  draw_fig4(dir + "/f.png", d);
  const Image im = read_png(dir + "/f.png");
  ASSERT_EQ(im.width, 700);
  ASSERT_EQ(im.height, 320);
  const std::size_t all = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height);
  const std::size_t white = count_near(im, 255, 255, 255, 0);
  EXPECT_GT(white, all / 2);         // a white page ...
  EXPECT_LT(white, all * 97 / 100);  // ... with a figure on it
  // m1's purple and prop's blue lines (alpha 0.8 over white: within 60 of the colour).
  EXPECT_GT(count_near(im, 148, 103, 189, 60), 200u);
  EXPECT_GT(count_near(im, 31, 119, 180, 60), 200u);
  EXPECT_GT(count_near(im, 214, 39, 40, 40), 50u);  // theta0, red
  std::remove((dir + "/f.png").c_str());
  rmdir(dir.c_str());
}

StudySummary small_study() {
  StudySummary s;
  s.Ts = 1e-3;
  s.samples = 1000;
  WorstCase w;
  w.method = Method::kProposed;
  w.realization = 3;
  w.distance = 0.001;
  for (std::size_t k = 0; k < s.samples; ++k) {
    w.e_wc.push_back(5e-8 * std::sin(0.05 * double(k)));
    w.e_mean.push_back(4e-8 * std::sin(0.05 * double(k)));
    w.e_wc_reference.push_back(1e-8 * std::sin(0.01 * double(k)));
  }
  s.worst_cases = {w, w};
  s.worst_cases[1].method = Method::kOptimal;
  return s;
}

ErrorFigureData small_error_figure() { return fig5_data(small_study()); }

TEST(StudyFigures, TheErrorFiguresArePngsWithTheirLinesDrawn) {
  const std::string dir = temp_dir();
  const ErrorFigureData d = small_error_figure();
  draw_error_figure(dir + "/f5.png", d, false);
  const Image im = read_png(dir + "/f5.png");
  ASSERT_EQ(im.width, d.layout.width_px());
  ASSERT_EQ(im.height, 300);
  EXPECT_GT(count_near(im, 214, 39, 40, 90), 500u);  // e_wc in red (thin: paler)
  std::remove((dir + "/f5.png").c_str());
  rmdir(dir.c_str());
}

TEST(StudyFigures, AFigureThatCannotBeWrittenIsAnErrorNamingIt) {
  const std::string dir = temp_dir();
  // The figure's name taken by a folder that is not empty.
  const std::string taken = dir + "/fig5_worst_case_error.png";
  ASSERT_EQ(mkdir(taken.c_str(), 0755), 0);
  std::ofstream(taken + "/keep") << "x";
  try {
    draw_error_figure(taken, small_error_figure(), false);
    FAIL() << "no error";
  } catch (const FigureError& err) {
    EXPECT_NE(std::string(err.what()).find(taken), std::string::npos) << err.what();
  }
  EXPECT_THROW(draw_fig4("/nonexistent-dir/fig4_theta.png", small_fig4()), FigureError);
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", 2, 2, std::vector<unsigned char>(16).data()),
               FigureError);
  std::remove((taken + "/keep").c_str());
  rmdir(taken.c_str());
  rmdir(dir.c_str());
}

TEST(StudyFigures, MathtextBecomesPlplotEscapes) {
  EXPECT_EQ(plplot_text("$\\theta_\\mathrm{s}$ [10$^{-5}$ kg s$^{2}$]"),
            "θ#ds#u [10#u-5#d kg s#u2#d]");
  EXPECT_EQ(plplot_text("$\\theta_\\mathrm{d\\_5}$"), "θ#dd_5#u");
  EXPECT_EQ(plplot_text("cumulative power of e [nm$^2$]"), "cumulative power of e [nm#u2#d]");
  EXPECT_EQ(plplot_text("a # b"), "a ## b");
  EXPECT_EQ(plplot_text("theta_µ"), "theta_µ");
}

}  // namespace
}  // namespace ffrig::study
