// The error of every reader in records/: a file that does not hold what its schema says.
#pragma once

#include <stdexcept>

namespace ffrig::records {

/// A file that does not hold what its schema says: what is wrong and where (file, entry, key).
struct RecordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace ffrig::records
