// A multi-axis stage (issue 26): n coupled axes, each with its own drive (u_a) and encoder
// (y_a), tuned together. Everything here is a square n x n matrix of SISO transfer functions in
// q^-1, stored row-major (entry (a, b) at a * n + b):
//   P    the true stage, y = P u + v (the emulator's form);
//   Cfb  the feedback controller, u_fb = Cfb e (diagonal in the examples, general allowed);
//   Cff  the feedforward controller, u_ff = Cff(theta) r, whose entries are basis combinations
//        Cff_ab = sum_i psi_ab,i theta_ab,i; only the entries the user names exist (the diagonal
//        and the coupling entries wanted), the others are 0.
// theta is the stacked theta of the entries, in the order they are listed, each entry's
// parameters in its basis's order: theta = [theta_e0; theta_e1; ...].
// The model set: Cff(theta0) P = I (the stage's inverse is in the span of the entries).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// One entry of Cff: u_row gets (sum_i psi_i theta_i) r_col.
struct CffEntry {
  std::size_t row = 0;  ///< the drive (u) it feeds
  std::size_t col = 0;  ///< the reference (r) it reads
  Basis basis;
};

/// Which entries of Cff exist, and where their parameters sit in the stacked theta.
class CffStructure {
 public:
  CffStructure() = default;
  /// @throws ConfigError for no entry, an entry outside n x n, or an entry named twice. An
  ///         entry may be rational (B/A, its theta = [theta_b; theta_a]).
  CffStructure(std::size_t axes, std::vector<CffEntry> entries);
  std::size_t axes() const { return axes_; }
  const std::vector<CffEntry>& entries() const { return entries_; }
  /// n_theta: the parameters of every entry.
  std::size_t size() const { return size_; }
  /// Where entry e's parameters start in theta.
  std::size_t offset(std::size_t e) const { return offsets_[e]; }
  /// The entry at (row, col), or -1 if it does not exist.
  int find(std::size_t row, std::size_t col) const;
  /// Entry e's parameters.
  Eigen::VectorXd entry_theta(const Eigen::VectorXd& theta, std::size_t e) const;
  /// Cff(theta) as n x n FIR polynomials (row-major; an absent entry is the empty polynomial).
  /// @throws ConfigError if an entry is rational (use transfer_functions()).
  std::vector<Polynomial> polynomials(const Eigen::VectorXd& theta) const;
  /// Cff(theta) as n x n transfer functions B/A (row-major; an absent entry is 0).
  std::vector<TransferFunction> transfer_functions(const Eigen::VectorXd& theta) const;
  /// True if some entry is rational.
  bool rational() const;
  /// Every parameter's name, "<function>[<row>,<col>]" with the axes' names, in theta's order.
  std::vector<std::string> names(const std::vector<std::string>& axis_names = {}) const;
  /// True if every entry is on the diagonal.
  bool diagonal() const;

 private:
  std::size_t axes_ = 0;
  std::vector<CffEntry> entries_;
  std::vector<std::size_t> offsets_;
  std::size_t size_ = 0;
};

/// What the estimator knows of a multi-axis loop: Cfb and the structure of Cff; the true stage
/// only for `opt` and the theory (as LoopModel::true_plant).
struct MimoLoopModel {
  std::vector<TransferFunction> feedback;  ///< Cfb, n x n row-major
  CffStructure cff;
  std::optional<std::vector<TransferFunction>> true_plant;  ///< P, n x n row-major
  std::vector<std::string> axis_names;                      ///< for names and messages
  std::size_t axes() const { return cff.axes(); }
};

/// The zero transfer function (an absent entry of P or Cfb).
TransferFunction zero_transfer_function();
bool is_zero(const TransferFunction& g);
/// A diagonal matrix of transfer functions (n x n row-major) with `diagonal` on its diagonal.
std::vector<TransferFunction> diagonal_matrix(const std::vector<TransferFunction>& diagonal);

/// det(Q) of an n x n polynomial matrix (row-major) by cofactor expansion along the first row,
/// skipping empty entries (n <= 8).
Polynomial determinant(const std::vector<Polynomial>& q, std::size_t n);
/// adj(Q): adj_ij = (-1)^(i+j) det(Q without row j and column i), so Q adj(Q) = det(Q) I.
std::vector<Polynomial> adjugate(const std::vector<Polynomial>& q, std::size_t n);

/// The loop filter G = (Cfb + Cff(theta))^-1 (n x n, row-major), each entry a SISO rational
/// filter G_ca = adj(Q)_ca D_a / det(Q) with D_a the common denominator of Cfb's row a and
/// Q = D (Cfb + Cff) a polynomial matrix. For a diagonal Cfb + Cff it is the diagonal of the
/// SISO filters D_a / (N_a + D_a F_aa) (inverse_loop_filter's form); off-diagonal entries are
/// then exactly 0. For analysis and messages: det(Q)'s roots cluster next to z = 1 and its
/// rounded coefficients misplace them, so the estimator filters through M^-1 sample by sample
/// instead (core/src/mimo_loop_inverse.hpp). @throws UnstableFilterError if det(Q) has a root
/// on or outside the unit circle, ConfigError for a non-causal inverse.
std::vector<TransferFunction> mimo_inverse_loop_filter(const MimoLoopModel& model,
                                                       const Eigen::VectorXd& theta);

/// The stage for which theta0 is exactly in the model set: P = Cff(theta0)^-1 =
/// adj(F0) / det(F0); with rational entries F0 = D^-1 Q (D_a the product of row a's A(theta0)),
/// P = adj(Q) D / det(Q), exact_stage_extended's delta polynomials in q^-1 rounded to double.
/// @throws ConfigError if det(F0) has a zero leading coefficient.
std::vector<TransferFunction> exact_stage(const CffStructure& cff, const Eigen::VectorXd& theta0);

/// A multi-axis stage realised in long double, n x n row-major; an absent entry is empty.
using ExtendedStage = std::vector<std::optional<ExtendedPlant>>;

/// The exact stage of a Cff with rational entries in long double: Q, D, adj(Q) and det(Q)
/// multiplied in the delta operator from the basis functions' delta coefficients (as the one-axis
/// exact plant and the rational regressor sum them), the factors (1 - q^-1) that adj(Q) D and
/// det(Q) share exactly divided out, each entry realised in delta (delta_recursion.hpp), so that
/// the stage is in the model set to long double's rounding. One axis: exact_plant_extended's
/// A(theta0) / B(theta0). @throws ConfigError as exact_stage.
ExtendedStage exact_stage_extended(const CffStructure& cff, const Eigen::VectorXd& theta0);

}  // namespace ffrig
