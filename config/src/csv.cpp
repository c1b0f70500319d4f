#include "ffrig/csv.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "ffrig/errors.hpp"

namespace ffrig {

void write_reference_csv(const std::string& path, const ReferenceSignals& s) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) throw Error(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  fmt::print(f.get(), "t,r,v,a,j,s\n");
  for (std::size_t k = 0; k < s.r.size(); ++k)
    fmt::print(f.get(), "{},{},{},{},{},{}\n", static_cast<double>(k) * s.Ts, s.r[k], s.v[k],
               s.a[k], s.j[k], s.s[k]);
  if (std::fflush(f.get()) != 0)
    throw Error(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
}

}  // namespace ffrig
