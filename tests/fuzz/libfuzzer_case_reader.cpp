// libFuzzer entry point of fsi::fuzz::case_reader (built by `./fsi fuzz` with clang).
#include "tests/fuzz/fuzz_targets.hpp"
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fsi::fuzz::case_reader(data, size);
}
