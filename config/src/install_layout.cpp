#include "ffrig/install_layout.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include "ffrig/errors.hpp"

namespace ffrig {

namespace {

std::string executable_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  const std::string exe(buf, static_cast<std::size_t>(n));
  const auto slash = exe.rfind('/');
  return slash == std::string::npos ? "." : exe.substr(0, slash);
}

}  // namespace

std::string data_dir() {
  if (const char* d = std::getenv("FFRIG_DATA_DIR"); d && *d) return d;
  return executable_dir() + "/" + FFRIG_BIN_TO_DATA_DIR;
}

std::string data_file(const std::string& name) {
  const std::string path = data_dir() + "/" + name;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ConfigError("ffrig's shipped " + name + " is not at " + path +
                      " (the executable's own ../share/ffrig; set FFRIG_DATA_DIR, or give the "
                      "file explicitly)");
  return path;
}

}  // namespace ffrig
