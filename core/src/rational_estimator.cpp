// The reference estimator of a rational basis (rational_estimator.hpp): the exact linear
// relation filtered by 1 / A(theta^j), solved by (4) with the paper's instruments carried over.
#include "ffrig/rational_estimator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "extended_delta.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rational_model_set.hpp"
#include "ffrig/sandwich_sums.hpp"
#include "iv_steps.hpp"

namespace ffrig {
namespace {

// x / A(theta) from rest in extended precision (A's roots are the anti-resonance's, close to
// the unit circle).
void divided_by_a(const Basis& basis, const Eigen::VectorXd& theta, const std::vector<double>& x,
                  std::vector<double>& out) {
  filter_signal_extended_into(
      TransferFunction(Polynomial({1.0}), basis.denominator_polynomial(theta)), x, out);
}

// F(theta) x = (B / A) x from rest, extended precision.
std::vector<double> cff_applied(const Basis& basis, const Eigen::VectorXd& theta,
                                const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_extended_into(basis.cff(theta), x, out);
  return out;
}

std::vector<double> delta_filtered(const TransferFunction& g, const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_delta_into(g, x, out);
  return out;
}

// Applies h from rest (the delta-operator form: its poles are those of (Cfb + Cff)^-1, next to
// z = 1).
void residual_applied(const TransferFunction& h, const std::vector<double>& x,
                      std::vector<double>& out) {
  filter_signal_delta_into(h, x, out);
}

// The squares of r = e - phi delta less its least-squares part along phi's columns, times
// N / (N - rank): the estimate of sum rho^2 free of the update's own error phi (dtheta - delta)
// (off_regressor).
double squares_off_regressor(const Eigen::MatrixXd& phi, const Eigen::VectorXd& e,
                             const Eigen::VectorXd& delta) {
  Eigen::Index rank_index = 0;
  const Eigen::VectorXd off = internal::off_regressor(phi, e - phi * delta, rank_index);
  const auto n = static_cast<double>(phi.rows());
  const auto rank = static_cast<double>(rank_index);
  return rank < n ? off.squaredNorm() * n / (n - rank) : 0.0;
}

// Throws UnstableFilterError naming `what` if A(theta) has a root on or outside the unit circle.
void require_stable_denominator(const Basis& basis, const Eigen::VectorXd& theta,
                                const std::string& what) {
  const Polynomial a = basis.denominator_polynomial(theta);
  if (!schur_cohn_stable(a))
    throw UnstableFilterError(what, TransferFunction(Polynomial({1.0}), a).max_pole_magnitude());
}

// prop's instrument at a bootstrap step theta_b = theta^j + delta. From m1's first solve (on a
// two-mass stage its spread is ~1000 times opt's) theta_b can land where (Cfb + Cff(theta_b))^-1
// or A(theta_b) is unstable, and no instrument can be formed there: 2-5 % of the example's
// updates failed so. The step is then halved towards theta^j, whose loop filter the task's
// regressor has already needed stable, until the instrument forms. The bootstrap's fixed point
// does not depend on where it starts, and a step that forms is taken as it is (its bits
// unchanged).
Eigen::MatrixXd stable_bootstrap_instrument(const LoopModel& model, const TaskData& task,
                                            const Eigen::MatrixXd& phi,
                                            const Eigen::VectorXd& theta_b) {
  constexpr int kMaxHalvings = 40;
  const auto formed = [&](const Eigen::VectorXd& at) {
    require_stable_denominator(model.basis, at, "A(theta_b) of the bootstrap's Cff = B/A");
    return rational_instrument(model, Method::kProposed, task, nullptr, phi, at);
  };
  Eigen::VectorXd at = theta_b;
  for (int halving = 0; halving < kMaxHalvings; ++halving) {
    try {
      return formed(at);
    } catch (const UnstableFilterError&) {
      at = task.theta + 0.5 * (at - task.theta);
    }
  }
  return formed(theta_b);  // not even next to theta^j: the full step's own error names the filter
}

// Psi r for both parts: the instrument m1 had before the current feedforward was kept
// (loop_dropped_instrument), and prop's bootstrap start.
Eigen::MatrixXd psi_r_instrument(const Basis& basis, const TaskData& task) {
  return rational_columns(basis, task.theta, task.r, task.r);
}

// m1: the noise-free regressor S P [psi_i, -phi_k F0] r / A^j with the loop dropped (S P -> 1)
// and the unknown F0 replaced by the task's own F^j = B^j / A^j, as the polynomial m1 drops S P
// from Psi S P r: z = [psi_i r, -phi_k F^j r] / A^j. Its earlier form Psi r for both parts also
// dropped F0 from the denominator columns only, which tilts them against the numerator ones by
// the stage's inverse (a mass times s^2 over the reference's band): on examples/two_mass its
// spread was 76-261 times opt's, the guard refused 48 % of its updates by the tenth, and its
// intervals covered 0.67 counting those; with F^j, 1.2-2.2 times opt's and none refused
// (docs/rational.md). At A^j = 1 F^j r is FIR in r, phi_k B^j r falls into the span of the psi_i r
// (column-scaled condition 1.8e-11 at the rigid body, against 2e-3 at the example's theta_init),
// and Psi r is taken instead: the better conditioned of the two.
Eigen::MatrixXd loop_dropped_instrument(const Basis& basis, const TaskData& task) {
  Eigen::MatrixXd psi_r = psi_r_instrument(basis, task);
  Eigen::MatrixXd with_cff =
      rational_columns(basis, task.theta, task.r, cff_applied(basis, task.theta, task.r));
  return internal::better_conditioned(std::move(with_cff), std::move(psi_r));
}

}  // namespace

Eigen::MatrixXd rational_columns(const Basis& basis, const Eigen::VectorXd& theta_filter,
                                 const std::vector<double>& x_b, const std::vector<double>& x_a) {
  if (x_a.size() != x_b.size())
    throw LengthMismatchError(
        fmt::format("rational_columns: x_b has {} samples, x_a {}", x_b.size(), x_a.size()));
  const auto n = static_cast<Eigen::Index>(x_b.size());
  const auto nb = static_cast<Eigen::Index>(basis.numerator_size());
  const auto na = static_cast<Eigen::Index>(basis.denominator_size());
  std::vector<double> f;
  Eigen::MatrixXd cols, out(n, nb + na);
  divided_by_a(basis, theta_filter, x_b, f);
  basis_applied_into(basis, f.data(), f.size(), cols);  // the numerator functions psi_i
  out.leftCols(nb) = cols;
  divided_by_a(basis, theta_filter, x_a, f);
  basis_applied_into(Basis(basis.denominator()), f.data(), f.size(), cols);
  out.rightCols(na) = -cols;
  return out;
}

Eigen::MatrixXd rational_regressor(const LoopModel& model, const TaskData& task) {
  using internal::DeltaPolynomial;
  using internal::product;
  inverse_loop_filter(model, task.theta);  // its checks: (Cfb + F^j)^-1 causal and stable
  // Each column is one filter on the data, in long double from the basis functions on:
  //   psi_i g y / A = psi_i Dc / (Nc A + Dc B) y,
  //   phi_k w / A = phi_k e / A + phi_k Dc B / (A (Nc A + Dc B)) y.
  // Formed as g y, then / A, then the FIR psi_i, each rounded to double, the columns carried
  // ~eps / (omega Ts)^4 of rounding (6e-7 of the snap column of the two-mass stage), and with
  // dtheta = theta0 - theta_init that alone kept one noise-free update 5e-8 from theta0. B is
  // summed from the psi_i (not taken from its double coefficients, whose B(1) ~ 1e-8 is rounding).
  const Basis& basis = model.basis;
  const std::size_t nb = basis.numerator_size();
  const std::vector<DeltaPolynomial> functions = internal::delta_functions(basis);
  const internal::DeltaFraction fraction = internal::delta_fraction(basis, functions, task.theta);
  const DeltaPolynomial &b = fraction.b, &a = fraction.a;
  const DeltaPolynomial nc = internal::delta_polynomial(model.feedback.num());
  const DeltaPolynomial dc = internal::delta_polynomial(model.feedback.den());
  const DeltaPolynomial loop = internal::sum(product(nc, a), product(dc, b));
  const DeltaPolynomial a_loop = product(a, loop), dc_b = product(dc, b);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(task.y.size()),
                      static_cast<Eigen::Index>(basis.size()));
  for (std::size_t i = 0; i < basis.size(); ++i) {
    // -(x + y) is (-x) + (-y) exactly: the denominator's terms carry the sign.
    const DeltaPolynomial minus = internal::scaled(functions[i], -1.0L);
    const std::vector<internal::DeltaTerm> terms =
        i < nb ? std::vector<internal::DeltaTerm>{{product(functions[i], dc), loop, &task.y}}
               : std::vector<internal::DeltaTerm>{{minus, a, &task.e},
                                                  {product(minus, dc_b), a_loop, &task.y}};
    internal::delta_column_into(terms, task.y.size(), out.col(static_cast<Eigen::Index>(i)).data());
  }
  return out;
}

