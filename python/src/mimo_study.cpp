// ffrig.run_study on a multi-axis config (issue 26): the study ffrig-study runs on it
// (mimo_study.hpp), its summary the dict of its summary.json.
#include <pybind11/stl.h>

#include "ffrig/study/mimo_study.hpp"

#include "ffrig/study/mimo_outputs.hpp"
#include "ffrig/study/mimo_study_config.hpp"
#include "study_results.hpp"

namespace ffrig::python {

py::dict mimo_study_dict(const RigConfig& rig, const study::StudyRecord& record,
                         const std::string& dir) {
  using namespace ffrig::study;
  const MimoStudySetup setup = mimo_study_setup(rig);
  std::vector<ThetaRow> rows;
  std::string summary;
  {
    py::gil_scoped_release unlocked;
    rows = run_mimo_study(setup, record.settings);
    const MimoStudySummary s = summarize_mimo(setup, record.settings, rows);
    if (!dir.empty()) write_mimo_outputs(dir, record, setup, rows, s);
    summary = mimo_summary_json(record, s);
  }
  py::dict r = study_rows_dict(rows, record.settings, setup.names());
  r["axes"] = setup.model.axis_names;
  r["summary"] = py::module_::import("json").attr("loads")(summary);
  return r;
}

}  // namespace ffrig::python
