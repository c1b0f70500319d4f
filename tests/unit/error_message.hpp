// The message of the error a call throws, for tests that hold a refusal to its exact words.
#pragma once

#include <string>

namespace ffrig::test {

/// What `f` throws as an `Error` says ("" if it throws none; any other exception goes on).
template <class Error, class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace ffrig::test
