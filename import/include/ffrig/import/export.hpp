// A logged task's signals written out as a recording of another tool would be: CSV (t, r, y, e,
// u with the shortest round-trip decimal form of each double) or MATLAB .mat (v5 or v7.3,
// libmatio: column vectors t, r, y, e, u and theta, Ts, task). ffrig-import reads both back bit
// for bit (the round trip test).
#pragma once

#include <string>

#include "ffrig/task_data.hpp"

namespace ffrig::import {

enum class MatVersion { kV5, kV73 };

/// @throws ImportError naming the file.
void export_csv(const std::string& path, const TaskData& task, double Ts);
/// @throws ImportError naming the file (e.g. v7.3 when libmatio has no HDF5).
void export_mat(const std::string& path, const TaskData& task, double Ts, MatVersion version);

}  // namespace ffrig::import
