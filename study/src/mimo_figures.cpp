#include "ffrig/study/mimo_figures.hpp"

#include <cstdio>
#include <exception>

#include "ffrig/study/figure_data.hpp"
#include "ffrig/study/figures.hpp"

namespace ffrig::study {

std::vector<std::string> draw_mimo_figures(const std::string& dir, const MimoStudySetup& setup,
                                           const StudySettings& settings,
                                           const std::vector<ThetaRow>& rows,
                                           const MimoStudySummary& summary) {
  std::vector<std::string> failed;
  auto draw = [&](const std::string& file, auto&& how) {
    const std::string path = dir + "/" + file;
    std::remove(path.c_str());  // a failure leaves none behind to pass for this run's
    try {
      how(path);
    } catch (const std::exception& e) {
      failed.push_back(file + ": " + e.what());
    }
  };
  draw(kFigureFiles[0], [&](const std::string& path) {
    draw_fig4(path, fig4_data(summary.summary, settings, rows, setup.units()));
  });
  for (std::size_t a = 0; a < summary.axis_names.size(); ++a) {
    const StudySummary view = summary.axis_view(a);
    const std::string& name = summary.axis_names[a];
    draw("fig5_worst_case_error_" + name + ".png", [&](const std::string& path) {
      ErrorFigureData f = fig5_data(view);
      f.title += ", axis " + name;
      draw_error_figure(path, f, false);
    });
    draw("fig6_cumulative_spectrum_" + name + ".png", [&](const std::string& path) {
      ErrorFigureData f = fig6_data(view);
      f.title += ", axis " + name;
      draw_error_figure(path, f, true);
    });
  }
  return failed;
}

}  // namespace ffrig::study
