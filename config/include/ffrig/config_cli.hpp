// The command-line options every program that reads the rig's config shares: `--set` (see
// config_overrides.hpp). Header-only so that ffrig_config does not depend on CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ffrig {

/// Adds `--set section.key=value` (repeatable) to `app`, collected in `overrides`.
inline CLI::Option* add_override_option(CLI::App& app, std::vector<std::string>& overrides) {
  return app
      .add_option("--set", overrides,
                  "change one config key, as if the file said so: section.key=value, the value "
                  "in TOML (strings in quotes: --set 'tuning.method=\"m1\"'); repeatable")
      ->type_name("SECTION.KEY=VALUE")
      ->expected(1)
      ->allow_extra_args(false)  // one value per --set: `--set a.b=1 DIR` leaves DIR alone
      ->take_all();
}

}  // namespace ffrig
