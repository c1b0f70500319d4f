#include "ffrig/errors.hpp"

#include <fmt/format.h>

namespace ffrig {

NonFiniteDataError::NonFiniteDataError(const std::string& signal, long sample, double value)
    : Error(fmt::format("signal '{}' holds a non-finite value ({}) at sample {}", signal, value,
                        sample)),
      signal_(signal),
      sample_(sample) {}

IllConditionedError::IllConditionedError(const std::string& what, double condition_number)
    : Error(fmt::format("{}: R_N is singular or ill-conditioned (condition number {:.3g} of the "
                        "scaled R_N); the data do not excite the basis functions",
                        what, condition_number)),
      condition_number_(condition_number) {}

UnstableFilterError::UnstableFilterError(const std::string& filter, double max_pole_magnitude)
    : Error(fmt::format("filter {} is unstable: largest pole magnitude {:.6f} >= 1", filter,
                        max_pole_magnitude)),
      max_pole_magnitude_(max_pole_magnitude) {}

}  // namespace ffrig
