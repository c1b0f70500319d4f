// CSV export of signals (reference and its derivatives), for plotting and for other tools.
#pragma once

#include <string>

#include "ffrig/reference.hpp"

namespace ffrig {

/// Writes "t,r,v,a,j,s" with one row per sample, full double precision.
/// @throws Error naming the file if it cannot be written.
void write_reference_csv(const std::string& path, const ReferenceSignals& signals);

}  // namespace ffrig
