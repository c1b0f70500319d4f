// The error of a bus that cannot be opened or read (bus.hpp, bus_url.hpp): an I/O error.
#pragma once

#include "ffrig/errors.hpp"

namespace ffrig::rig {

/// The bus cannot be opened (bad URL, no multicast route, ...).
class BusError : public IoError {
 public:
  using IoError::IoError;
};

}  // namespace ffrig::rig
