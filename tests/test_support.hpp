#pragma once
// Test helper: the message of the fsi::Error that `f` throws, or a marker when it throws none.
#include "common/error.hpp"

#include <functional>
#include <string>

namespace fsi::test {
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const fsi::Error& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace fsi::test
