// validate_request (estimator.hpp) for a caller that knows more than the request says: the fast
// path's superposed loop writes one reference, which never changes, into both tasks of an `m2`
// update, so comparing their r sample by sample proves nothing new.
#pragma once

#include <cstddef>

#include "ffrig/estimator.hpp"

namespace ffrig {

enum class ReferenceCheck {
  kCompare,     ///< compare the two tasks' r (what validate_request does)
  kKnownEqual,  ///< the caller knows them equal (UpdateRequest::shared_r_id): every other check
};

/// validate_request with the comparison of the two tasks' references as `check` says.
void validate_request(const Instrument& instrument, const TaskData* task, const TaskData* second,
                      std::size_t n_theta, bool (*all_finite)(const double* v, std::size_t n),
                      ReferenceCheck check);

}  // namespace ffrig
