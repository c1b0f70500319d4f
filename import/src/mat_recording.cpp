#include "ffrig/import/mat_recording.hpp"

#include <fmt/format.h>
#include <matio.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>

#include "ffrig/regular_file.hpp"

namespace ffrig::import {
namespace {

// libmatio reports its problems through a log function (by default to stderr); they are kept
// and put into the error that names the file instead.
thread_local std::string matio_message;
void keep_matio_message(int, char* message) {
  if (message) matio_message = message;
}
void route_matio_log() {
  static const bool done = [] {
    Mat_LogInitFunc("ffrig-import", keep_matio_message);
    return true;
  }();
  (void)done;
}
std::string matio_said() {
  return matio_message.empty() ? "" : " (libmatio: " + matio_message + ")";
}

struct MatClose {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFree {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, MatClose>;
using MatVar = std::unique_ptr<matvar_t, VarFree>;

const char* class_name(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_FUNCTION:
      return "function handle";
    default:
      return "of an unknown class";
  }
}

void read_variable(mat_t* mat, Recording& rec, Signal& s, bool required, std::int64_t max_rows) {
  // The header first (class and size), so that nothing is allocated for an oversize variable.
  MatVar info(Mat_VarReadInfo(mat, s.name.c_str()));
  if (!info) {
    if (required)
      throw ImportError(fmt::format("{}: no variable '{}'; name it with --{}-name", rec.file,
                                    s.name, &s == &rec.r ? "r" : "y"));
    return;
  }
  const std::string where = rec.where(s);
  if (info->class_type != MAT_C_DOUBLE && info->class_type != MAT_C_SINGLE)
    throw ImportError(fmt::format("{}: is {}, not a vector of doubles (or singles)", where,
                                  class_name(info->class_type)));
  if (info->isComplex)
    throw ImportError(fmt::format("{}: is complex; a signal must be real", where));
  std::size_t n = 1;
  std::string dims;
  for (int i = 0; i < info->rank; ++i) {
    n *= info->dims[i];
    dims += (i ? " x " : "") + std::to_string(info->dims[i]);
  }
  int non_singleton = 0;
  for (int i = 0; i < info->rank; ++i) non_singleton += info->dims[i] > 1 ? 1 : 0;
  if (non_singleton > 1)
    throw ImportError(fmt::format(
        "{}: is a {} matrix; a signal must be a vector (save each signal as its own variable)",
        where, dims));
  if (n == 0) throw ImportError(fmt::format("{}: is empty ({})", where, dims));
  if (static_cast<std::int64_t>(n) > max_rows)
    throw ImportError(
        fmt::format("{}: {} elements, more than {} ([lcm] max_samples)", where, n, max_rows));
  matio_message.clear();
  MatVar var(Mat_VarRead(mat, s.name.c_str()));
  if (!var || !var->data)
    throw ImportError(fmt::format("{}: cannot read its data{}", where, matio_said()));
  s.values.resize(n);
  if (var->class_type == MAT_C_DOUBLE) {
    std::memcpy(s.values.data(), var->data, n * sizeof(double));
  } else {
    const float* f = static_cast<const float*>(var->data);
    for (std::size_t i = 0; i < n; ++i) s.values[i] = f[i];  // exact
    rec.notes.push_back(fmt::format(
        "{}: single precision (about 7 digits): rounding of that size is in the data", where));
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(s.values[i]))
      throw ImportError(fmt::format("{}: {} is not finite", rec.where(s, i),
                                    std::isnan(s.values[i]) ? "NaN" : "Inf"));
  s.present = true;
}

}  // namespace

bool looks_like_mat_file(const std::string& path) {
  try {
    RegularFile f(path);  // a FIFO would block a stream's open; a folder or device is no .mat
    char head[6] = {};
    return ::read(f.fd(), head, sizeof head) == sizeof head && std::memcmp(head, "MATLAB", 6) == 0;
  } catch (const FileError&) {
    return false;  // the reader says why
  }
}

Recording read_mat_recording(const std::string& path, const SignalNames& names,
                             const MatOptions& options) {
  route_matio_log();
  Recording rec;
  rec.file = path;
  rec.kind = "variable";
  try {
    RegularFile probe(path);  // regular_file.hpp: libmatio then opens the regular file
  } catch (const FileError& e) {
    throw ImportError(e.what());
  }
  matio_message.clear();
  MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat)
    throw ImportError(fmt::format("{}: not a MATLAB .mat file libmatio can read (v4, v5, v7.3){}",
                                  path, matio_said()));
  rec.t.name = names.t;
  rec.r.name = names.r;
  rec.y.name = names.y;
  rec.e.name = names.e;
  rec.u.name = names.u;
  read_variable(mat.get(), rec, rec.r, true, options.max_rows);
  read_variable(mat.get(), rec, rec.y, true, options.max_rows);
  if (!names.t.empty()) read_variable(mat.get(), rec, rec.t, false, options.max_rows);
  if (!names.e.empty()) read_variable(mat.get(), rec, rec.e, false, options.max_rows);
  if (!names.u.empty()) read_variable(mat.get(), rec, rec.u, false, options.max_rows);
  return rec;
}

}  // namespace ffrig::import
