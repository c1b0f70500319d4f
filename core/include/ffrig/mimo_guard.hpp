// The guard on a multi-axis update, axis by axis (issue 26). Each axis's controller owns the
// entries of Cff that feed its drive (row a of Cff: its diagonal entry and the coupling entries
// into u_a) and applies their new theta only if they pass the limits, as the one-axis guard
// (update_limits.hpp) does for its theta: so the in-process engine and the rig's per-axis
// controllers decide alike, and an axis whose update is refused keeps its theta while the
// others move.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/mimo_stage.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {

/// The indices into the stacked theta of the parameters of the entries that feed drive `axis`
/// (CffStructure's order).
std::vector<Eigen::Index> axis_parameters(const CffStructure& cff, std::size_t axis);

/// `limits` (of the stacked theta) restricted to the parameters `which`.
UpdateLimits select_limits(const UpdateLimits& limits, const std::vector<Eigen::Index>& which);

/// v restricted to `which`.
Eigen::VectorXd select(const Eigen::VectorXd& v, const std::vector<Eigen::Index>& which);

/// Axis `axis`'s decision on its row alone (current, proposed, row_names, std: its parameters in
/// axis_parameters' order; row_limits: select_limits of the stage's): check_update, a refused
/// floor named by its [[feedforward]] entry's own key (min_step[i] of the entry, not of the row).
/// The engine (check_mimo_update) and ffrig-controller --axis decide with it: one wording.
UpdateDecision check_axis_update(const CffStructure& cff, std::size_t axis,
                                 const UpdateLimits& row_limits, const Eigen::VectorXd& current,
                                 const Eigen::VectorXd& proposed,
                                 const std::vector<std::string>& row_names,
                                 const Eigen::VectorXd& std = Eigen::VectorXd());

/// One decision per axis: check_update on the parameters that feed its drive (an axis that no
/// entry feeds: accepted, nothing to apply). `names`: every parameter's name
/// (CffStructure::names), `std` the update's (or empty).
std::vector<UpdateDecision> check_mimo_update(const CffStructure& cff, const UpdateLimits& limits,
                                              const Eigen::VectorXd& current,
                                              const Eigen::VectorXd& proposed,
                                              const std::vector<std::string>& names,
                                              const Eigen::VectorXd& std = Eigen::VectorXd());

/// `current` with the parameters of the accepted axes taken from `proposed`; -0 made +0.
Eigen::VectorXd apply_axis_decisions(const CffStructure& cff, const Eigen::VectorXd& current,
                                     const Eigen::VectorXd& proposed,
                                     const std::vector<UpdateDecision>& decisions);

}  // namespace ffrig
