// The results run_study returns, shared by the one-axis and the multi-axis study.
#pragma once

#include <string>
#include <vector>

#include "bindings.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::python {

/// The rows as arrays: theta and data_std (methods x realizations x (iterations + 1) x
/// n_theta), tasks, updates, failed, converged_after; with methods, names, realizations.
py::dict study_rows_dict(const std::vector<study::ThetaRow>& rows, const study::StudySettings& s,
                         const std::vector<std::string>& names_of_theta);

/// run_study on a multi-axis config: the rows as study_rows_dict, "axes", and "summary" with
/// the structure of the multi-axis summary.json; with dir non-empty, also its data files there.
py::dict mimo_study_dict(const RigConfig& rig, const study::StudyRecord& record,
                         const std::string& dir);

}  // namespace ffrig::python
