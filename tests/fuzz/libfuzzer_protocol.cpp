// libFuzzer entry point of fsi::fuzz::protocol (built by `./fsi fuzz` with clang).
#include "tests/fuzz/fuzz_targets.hpp"
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fsi::fuzz::protocol(data, size);
}
