// A sixth instrument, registered by this test and edited nowhere else, gets its own title and
// colour in every figure: Fig. 4's column title and line colour (in the PNG's pixels), Fig. 5
// and 6's panel titles, and the file the Python figures read them from (instruments.json, the
// same object summary.json carries). A row without them gets its name and a colour of its own.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ffrig/instrument_table.hpp"
#include "ffrig/study/figures.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::study {
namespace {

Eigen::MatrixXd regressor_z(const InstrumentInputs& in) { return in.regressor; }

Instrument sixth_row(const char* name, const char* title, const char* colour) {
  Instrument row{name, "phi^j", "a test's instrument", 1, false, false, regressor_z, {}};
  row.title = title;
  row.colour = colour;
  return row;
}

// Fig. 4's data for the methods: one parameter, 20 realizations, two iterations.
Fig4Data fig4_of(const std::vector<Method>& methods) {
  StudySettings settings;
  settings.methods = methods;
  settings.iterations = 2;
  settings.realization_begin = 0;
  settings.realization_end = 20;
  StudySummary summary;
  summary.names = {"a"};
  summary.theta0 = Eigen::VectorXd::Constant(1, 22.0);
  std::vector<ThetaRow> rows;
  for (Method m : methods) {
    MethodStats ms;
    ms.method = m;
    summary.methods.push_back(ms);
    for (std::uint64_t l = 0; l < 20; ++l)
      for (int it = 0; it <= 2; ++it) {
        ThetaRow r;
        r.method = m;
        r.realization = l;
        r.iteration = it;
        r.theta = Eigen::VectorXd::Constant(1, it == 0 ? 18.0 : 22.0 + 0.01 * double(l) - 0.1 * it);
        rows.push_back(r);
      }
  }
  return fig4_data(summary, settings, rows, {"kg"});
}

std::size_t pixels_near(const std::string& path, int r, int g, int b, int tol) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) return 0;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> rgb(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, rgb.data(), 0, nullptr)) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3)
    n += std::abs(rgb[i] - r) <= tol && std::abs(rgb[i + 1] - g) <= tol &&
         std::abs(rgb[i + 2] - b) <= tol;
  return n;
}

TEST(InstrumentFigures, ASixthInstrumentHasItsOwnTitleAndColourInEveryFigure) {
  const InstrumentRegistration sixth(sixth_row("sixth", "sixth: z = phi^j", "#ff00ff"));
  ASSERT_EQ(sixth.method().row(), 5u);
  const Fig4Data d = fig4_of({Method::kProposed, sixth.method()});
  EXPECT_EQ(d.column_titles, (std::vector<std::string>{"proposed: z_p", "sixth: z = phi^j"}));
  EXPECT_EQ(d.panels[0][0].colour, "#1f77b4");
  EXPECT_EQ(d.panels[0][1].colour, "#ff00ff");

  char templ[] = "/tmp/ffrig-sixth-XXXXXX";
  const std::string dir = mkdtemp(templ);
  draw_fig4(dir + "/fig4.png", d);
  // Its lines magenta, prop's blue: the colour at the lines' alpha over the white page.
  const double a = d.panels[0][1].alpha;
  auto over_white = [a](int c) { return static_cast<int>(std::lround(a * c + (1 - a) * 255)); };
  EXPECT_GT(pixels_near(dir + "/fig4.png", over_white(255), over_white(0), over_white(255), 30),
            100u);
  EXPECT_GT(pixels_near(dir + "/fig4.png", over_white(31), over_white(119), over_white(180), 30),
            100u);

  StudySummary s;
  s.Ts = 1e-3;
  s.samples = 200;
  WorstCase w;
  w.method = sixth.method();
  w.realization = 1;
  w.distance = 0.5;
  for (std::size_t k = 0; k < s.samples; ++k) {
    w.e_wc.push_back(1e-8 * std::sin(0.1 * double(k)));
    w.e_mean.push_back(1e-8 * std::cos(0.1 * double(k)));
    w.e_wc_reference.push_back(1e-9 * std::sin(0.05 * double(k)));
  }
  s.worst_cases = {w};
  EXPECT_EQ(fig5_data(s).panels[0].title, "sixth: z = phi^j\nrealization 1, distance 0.5");
  EXPECT_EQ(fig6_data(s).panels[0].title, "sixth: z = phi^j");

  // What study_plots.py and flexibility_plots.py draw it with.
  write_instruments_json(dir + "/instruments.json", {Method::kProposed, sixth.method()});
  std::ifstream f(dir + "/instruments.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["sixth"]["title"], "sixth: z = phi^j");
  EXPECT_EQ(j["sixth"]["colour"], "#ff00ff");
  EXPECT_EQ(j["prop"]["colour"], "#1f77b4");
  std::remove((dir + "/fig4.png").c_str());
  std::remove((dir + "/instruments.json").c_str());
  rmdir(dir.c_str());
}

TEST(InstrumentFigures, ARowWithoutTitleOrColourGetsItsNameAndAColourNoProductRowHas) {
  const InstrumentRegistration plain(sixth_row("plain", nullptr, nullptr));
  EXPECT_EQ(instrument_title(plain.method()), "plain");
  const std::string colour = instrument_colour(plain.method());
  for (Method m : {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
                   Method::kOptimal})
    EXPECT_NE(colour, instrument_colour(m)) << method_name(m);
  const Fig4Data d = fig4_of({plain.method()});
  EXPECT_EQ(d.column_titles, (std::vector<std::string>{"plain"}));
  EXPECT_EQ(d.panels[0][0].colour, colour);
}

}  // namespace
}  // namespace ffrig::study
