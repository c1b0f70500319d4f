// Fuzz target: the config reader every program shares (config_file.hpp's parse_rig_config and
// the processes' sections, settings.hpp) on arbitrary text, and the input's first line as a
// --set override. Any outcome but a config or a named Error is a bug: a crash (toml++'s
// recursion on a deep key, table or array, bounded by toml_depth.hpp), a sanitizer report, or
// an allocation over libFuzzer's -malloc_limit_mb.
#include <cstddef>
#include <cstdint>
#include <string>

#include <toml++/toml.h>

#include "ffrig/config_file.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/settings.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ffrig::parse_rig_config(text, "fuzz.toml");
  } catch (const ffrig::Error&) {
  }
  try {
    ffrig::rig::parse_process_settings(text, "fuzz.toml");
  } catch (const ffrig::Error&) {
  }
  try {
    toml::table root;
    ffrig::apply_overrides(root, {text.substr(0, text.find('\n'))});
  } catch (const ffrig::Error&) {
  }
  return 0;
}
