// A test's own folder under /tmp: made fresh (mkdtemp) for each test, removed with everything in
// it when the test ends, so tests that ctest runs in parallel never share files.
#pragma once

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ffrig::rig::test {

class TempFolder {
 public:
  /// /tmp/<prefix>-XXXXXX. @throws std::runtime_error if it cannot be made (the test fails).
  explicit TempFolder(const std::string& prefix) : path_(make(prefix)) {}
  ~TempFolder() {
    std::error_code ignored;  // a test that failed half-way may have left anything there
    std::filesystem::remove_all(path_, ignored);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  static std::filesystem::path make(const std::string& prefix) {
    std::string templ = "/tmp/" + prefix + "-XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr)
      throw std::runtime_error(templ + ": mkdtemp failed: " + std::strerror(errno));
    return templ;
  }

  std::filesystem::path path_;
};

}  // namespace ffrig::rig::test
