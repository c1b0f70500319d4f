#include "ffrig/import/recording.hpp"

#include <fmt/format.h>

namespace ffrig::import {

std::string Recording::where(const Signal& s) const {
  return fmt::format("{}: {} '{}'", file, kind, s.name);
}

std::string Recording::where(const Signal& s, std::size_t index) const {
  if (index < lines.size())
    return fmt::format("{}: {} '{}', row {} (line {})", file, kind, s.name, index + 1,
                       lines[index]);
  return fmt::format("{}: {} '{}', row {}", file, kind, s.name, index + 1);
}

}  // namespace ffrig::import
