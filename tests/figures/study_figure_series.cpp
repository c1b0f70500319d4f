// study_figure_series DIR: the series ffrig-study's C++ figures draw for the study in DIR, as
// JSON on stdout, for test_study_figure_series.py to compare with what scripts/study_plots.py
// plots from the same files. The rows are read back and summarized again, as a merge does (it
// reproduces the run's summary exactly).
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "ffrig/study/figure_data.hpp"
#include "ffrig/study/outputs.hpp"

using namespace ffrig;
using namespace ffrig::study;
using nlohmann::json;

namespace {

json series(const Series& s) { return {{"x", s.x}, {"y", s.y}}; }

json error_figure(const ErrorFigureData& d) {
  json panels = json::array();
  for (const ErrorPanel& p : d.panels) {
    json lines = json::array();
    for (const Series& s : p.lines) lines.push_back(series(s));
    panels.push_back({{"method", p.method}, {"title", p.title}, {"lines", lines}});
  }
  return {{"width_px", d.layout.width_px()},
          {"height_px", d.layout.height_px()},
          {"panel_width_px", d.layout.panel_width_px()},
          {"title", d.title},
          {"x_label", d.x_label},
          {"y_label", d.y_label},
          {"legend", d.legend},
          {"x_limits", {d.x_limits.first, d.x_limits.second}},
          {"columns", d.columns},
          {"panels", panels}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: study_figure_series DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const StudyRecord record = read_record(dir);
  const RigConfig rig = rig_from_record(record);
  const std::vector<ThetaRow> rows = read_theta_csv(dir + "/theta.csv", rig.basis.names());
  const StudySummary summary = summarize(rig, record.settings, rows);
  const Fig4Data f4 = fig4_data(summary, record.settings, rows, rig.basis.units());
  json panels = json::array();
  for (const auto& row : f4.panels) {
    json r = json::array();
    for (const ThetaPanel& p : row)
      r.push_back({{"method", p.method},
                   {"runs", p.runs},
                   {"alpha", p.alpha},
                   {"band", series(p.band)},
                   {"mean", series(p.mean)},
                   {"theta0", p.theta0}});
    panels.push_back(r);
  }
  json y_limits = json::array();
  for (const auto& [lo, hi] : f4.y_limits) y_limits.push_back({lo, hi});
  const json out = {{"fig4",
                     {{"width_px", f4.layout.width_px()},
                      {"height_px", f4.layout.height_px()},
                      {"title", f4.title},
                      {"column_titles", f4.column_titles},
                      {"y_labels", f4.y_labels},
                      {"powers", f4.powers},
                      {"y_limits", y_limits},
                      {"x_label", f4.x_label},
                      {"panels", panels}}},
                    {"fig5", error_figure(fig5_data(summary))},
                    {"fig6", error_figure(fig6_data(summary))}};
  std::cout << out.dump() << "\n";
  return 0;
}
