// One axis's controller of a multi-axis loop (issue 26): row `axis` of u = Cff(theta) r + Cfb e,
//   u_a(k) = sum over the entries (a, b) of Cff_ab(theta_a) r_b(k) + sum_b Cfb_ab e_b(k),
// with theta_a the parameters of row a's entries (in the order they are listed). MimoLoop runs
// one per axis in-process; ffrig-controller --axis runs one as its process, so the rig's u is
// the engine's bit for bit. A coupling entry reads another axis's reference, known in advance;
// a coupling entry of Cfb would need another axis's e(k) at once, so the rig refuses it
// (decentralised()). All filters are built in the constructor; a sample allocates nothing.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/controller.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/mimo_stage.hpp"

namespace ffrig {

class MimoAxisController {
 public:
  /// @param reference r of every axis (the same length), copied
  /// @throws ConfigError for an axis outside the stage, mismatched references, or a Cfb entry
  ///         of row `axis` that is not strictly proper (u(k) is sent before y(k) is measured).
  MimoAxisController(const MimoLoopModel& model, std::size_t axis,
                     std::vector<std::vector<double>> reference);

  std::size_t axis() const { return axis_; }
  /// The parameters of row `axis`'s entries: theta_a's size.
  std::size_t size() const { return size_; }
  /// True if row `axis` of Cfb has only its diagonal entry (the axis closes its loop alone).
  bool decentralised() const;
  /// Row `axis`'s part of the stacked theta (its entries' segments, in order).
  Eigen::VectorXd row_theta(const Eigen::VectorXd& stacked) const;
  /// The same into `row` (allocation-free once `row` has size()).
  void row_theta_into(const Eigen::VectorXd& stacked, Eigen::VectorXd& row) const;

  /// Starts a task from rest with row `axis` of Cff(theta_a). Allocation-free.
  /// @throws LengthMismatchError for a theta_a of the wrong size; UnstableFilterError (naming
  ///         the entry and its largest root) for a rational entry whose A(theta) has a root on
  ///         or outside the unit circle: such a Cff is never applied.
  void begin_task(const Eigen::VectorXd& theta_a);
  /// u_a(k) for the current sample; call once per sample, then close() or measure().
  double control();
  /// Closes the sample with every axis's e(k) (n values) and this axis's y(k), as MimoLoop does.
  void close(const double* e, double y);
  /// Closes the sample with this axis's y(k): e_a = r_a - y (a decentralised row only).
  void measure(double y);
  /// The sample closed last (k is its index).
  const ServoSample& last() const { return last_; }
  std::size_t samples() const { return reference_[axis_].size(); }

 private:
  struct Path {  // one entry (axis, col) of Cfb or Cff
    std::size_t col;
    Filter filter;
  };
  // A rational entry B/A of row `axis`, run as the one-axis controller runs it
  // (delta_feedforward.hpp), rounded to double once.
  struct RationalPath {
    DeltaFeedforward ratio;
    std::vector<double> b, a;  // B(theta), A(theta) in q^-1 for the stability check, sized once
  };
  struct Entry {  // a Cff entry of row `axis`: its place in the stacked theta and in theta_a
    std::size_t index, offset_in_row;
  };

  void begin_rational(std::size_t i, const Basis& basis);

  std::size_t axis_;
  CffStructure cff_;
  std::vector<std::vector<double>> reference_;
  std::vector<Path> feedback_, feedforward_;
  std::vector<RationalPath> rational_;  // per entry of feedforward_ (unused for a polynomial one)
  std::vector<Entry> entries_;
  std::size_t size_ = 0;
  std::vector<Eigen::VectorXd> entry_theta_;  // one per entry of the row, sized once
  std::vector<double> coefficients_;          // scratch, sized once
  ServoSample pending_, last_;
  long k_ = 0;
};

}  // namespace ffrig
