// A recording from a MATLAB .mat file, v5 (uncompressed or compressed) or v7.3 (HDF5), through
// libmatio. Each signal is a top-level real vector (N x 1 or 1 x N) of class double or single,
// as `save rec.mat t r y e` (or `save -v7.3`) writes it.
#pragma once

#include <cstdint>
#include <string>

#include "ffrig/import/recording.hpp"

namespace ffrig::import {

struct MatOptions {
  /// At most this many elements per variable ([lcm] max_samples), checked from the variable's
  /// header before its data are read.
  std::int64_t max_rows = 10'000'000;
};

/// Reads the variables `names` names (t, e and u optional; other variables are ignored).
/// @throws ImportError naming the file, the variable and (for values) the row: not a .mat file,
/// a missing variable, one that is not a real double/single vector, too long, NaN or Inf.
Recording read_mat_recording(const std::string& path, const SignalNames& names,
                             const MatOptions& options = {});

/// True if the file starts like a .mat file ("MATLAB 5.0 MAT-file" / "MATLAB 7.3 MAT-file").
bool looks_like_mat_file(const std::string& path);

}  // namespace ffrig::import
