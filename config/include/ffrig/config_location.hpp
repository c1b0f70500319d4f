// Where in the user's file a cross-section check failed. validate() runs on the RigConfig, after
// every key was read, so it cannot name a line itself; it throws MisconfiguredKey naming the keys
// to blame (most specific first), and the loader, which still has the parsed table, turns that
// into "FILE:LINE:COL: message" at the first of those keys the file (or a --set) gives.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <utility>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig {

/// (section, key); key "" blames the [section] itself.
using ConfigKey = std::pair<std::string, std::string>;

class MisconfiguredKey : public ConfigError {
 public:
  MisconfiguredKey(std::vector<ConfigKey> keys, const std::string& message)
      : ConfigError(message), keys_(std::move(keys)) {}
  const std::vector<ConfigKey>& keys() const { return keys_; }

 private:
  std::vector<ConfigKey> keys_;
};

/// "SOURCE:LINE:COL" (or the --set override) of the first of `keys` present in `root`, else
/// SOURCE alone (every key blamed kept its default).
std::string where_in_config(const toml::table& root, const std::string& source,
                            const std::vector<ConfigKey>& keys);

}  // namespace ffrig
