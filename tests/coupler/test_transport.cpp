// Transport security (common/transport.hpp): CURVE on loopback with the run's keys, a peer with
// a key the run does not know refused at its handshake, a non-loopback endpoint without keys
// refused before any socket opens. No test sends traffic off the machine.
#include "common/transport.hpp"
#include "tests/test_support.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <zmq.hpp>

namespace fs = std::filesystem;
namespace transport = fsi::transport;
using fsi::test::error_of;

namespace {
std::string fresh_keys(const char* name) {
  const std::string d = fsi::test::fresh_dir(name).string();
  transport::write_curve_keys(d);
  return d;
}
}  // namespace

TEST(Transport, CurveOnLoopbackCarriesMessages) {
  const std::string keys = fresh_keys("fsi-test-keys-ok");
  transport::Hub hub("tcp://127.0.0.1:*", keys);
  transport::Link link(hub.endpoint(), "fluid", keys);
  link.send(fsi::protocol::encode_reason(fsi::protocol::MessageType::Failed, 3, "hello"));
  std::string peer, frame;
  ASSERT_TRUE(hub.receive(peer, frame, 10.0, {}));
  EXPECT_EQ(peer, "fluid");
  EXPECT_EQ(fsi::protocol::decode_reason(fsi::protocol::decode_frame(frame.data(), frame.size(), peer)), "hello");
  hub.send("fluid", fsi::protocol::encode_reason(fsi::protocol::MessageType::Stop, 3, "bye"));
  EXPECT_EQ(fsi::protocol::decode_reason(link.receive_frame(10.0)), "bye");
}

TEST(Transport, PeerWithAnUnknownKeyIsRefused) {
  const std::string keys = fresh_keys("fsi-test-keys-run");
  const std::string other = fresh_keys("fsi-test-keys-other");
  // A folder with this run's coupler.pub but another run's fluid key pair.
  const fs::path mixed = fsi::test::fresh_dir("fsi-test-keys-mixed");
  fs::copy_file(fs::path(keys) / "coupler.pub", mixed / "coupler.pub");
  fs::copy_file(fs::path(other) / "fluid.key", mixed / "fluid.key");
  transport::Hub hub("tcp://127.0.0.1:*", keys);
  transport::Link intruder(hub.endpoint(), "fluid", mixed.string());
  intruder.send(fsi::protocol::encode_reason(fsi::protocol::MessageType::Failed, 0, "let me in"));
  std::string peer, frame;
  const std::string e = error_of([&] { hub.receive(peer, frame, 10.0, {}); });
  EXPECT_NE(e.find("refused a connection with CURVE key"), std::string::npos) << e;
  EXPECT_TRUE(frame.empty());  // nothing of the intruder's got through
}

TEST(Transport, NonLoopbackWithoutKeysIsRefusedBeforeAnySocket) {
  const std::string e = error_of([] { transport::Hub hub("tcp://0.0.0.0:5599"); });
  EXPECT_NE(e.find("is not on the loopback interface"), std::string::npos) << e;
  EXPECT_NE(error_of([] { transport::Link link("tcp://192.0.2.1:5599", "fluid"); }).find("coupling.curve_keys"),
            std::string::npos);
  // The refused Hub never bound its port: a socket may bind it (on loopback) right after.
  zmq::context_t ctx;
  zmq::socket_t s(ctx, zmq::socket_type::router);
  s.set(zmq::sockopt::linger, 0);
  EXPECT_NO_THROW(s.bind("tcp://127.0.0.1:5599"));
  EXPECT_TRUE(transport::is_loopback("tcp://127.0.0.1:5599") && transport::is_loopback("ipc:///tmp/x") &&
              !transport::is_loopback("tcp://10.0.0.1:1"));
}
