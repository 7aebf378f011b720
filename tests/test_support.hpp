#pragma once
// Test helpers: the message of the fsi::Error a callable throws; a fresh scratch folder.
#include "common/error.hpp"

#include <filesystem>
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

/// An empty folder `name` under the system's temporary folder (removed first if it exists).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace fsi::test