Eigen::MatrixXd rational_instrument(const LoopModel& model, Method method, const TaskData& task,
                                    const TaskData* second, const Eigen::MatrixXd& regressor,
                                    const Eigen::VectorXd& theta_instrument) {
  const Basis& basis = model.basis;
  if (method == Method::kLeastSquares) return regressor;
  if (method == Method::kMethod2) return rational_regressor(model, *second);
  if (method == Method::kMethod1) return loop_dropped_instrument(basis, task);
  if (method == Method::kProposed) {
    const std::vector<double> gr =
        delta_filtered(inverse_loop_filter(model, theta_instrument), task.r);
    return rational_columns(basis, task.theta, gr, cff_applied(basis, theta_instrument, gr));
  }
  if (method == Method::kOptimal) {
    const TransferFunction sp = process_sensitivity(model);
    const TransferFunction s =
        TransferFunction().feedback(model.true_plant->series(model.feedback));
    return rational_columns(basis, task.theta, delta_filtered(sp, task.r),
                            delta_filtered(s, task.r));
  }
  throw ConfigError(
      fmt::format("instrument '{}' has no form for a rational basis (ls, m1, m2, "
                  "prop and opt have)",
                  method_name(method)));
}

TransferFunction rational_residual_filter(const LoopModel& model, const EstimatorConfig& config,
                                          const Eigen::VectorXd& theta_task,
                                          const Eigen::VectorXd& theta_next) {
  const Basis& basis = model.basis;
  const Polynomial& nc = model.feedback.num();
  const Polynomial& dc = model.feedback.den();
  const Polynomial den =
      nc * basis.denominator_polynomial(theta_task) + dc * basis.numerator_polynomial(theta_task);
  TransferFunction h;
  if (sensitivity_coloured(config.noise_model))
    h = TransferFunction(dc * basis.numerator_polynomial(theta_next), den)
            .series(config.noise_filter);
  else
    h = TransferFunction(
        nc * basis.denominator_polynomial(theta_next) + dc * basis.numerator_polynomial(theta_next),
        den);
  return is_identity(config.prefilter) ? h : h.series(config.prefilter);
}

