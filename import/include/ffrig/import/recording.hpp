// A recording of one task made by another tool (a lab's own real-time target: Simulink
// Real-Time, dSPACE, TwinCAT, an EtherCAT master), as read from a CSV or MATLAB .mat file:
// named signals, one value per sample, before any check of what they mean (recording_check.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig::import {

/// The input cannot be used; the message names the file, the column or variable and the row
/// (1-based data row; for CSV also the file's line), and what is wrong.
class ImportError : public Error {
 public:
  using Error::Error;
};

/// Which column (CSV) or variable (.mat) holds which signal. `t` and `e` and `u` may be absent
/// from the file (Ts then comes from --ts; e is r - y; u is 0), `r` and `y` must be there.
struct SignalNames {
  std::string t = "t";  ///< [s] time of each sample
  std::string r = "r";  ///< [m] reference r(k)
  std::string y = "y";  ///< [m] measured output y_m(k)
  std::string e = "e";  ///< [m] servo error e_m(k) = r(k) - y_m(k), if recorded
  std::string u = "u";  ///< [N] plant input, if recorded (not used by the estimators)
};

/// One signal as read: its name in the file and its values ("present" false if the file has
/// no column or variable of that name).
struct Signal {
  std::string name;
  bool present = false;
  std::vector<double> values;
};

struct Recording {
  std::string file;             ///< the file read, as given
  std::string kind = "column";  ///< "column" (CSV) or "variable" (.mat), for messages
  Signal t, r, y, e, u;
  std::vector<long> lines;         ///< CSV: the file's line of each data row; .mat: empty
  std::vector<std::string> notes;  ///< what the reader did that the user should know

  /// "FILE: column 'y', row 17 (line 18)" for data row index `index` (0-based).
  std::string where(const Signal& s, std::size_t index) const;
  /// "FILE: column 'y'".
  std::string where(const Signal& s) const;
};

}  // namespace ffrig::import
