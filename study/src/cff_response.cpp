#include "ffrig/study/cff_response.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <cmath>
#include <complex>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig::study {

Eigen::VectorXd polynomial_fit(const RigConfig& rig) {
  const Basis poly = rig.basis.numerator_basis();
  const TransferFunction plant = true_plant(rig);
  const TransferFunction sp = plant.feedback(rig.feedback);  // S P = P / (1 + P Cfb)
  const std::vector<double> r = reference_signal(rig);
  // S r as one filter, not r - T r (that difference cancels to 1e-3 of r); long double: S and
  // S P have their poles next to z = 1.
  const TransferFunction s = TransferFunction().feedback(plant.series(rig.feedback));
  const std::vector<double> sr_samples = filter_signal_extended(s, r);
  const auto n = static_cast<Eigen::Index>(r.size());
  const Eigen::VectorXd sr = Eigen::Map<const Eigen::VectorXd>(sr_samples.data(), n);
  Eigen::MatrixXd x(n, static_cast<Eigen::Index>(poly.size()));
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const std::vector<double> col =
        filter_signal_extended(sp.series(TransferFunction::fir(poly[i].psi)), r);
    x.col(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::VectorXd>(col.data(), n);
  }
  // Columns scaled to unit norm: theta's entries span ten decades (kg to kg s^2).
  const Eigen::VectorXd scale = x.colwise().norm().transpose();
  if ((scale.array() <= 0.0).any())
    throw ConfigError("polynomial fit: a numerator function is not excited by the reference");
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x * scale.cwiseInverse().asDiagonal());
  if (qr.rank() < x.cols())
    throw ConfigError("polynomial fit: the numerator functions are linearly dependent on r");
  return qr.solve(sr).cwiseQuotient(scale);
}

CffResponse cff_response(const RigConfig& rig, const std::vector<NamedTheta>& thetas,
                         std::size_t points) {
  if (!rig.basis.rational())
    throw ConfigError("cff response: the basis has no denominator (nothing rational to show)");
  CffResponse out;
  out.theta_polynomial = polynomial_fit(rig);
  const TransferFunction plant = true_plant(rig);
  const TransferFunction poly = rig.basis.numerator_basis().cff(out.theta_polynomial);
  std::vector<TransferFunction> rational;
  for (const auto& [name, theta] : thetas) {
    if (static_cast<std::size_t>(theta.size()) != rig.basis.size())
      throw ConfigError(fmt::format("cff response: theta '{}' has {} entries, the basis {}", name,
                                    theta.size(), rig.basis.size()));
    out.names.push_back(name);
    rational.push_back(rig.basis.cff(theta));
  }
  out.rational.resize(rational.size());
  const double f_lo = 1.0, f_hi = 0.999 * 0.5 / rig.Ts;
  for (std::size_t k = 0; k < points; ++k) {
    const double t = points > 1 ? static_cast<double>(k) / static_cast<double>(points - 1) : 0.0;
    const double f = f_lo * std::pow(f_hi / f_lo, t);
    const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * f * rig.Ts);
    out.frequency.push_back(f);
    out.inverse_plant.push_back(1.0 / std::abs(plant.at(z)));
    out.polynomial.push_back(std::abs(poly.at(z)));
    for (std::size_t j = 0; j < rational.size(); ++j)
      out.rational[j].push_back(std::abs(rational[j].at(z)));
  }
  return out;
}

}  // namespace ffrig::study
