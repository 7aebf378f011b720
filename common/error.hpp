#pragma once
// The one error type of the project and its check macro.
// Messages name the cause and the fix, e.g.
//   "fluid.l0 must be > 0, got -0.004 (cases/x/case.toml:12)".

#include <sstream>
#include <stdexcept>
#include <string>

namespace fsi {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace fsi

/// Throws fsi::Error with a streamed message when `cond` is false. Always on (user input).
#define FSI_CHECK(cond, msg)                                                                       \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      std::ostringstream fsi_check_os_;                                                            \
      fsi_check_os_ << msg;                                                                        \
      throw ::fsi::Error(fsi_check_os_.str());                                                     \
    }                                                                                              \
  } while (0)

/// Throws fsi::Error with a streamed message unconditionally.
#define FSI_FAIL(msg) FSI_CHECK(false, msg)
