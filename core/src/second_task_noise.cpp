#include "second_task_noise.hpp"

namespace ffrig::internal {

std::vector<double> time_reversed(const double* x, std::size_t n) {
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = x[n - 1 - k];
  return out;
}

std::optional<TransferFunction> output_noise_filter(const LoopModel& model,
                                                    const TheorySettings& s) {
  switch (s.noise) {
    case NoiseModel::kNone:
      return std::nullopt;
    case NoiseModel::kInverseSensitivity:
      return TransferFunction();
    case NoiseModel::kWhite:
      return TransferFunction().feedback(model.true_plant->series(model.feedback));
    case NoiseModel::kColoured:
      return TransferFunction().feedback(model.true_plant->series(model.feedback)).series(s.h);
  }
  return TransferFunction();
}

Eigen::MatrixXd second_task_noise_lags(
    std::size_t n, int lags,
    const std::function<std::vector<double>(const std::vector<double>&)>& h_of,
    const std::function<Eigen::MatrixXd(const std::vector<double>&)>& k_of) {
  // For d >= 0 q is k reversed through h; for d = -m < 0, h reversed through k.
  std::vector<double> impulse(n, 0.0);
  impulse[0] = 1.0;
  const std::vector<double> h = h_of(impulse);
  const Eigen::MatrixXd k = k_of(impulse);  // n x nt
  const Eigen::MatrixXd k_on_h_rev = k_of(time_reversed(h.data(), n));
  const Eigen::Index nt = k.cols();
  Eigen::MatrixXd q(2 * static_cast<Eigen::Index>(n) - 1, nt);
  for (Eigen::Index i = 0; i < nt; ++i) {
    const std::vector<double> qi = h_of(time_reversed(k.col(i).data(), n));  // reversed q(d >= 0)
    for (std::size_t d = 0; d < n; ++d) q(static_cast<Eigen::Index>(n - 1 + d), i) = qi[n - 1 - d];
    for (std::size_t m = 1; m < n; ++m)  // q(-m) = sum_s k(s) h(s + m)
      q(static_cast<Eigen::Index>(n - 1 - m), i) =
          k_on_h_rev(static_cast<Eigen::Index>(n - 1 - m), i);
  }
  // Lags of the instrument are delayed copies of its columns: q of lag l is q shifted by l.
  Eigen::MatrixXd ql = Eigen::MatrixXd::Zero(q.rows() + lags, nt * (lags + 1));
  for (int l = 0; l <= lags; ++l) ql.block(l, l * nt, q.rows(), nt) = q;
  return ql;
}

}  // namespace ffrig::internal
