#include "ffrig/controller.hpp"

#include "ffrig/errors.hpp"
#include "ffrig/plant.hpp"

namespace ffrig {

FeedbackFeedforwardController::FeedbackFeedforwardController(const TransferFunction& feedback,
                                                             const Basis& basis,
                                                             std::vector<double> reference)
    : basis_(basis),
      reference_(std::move(reference)),
      feedback_(feedback),
      feedforward_(basis.cff(Eigen::VectorXd::Zero(basis.size()))),
      rational_feedforward_(basis.cff(Eigen::VectorXd::Zero(basis.size()))),
      rational_differences_(TransferFunction(
          Polynomial(std::vector<double>(basis.numerator_length(), 1.0)), Polynomial({1.0}))),
      differences_(basis.numerator_length(), 0.0),
      cff_(basis.numerator_length(), 0.0),
      cff_den_(basis.denominator_length(), 0.0),
      theta_(Eigen::VectorXd::Zero(basis.size())) {
  if (!feedback.strictly_proper())
    throw ConfigError("the feedback controller Cfb must be strictly proper (numerator " +
                      describe(feedback.num()) +
                      " must start with 0): u(k) is sent before y(k) is measured");
  if (reference_.empty()) throw ConfigError("the reference has no samples");
}

void FeedbackFeedforwardController::begin_task(const Eigen::VectorXd& theta) {
  if (theta.size() != theta_.size())
    throw ConfigError("theta has " + std::to_string(theta.size()) + " entries, the basis " +
                      std::to_string(theta_.size()));
  theta_ = theta;  // same size: Eigen assigns in place
  // Cff(theta) coefficient by coefficient into the existing filter (no allocation).
  if (basis_.rational()) {
    // B(theta) / A(theta) as one filter (A monic: the explicit recursion of 1/A), its state
    // carried from sample to sample through the task. A never-stable A is refused before.
    basis_.rational_into(theta_, cff_, cff_den_);
    if (!schur_cohn_stable(cff_den_.data(), cff_den_.size()))
      throw UnstableFilterError("A(theta) of Cff(theta) = B/A at the task's theta",
                                basis_.cff(theta_).max_pole_magnitude());
    // B = (1 - q^-1)^m B': B' in cff_, (1 - q^-1)^m in differences_ (both within their
    // capacity: no allocation).
    const int m = divide_out_differences(cff_);
    differences_.assign(1, 1.0);
    for (int i = 0; i < m; ++i) {
      differences_.push_back(0.0);
      for (std::size_t k = differences_.size() - 1; k > 0; --k)
        differences_[k] -= differences_[k - 1];
    }
    rational_differences_.set_fir_numerator(differences_);
    rational_feedforward_.set_coefficients(cff_, cff_den_);
  } else {
    basis_.feedforward_into(theta_, cff_);
    feedforward_.set_fir_numerator(cff_);
  }
  feedforward_.reset();
  rational_feedforward_.reset();
  rational_differences_.reset();
  feedback_.reset();
  k_ = 0;
  last_ = ServoSample{};
}

double FeedbackFeedforwardController::control() {
  const double r = task_done() ? reference_.back() : reference_[static_cast<std::size_t>(k_)];
  pending_.k = k_;
  pending_.r = r;
  pending_.u_ff =
      basis_.rational()
          ? static_cast<double>(rational_feedforward_.step_real(rational_differences_.step_real(r)))
          : feedforward_.step(r);
  pending_.u_fb = feedback_.peek();
  pending_.u = pending_.u_ff + pending_.u_fb;
  return pending_.u;
}

void FeedbackFeedforwardController::measure(double y) {
  pending_.y = y;
  pending_.e = pending_.r - y;
  feedback_.step(pending_.e);
  last_ = pending_;
  ++k_;
}

}  // namespace ffrig
