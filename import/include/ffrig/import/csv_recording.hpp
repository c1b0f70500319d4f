// A recording from a CSV file with a header row of column names (libcsv: RFC 4180 quoting,
// any delimiter). Numbers are read with strtod, so a value written with enough digits (17
// significant, or the shortest round-trip form) comes back bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "ffrig/import/recording.hpp"

namespace ffrig::import {

struct CsvOptions {
  char delimiter = ',';
  /// At most this many data rows ([lcm] max_samples): a longer file is refused at the first
  /// row beyond it, before anything more is held.
  std::int64_t max_rows = 10'000'000;
};

/// Reads the columns `names` names (t, e and u optional; other columns are ignored).
/// @throws ImportError naming the file, the column and the row (and line): a missing column, a
/// row with too few or too many fields, an empty or non-numeric value, NaN or Inf, a quoting
/// error, too many rows.
Recording read_csv_recording(const std::string& path, const SignalNames& names,
                             const CsvOptions& options = {});

}  // namespace ffrig::import
