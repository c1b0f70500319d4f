// Where the module finds the data it ships with (share/ffrig/paper.toml): relative to its own
// file, as the programs find theirs relative to themselves (config/include/ffrig/
// install_layout.hpp). The module is not an executable, so /proc/self/exe (the Python
// interpreter) says nothing about where it is; dladdr on one of its own functions does.
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "bindings.hpp"
#include "ffrig/errors.hpp"

namespace ffrig::python {

std::string module_data_dir() {
  if (const char* env = std::getenv("FFRIG_DATA_DIR"); env && *env) return env;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&module_data_dir), &info) == 0 || !info.dli_fname)
    throw ConfigError("cannot tell where the ffrig module is (dladdr); set FFRIG_DATA_DIR");
  const std::filesystem::path module = std::filesystem::weakly_canonical(info.dli_fname);
  return (module.parent_path() / FFRIG_MODULE_TO_DATA_DIR).lexically_normal().string();
}

}  // namespace ffrig::python
