// Opening a MATLAB file for writing, shared by the task export and the theta export: one place
// names the version and why v7.3 may fail.
#pragma once

#include <fmt/format.h>
#include <matio.h>

#include <string>

#include "ffrig/import/export.hpp"
#include "ffrig/import/recording.hpp"

namespace ffrig::import {

// A new MATLAB file of that version at path; ImportError naming the path if libmatio cannot.
inline mat_t* create_mat_file(const std::string& path, MatVersion version) {
  const mat_ft ft = version == MatVersion::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5;
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, ft);
  if (!mat)
    throw ImportError(fmt::format(
        "{}: cannot create a MATLAB {} file{}", path, version == MatVersion::kV73 ? "v7.3" : "v5",
        version == MatVersion::kV73 ? " (is libmatio built with HDF5?)" : ""));
  return mat;
}

}  // namespace ffrig::import
