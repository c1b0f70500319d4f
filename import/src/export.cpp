#include "ffrig/import/export.hpp"

#include <fmt/format.h>
#include <matio.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "ffrig/import/recording.hpp"
#include "mat_file.hpp"

namespace ffrig::import {
namespace {

std::vector<double> times(std::size_t n, double Ts) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) * Ts;
  return t;
}

}  // namespace

void export_csv(const std::string& path, const TaskData& task, double Ts) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "w"), std::fclose);
  if (!f) throw ImportError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  const std::vector<double> t = times(task.samples(), Ts);
  fmt::print(f.get(), "t,r,y,e,u\n");
  // "{}" is the shortest decimal form that reads back as the same double (strtod).
  for (std::size_t k = 0; k < task.samples(); ++k)
    fmt::print(f.get(), "{},{},{},{},{}\n", t[k], task.r[k], task.y[k], task.e[k], task.u[k]);
  if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
    throw ImportError(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
}

void export_mat(const std::string& path, const TaskData& task, double Ts, MatVersion version) {
  mat_t* mat = create_mat_file(path, version);
  std::string error;
  auto put = [&](const char* name, std::vector<double> values, bool column) {
    if (!error.empty()) return;
    std::size_t dims[2] = {column ? values.size() : 1, column ? 1 : values.size()};
    matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values.data(), 0);
    if (!v || Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) != 0)
      error = fmt::format("{}: cannot write variable '{}'", path, name);
    if (v) Mat_VarFree(v);
  };
  const std::size_t n = task.samples();
  put("t", times(n, Ts), true);
  put("r", task.r, true);
  put("y", task.y, true);
  put("e", task.e, true);
  put("u", task.u, true);
  put("theta", std::vector<double>(task.theta.data(), task.theta.data() + task.theta.size()),
      false);
  put("Ts", {Ts}, false);
  put("task", {static_cast<double>(task.task)}, false);
  Mat_Close(mat);
  if (!error.empty()) {
    std::remove(path.c_str());
    throw ImportError(error);
  }
}

}  // namespace ffrig::import
