// Runs a fuzz target without libFuzzer: every seed, then N deterministic mutations of them
// (byte flips, erasures, insertions of random bytes and of format tokens, splices of two seeds,
// truncations). In CI (ctest fuzz.*) and, with ASan/UBSan, in the sanitizer build; a crash or an
// exception other than fsi::Error fails the test and leaves the input in fuzz-failure.bin.
//
//   fsi_fuzz_driver case|protocol [--seeds DIR] [--mutations N] [--write-seeds DIR]
#include "tests/fuzz/fuzz_targets.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace fs = std::filesystem;

namespace {
struct Rng {  // xorshift64*: the same mutations on every machine
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  std::uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ull;
  }
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(next() % n) : 0; }
};

const char* kTokens[] = {"[", "]", "[[", "]]", "=", "\"", "'", "\n", ",", ".", "{", "}", "#", "1e308", "-1",
                         "0", "nan", "inf", "-inf", "true", "1e-320", "9223372036854775807", "[[beam]]",
                         "[fluid]", "[time]", "[coupling]", "[[probe]]", "[[fluid_block]]", "[[wall]]",
                         "\xff\xfe", "FSIP", "\x02\x00", "\xff\xff\xff\xff\xff\xff\xff\xff"};

std::string mutate(const std::vector<std::string>& seeds, Rng& r) {
  std::string s = seeds[r.below(seeds.size())];
  const int edits = 1 + static_cast<int>(r.below(4));
  for (int e = 0; e < edits; ++e) {
    switch (r.below(6)) {
      case 0:
        if (!s.empty()) s[r.below(s.size())] ^= static_cast<char>(1u << r.below(8));
        break;
      case 1:
        if (!s.empty()) {
          const std::size_t at = r.below(s.size());
          s.erase(at, 1 + r.below(std::min<std::size_t>(16, s.size() - at)));
        }
        break;
      case 2: {
        std::string junk(1 + r.below(8), '\0');
        for (char& c : junk) c = static_cast<char>(r.next());
        s.insert(r.below(s.size() + 1), junk);
        break;
      }
      case 3: s.insert(r.below(s.size() + 1), kTokens[r.below(sizeof kTokens / sizeof *kTokens)]); break;
      case 4: {
        const std::string& o = seeds[r.below(seeds.size())];
        s = s.substr(0, r.below(s.size() + 1)) + o.substr(r.below(o.size() + 1));
        break;
      }
      case 5: s.resize(r.below(s.size() + 1)); break;
    }
  }
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fuzz a target without libFuzzer"};
  std::string target, seeds_dir, write_dir;
  long mutations = 10000;
  app.add_option("target", target, "case | protocol")->required()->check(CLI::IsMember({"case", "protocol"}));
  app.add_option("--seeds", seeds_dir, "folder searched for seed files (case: every case.toml under it)");
  app.add_option("--mutations", mutations, "mutated inputs to run");
  app.add_option("--write-seeds", write_dir, "write the built-in protocol seeds to this folder and exit");
  CLI11_PARSE(app, argc, argv);
  int (*fn)(const std::uint8_t*, std::size_t) = target == "case" ? fsi::fuzz::case_reader : fsi::fuzz::protocol;

  std::vector<std::string> seeds;
  if (target == "protocol") seeds = fsi::fuzz::protocol_seeds();
  if (!write_dir.empty()) {
    fs::create_directories(write_dir);
    for (std::size_t i = 0; i < seeds.size(); ++i)
      std::ofstream(fs::path(write_dir) / ("seed-" + std::to_string(i)), std::ios::binary) << seeds[i];
    std::cout << seeds.size() << " seeds in " << write_dir << "\n";
    return 0;
  }
  if (!seeds_dir.empty())
    for (const auto& e : fs::recursive_directory_iterator(seeds_dir))
      if (e.is_regular_file() && (target != "case" || e.path().filename() == "case.toml"))
        seeds.push_back(read_file(e.path()));
  if (seeds.empty()) {
    std::cerr << "fuzz " << target << ": no seeds (give --seeds DIR)\n";
    return 2;
  }
  Rng rng;
  std::string input;
  try {
    for (const auto& s : seeds) {
      input = s;
      fn(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    }
    for (long i = 0; i < mutations; ++i) {
      input = mutate(seeds, rng);
      fn(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    }
  } catch (const std::exception& e) {
    std::ofstream("fuzz-failure.bin", std::ios::binary) << input;
    std::cerr << "fuzz " << target << ": an exception other than fsi::Error escaped: " << e.what()
              << " (input in fuzz-failure.bin)\n";
    return 1;
  }
  std::cout << "fuzz " << target << ": " << seeds.size() << " seeds and " << mutations
            << " mutations, every one a result or an fsi::Error\n";
  return 0;
}