RationalSolve rational_solve(const LoopModel& model, const EstimatorConfig& config,
                             const TaskData& task, const TaskData* second) {
  const Instrument& instrument = ffrig::instrument(config.method);
  const std::vector<std::string> names = model.basis.names();
  validate_request(instrument, &task, second, model.basis.size());
  if (config.instrument_lags < 0) throw ConfigError("instrument_lags must be >= 0");
  // The reference must excite every numerator function, whatever the instrument.
  require_excitation(model.basis.numerator_basis().names(),
                     column_rms(basis_applied(model.basis, task.r)), task.task);
  // Cff(theta^j) ran during the task: its A must have been stable for the data to mean anything.
  require_stable_denominator(model.basis, task.theta,
                             fmt::format("A(theta) of task {}'s Cff = B/A", task.task));

  const Eigen::MatrixXd phi = prefiltered(config.prefilter, rational_regressor(model, task));
  const Eigen::Map<const Eigen::VectorXd> e_m(task.e.data(),
                                              static_cast<Eigen::Index>(task.e.size()));
  const Eigen::VectorXd e = prefiltered(config.prefilter, e_m);

  RationalSolve out;
  out.update = internal::started_update(config, instrument, task, second);
  // The instrument of the table's row (ls: the regressor L phi, as in the polynomial case). A
  // bootstrapped one starts from Psi r (m1's instrument at A^j = 1): at theta^j its own columns
  // -phi_k F^j g r / A^j are the Gauss-Newton directions of Cff^j, which from a polynomial start
  // (A^j = 1) fall into the span of the psi_i g r (phi_k B^j is a polynomial in the differences
  // like the psi_i); the bootstrap then iterates to prop's own fixed point, which does not depend
  // on the start.
  bool first = true;
  const auto instrument_at = [&](const Eigen::VectorXd& theta) {
    const bool start = first && instrument.bootstrapped;
    first = false;
    if (start) return with_lags(psi_r_instrument(model.basis, task), config.instrument_lags);
    if (config.method != Method::kProposed)
      return with_lags(rational_instrument(model, config.method, task, second, phi, theta),
                       config.instrument_lags);
    return with_lags(stable_bootstrap_instrument(model, task, phi, theta), config.instrument_lags);
  };
  out.change = INFINITY;
  out.solution = internal::bootstrapped_solve(instrument_at, phi, e, config, instrument, names,
                                              task.theta, out.update, out.instrument, out.change);
  // Two steps of iterative refinement (iv_steps.hpp): noise-free, one update then recovers theta0
  // to the data's own accuracy instead of to cond(R_N) times the rounding of the sums.
  internal::refine_solution(out.solution, out.instrument, phi, e, 2);
  out.noise_squares = squares_off_regressor(phi, e, out.solution.delta);
  out.regressor_gram = phi.transpose() * phi;
  out.residual_filter =
      rational_residual_filter(model, config, task.theta, task.theta + out.solution.delta);
  return out;
}

