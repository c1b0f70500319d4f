// Fig. 4-6 of a multi-axis study (mimo_study.hpp), drawn by the one-axis study's figure code
// (figure_data.hpp, figures.hpp): PLplot keeps global state, call from one thread at a time.
#pragma once

#include <string>
#include <vector>

#include "ffrig/study/mimo_study.hpp"

namespace ffrig::study {

/// The figures per parameter and axis (figure_data.hpp, figures.hpp): fig4_theta.png (a panel
/// row per parameter, a column per method), fig5_<axis>.png and fig6_<axis>.png (the worst
/// cases' e of that axis). Returns the files it could not write, each with the reason.
std::vector<std::string> draw_mimo_figures(const std::string& dir, const MimoStudySetup& setup,
                                           const StudySettings& settings,
                                           const std::vector<ThetaRow>& rows,
                                           const MimoStudySummary& summary);

}  // namespace ffrig::study
