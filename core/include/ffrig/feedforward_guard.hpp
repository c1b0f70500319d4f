// The guard on a rational Cff(theta) = B(theta) / A(theta): a theta whose A(theta) has a root on
// or outside the unit circle makes the feedforward filter unstable and is never applied, neither
// by the in-process session nor by ffrig-controller (nor by the controller object itself). Nor is
// a theta whose (Cfb + Cff(theta))^-1 is unstable: every rational instrument's regressor filters
// the task's y by it, so no update could be computed from a task run with it and the session
// would stay at that theta for good.
#pragma once

#include <Eigen/Core>
#include <string>

#include "ffrig/basis.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// "" if Cff(theta) may run (always for a polynomial basis); else the refusal, naming the
/// largest root magnitude of A(theta) and what the user can do about it.
std::string unstable_feedforward(const Basis& basis, const Eigen::VectorXd& theta);

/// unstable_feedforward, then (a rational basis only) "" if the next update can be estimated
/// from a task run with Cff(theta), i.e. (Cfb + Cff(theta))^-1 = Dc A / (Nc A + Dc B) is stable;
/// else the refusal, naming its largest pole magnitude and what to do. A polynomial basis gets
/// "" whatever theta (its results do not depend on the rational code).
std::string refused_feedforward(const Basis& basis, const TransferFunction& feedback,
                                const Eigen::VectorXd& theta);

}  // namespace ffrig
