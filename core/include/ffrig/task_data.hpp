// The measured data of one task: what the estimators consume, whether it came from the
// in-process loop, a logged LCM file or servo samples assembled off the bus.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace ffrig {

struct TaskData {
  std::int64_t task = 0;  ///< task id
  Eigen::VectorXd theta;  ///< theta^j that Cff ran with during the task
  std::vector<double> r;  ///< [m] reference r(k)
  std::vector<double> u;  ///< [N] plant input (not used by the estimators)
  std::vector<double> y;  ///< [m] measured output y_m(k)
  std::vector<double> e;  ///< [m] measured servo error e_m(k) = r(k) - y_m(k)
  std::size_t samples() const { return r.size(); }
};

}  // namespace ffrig