std::vector<std::vector<double>> rational_sandwich_inputs(const RationalSolve& solve) {
  const Eigen::MatrixXd& z = solve.instrument;
  const auto n = static_cast<std::size_t>(z.rows());
  std::vector<std::vector<double>> x(static_cast<std::size_t>(z.cols()) + 1,
                                     std::vector<double>(n, 0.0));
  if (n > 0) x[0][0] = 1.0;
  for (Eigen::Index c = 0; c < z.cols(); ++c)
    for (std::size_t k = 0; k < n; ++k)
      x[static_cast<std::size_t>(c) + 1][k] = z(static_cast<Eigen::Index>(n - 1 - k), c);
  return x;
}

Update rational_update_from(const LoopModel& model, const EstimatorConfig& config,
                            const TaskData& task, RationalSolve&& solve,
                            const std::vector<std::vector<double>>& filtered) {
  // The sandwich with the rational residual filter h (rational_estimator.hpp).
  IvSolution& s = solve.solution;
  const auto n = static_cast<Eigen::Index>(task.samples());
  const Eigen::Index nz = solve.instrument.cols();
  Eigen::MatrixXd reversed_filtered(n, nz);
  for (Eigen::Index c = 0; c < nz; ++c)
    reversed_filtered.col(c) =
        Eigen::Map<const Eigen::VectorXd>(filtered[static_cast<std::size_t>(c) + 1].data(), n);
  double lambda2 = 0.0;
  const Eigen::MatrixXd gram = reversed_filtered.transpose() * reversed_filtered;
  const double energy = impulse_energy(filtered[0]);
  // E |phi (delta - dtheta)|^2 / lambda^2 = tr(K gram K^T phi^T phi): the share of the update's
  // own error in the IV residual. Above kOwnErrorShare of rho's energy, lambda^2 comes from the
  // residual projected off phi's columns (RationalSolve::noise_squares); below it, from the IV
  // residual as for the polynomial basis (its bits unchanged: opt, prop and m2 stay ~n / N).
  constexpr double kOwnErrorShare = 0.1;
  const double own = (s.gain * gram * s.gain.transpose() * solve.regressor_gram).trace();
  const double squares = own > kOwnErrorShare * energy
                             ? solve.noise_squares
                             : s.residual_rms * s.residual_rms * static_cast<double>(n);
  s.covariance = sandwich_from_sums(s.gain, gram, squares, energy, &lambda2);
  Update u = std::move(solve.update);
  u.lambda_hat = std::sqrt(lambda2);
  // The residual's AR colour with S H = 1 stated (robust_covariance.hpp), as a polynomial basis.
  const NoiseColour colour = analyse_rational_model_set(
      model, config, ffrig::instrument(config.method), task, s.delta, solve.instrument, u);
  if (colour.order() > 0 && !sensitivity_coloured(config.noise_model))
    s.covariance = coloured_sandwich(colour, s.gain, reversed_filtered);
  finish_update(u, task, s, ffrig::instrument(config.method), config, solve.change);
  return u;
}

Update estimate_rational_update(const LoopModel& model, const EstimatorConfig& config,
                                const TaskData& task, const TaskData* second) {
  RationalSolve solve = rational_solve(model, config, task, second);
  const std::vector<std::vector<double>> inputs = rational_sandwich_inputs(solve);
  std::vector<std::vector<double>> filtered(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i)
    residual_applied(solve.residual_filter, inputs[i], filtered[i]);
  return rational_update_from(model, config, task, std::move(solve), filtered);
}

}  // namespace ffrig
