// The guard on a rational Cff(theta) = B(theta) / A(theta): a theta whose A(theta) has a root on
// or outside the unit circle makes the feedforward filter unstable and is never applied, neither
// by the in-process session nor by ffrig-controller (nor by the controller object itself).
#pragma once

#include <Eigen/Core>
#include <string>

#include "ffrig/basis.hpp"

namespace ffrig {

/// "" if Cff(theta) may run (always for a polynomial basis); else the refusal, naming the
/// largest root magnitude of A(theta) and what the user can do about it.
std::string unstable_feedforward(const Basis& basis, const Eigen::VectorXd& theta);

}  // namespace ffrig
