// A tuned theta for a controller of one's own: the values, the names and units from the config's
// basis, and where they came from, as JSON, a C99 header (static const double arrays) or a
// MATLAB .mat file (libmatio, the library the importer reads .mat with). ffrig-export is the
// program over it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/import/export.hpp"

namespace ffrig::import {

/// theta_i with what a controller needs to apply it: u_ff(k) = sum_i theta_i (psi_i r)(k), or
/// for a rational basis (numerator_count > 0) u_ff = (B / A) r with B = sum_{i < numerator_count}
/// theta_i psi_i and A = 1 + sum_{i >= numerator_count} theta_i phi_i (psi holds the phi_i too).
struct ThetaExport {
  std::vector<std::string> names;        ///< the basis's names (theta_<name>)
  std::vector<std::string> units;        ///< [unit of theta_i], "" when the basis does not say
  std::vector<std::vector<double>> psi;  ///< psi_i's coefficients in q^-1
  Eigen::VectorXd theta;                 ///< the values
  double Ts = 0.0;                       ///< [s] the sample time psi was built for
  std::string source;                    ///< what it was read from (session folder, tuner JSON)
  std::string method;                    ///< the instrument of the update that gave it ("" unknown)
  std::string origin;  ///< which theta of the source, e.g. "final theta after task 7's update"
  std::size_t numerator_count = 0;  ///< rational: theta_b's entries (first); 0: a polynomial
};

/// B(theta) and A(theta)'s coefficients in q^-1 (a rational export; A monic). B is sum_i
/// theta_i psi_i and A = {1} for a polynomial one.
void rational_coefficients(const ThetaExport& t, std::vector<double>& b, std::vector<double>& a);

/// The unit of theta_i: psi_i = (1 - q^-1)^n / Ts^n (the n-th derivative of r [m]) makes
/// theta_i [N / (m s^-n)] = kg s^(n-2): "kg" for n = 2, "kg s^2" for n = 4. "" for any other psi
/// (a custom FIR polynomial has no unit the config states).
std::string theta_unit(const BasisFunction& f, double Ts);

/// The export's basis part (names, units, psi, Ts) from the config's basis.
ThetaExport theta_export_for(const Basis& basis, double Ts);

/// {"names", "units", "theta", "theta_hex", "psi", "Ts", "source", "method", "origin"}; a rational
/// export adds "numerator_count", "numerator" (B's coefficients) and "denominator" (A's).
std::string theta_json(const ThetaExport& t);
/// A C99 header: a guard, `static const double NAME[NAME_COUNT]` with each value's name and unit
/// in a comment, NAME_Ts, NAME_names and NAME_units. Values in the shortest decimal form that
/// reads back as the same double. A rational export adds NAME_NUMERATOR_COUNT and the filter's
/// coefficients NAME_b[NAME_B_LENGTH], NAME_a[NAME_A_LENGTH] (a[0] = 1), so that
/// u_ff(k) = sum_i b[i] r(k - i) - sum_{i >= 1} a[i] u_ff(k - i).
/// @throws ImportError if `name` is not a C identifier.
std::string theta_c_header(const ThetaExport& t, const std::string& name);
/// A .mat file: theta (n x 1), Ts, names and units (n x 1 cell arrays of char), source, method,
/// origin (char) and theta_<name> scalars for the names that are MATLAB identifiers; a rational
/// export adds numerator_count, numerator and denominator (B's and A's coefficients, n x 1).
/// @throws ImportError naming the file.
void write_theta_mat(const std::string& path, const ThetaExport& t, MatVersion version);

}  // namespace ffrig::import
