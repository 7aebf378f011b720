// Checkpoint files (common/checkpoint.hpp): round trip, the checks on load, and `latest`.
#include "tests/test_support.hpp"
#include "common/checkpoint.hpp"
#include "common/error.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace fs = std::filesystem;
namespace checkpoint = fsi::checkpoint;

using fsi::test::error_of;
using fsi::test::fresh_dir;

TEST(Checkpoint, RoundTripAndCommitKeepsOnlyTheLatest) {
  const fs::path d = fresh_dir("fsi-test-checkpoint");
  EXPECT_FALSE(checkpoint::latest(d).has_value());
  for (std::uint64_t w : {100u, 200u}) {
    fsi::protocol::Writer s;
    s.f64(0.5 * static_cast<double>(w));
    s.f64s({1.0, 2.0, 3.0});
    checkpoint::save(d, "fluid", w, s);
    checkpoint::save(d, "structure", w, s);
    checkpoint::commit(d, w);
  }
  EXPECT_EQ(*checkpoint::latest(d), 200u);
  EXPECT_FALSE(fs::exists(checkpoint::file(d, "fluid", 100)));
  EXPECT_TRUE(fs::exists(checkpoint::file(d, "structure", 200)));
  const std::string bytes = checkpoint::load(d, "fluid", 200);
  fsi::protocol::Reader r(bytes, "test");
  EXPECT_EQ(r.f64("t"), 100.0);
  EXPECT_EQ(r.f64s("v", 3), (std::vector<double>{1.0, 2.0, 3.0}));
  r.finish();
  EXPECT_FALSE(fs::exists(checkpoint::file(d, "fluid", 200).string() + ".tmp"));
}

TEST(Checkpoint, LoadRefusesMissingTornAndForeignFiles) {
  const fs::path d = fresh_dir("fsi-test-checkpoint-bad");
  EXPECT_NE(error_of([&] { checkpoint::load(d, "fluid", 5); }).find("is missing"), std::string::npos);
  fsi::protocol::Writer s;
  s.f64s(std::vector<double>(100, 1.0));
  checkpoint::save(d, "structure", 5, s);
  // Written by another role under this role's name.
  fs::copy_file(checkpoint::file(d, "structure", 5), checkpoint::file(d, "fluid", 5));
  EXPECT_NE(error_of([&] { checkpoint::load(d, "fluid", 5); }).find("was written by 'structure'"),
            std::string::npos);
  // Torn: the frame's payload size no longer matches.
  fs::resize_file(checkpoint::file(d, "structure", 5), 200);
  EXPECT_NE(error_of([&] { checkpoint::load(d, "structure", 5); }).find("payload_size"), std::string::npos);
  std::ofstream(checkpoint::folder(d) / "latest") << "garbage\n";
  EXPECT_NE(error_of([&] { checkpoint::latest(d); }).find("does not hold a window number"), std::string::npos);
}
