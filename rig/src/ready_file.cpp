#include "ffrig/rig/ready_file.hpp"
#include "ffrig/rig/clocks.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "ffrig/errors.hpp"

namespace ffrig::rig {

void announce_ready(const std::string& path, const std::string& process, const std::string& bus,
                    const std::vector<std::pair<std::string, std::string>>& extra) {
  if (path.empty()) return;
  nlohmann::json j = {
      {"process", process}, {"pid", ::getpid()}, {"utime", utime_now()}, {"bus", bus}};
  for (const auto& [key, value] : extra) j[key] = value;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump() << "\n";
    out.flush();
    if (!out) throw IoError(fmt::format("cannot write the ready file {}", tmp));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw IoError(fmt::format("cannot write the ready file {}: {}", path, std::strerror(errno)));
}

}  // namespace ffrig::rig
