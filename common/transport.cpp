#include "common/transport.hpp"

#include "common/error.hpp"

#include <chrono>
#include <unistd.h>
#include <zmq.hpp>

namespace fsi::transport {

void check_loopback(const std::string& ep) {
  const bool ok = ep.rfind("ipc://", 0) == 0 || ep.rfind("inproc://", 0) == 0 ||
                  ep.rfind("tcp://127.", 0) == 0 || ep.rfind("tcp://localhost:", 0) == 0 ||
                  ep.rfind("tcp://[::1]:", 0) == 0;
  FSI_CHECK(ok, "endpoint " << ep << " is not on the loopback interface; only tcp://127.x.x.x, "
                               "tcp://localhost, tcp://[::1], ipc:// and inproc:// are allowed");
}

struct Hub::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t socket{ctx, zmq::socket_type::router};
};

Hub::Hub(const std::string& bind) : impl_(std::make_unique<Impl>()) {
  check_loopback(bind);
  impl_->socket.set(zmq::sockopt::router_mandatory, 1);
  impl_->socket.set(zmq::sockopt::linger, 0);
  try {
    impl_->socket.bind(bind);
  } catch (const zmq::error_t& e) {
    FSI_FAIL("cannot bind the coupler endpoint " << bind << ": " << e.what());
  }
}

Hub::~Hub() = default;

std::string Hub::endpoint() const { return impl_->socket.get(zmq::sockopt::last_endpoint); }

void Hub::send(const std::string& peer, const std::string& frame) {
  try {
    impl_->socket.send(zmq::buffer(peer), zmq::send_flags::sndmore);
    impl_->socket.send(zmq::buffer(frame), zmq::send_flags::none);
  } catch (const zmq::error_t& e) {
    FSI_FAIL("cannot send to " << peer << ": " << e.what() << " (has it disconnected?)");
  }
}

bool Hub::receive(std::string& peer, std::string& frame, double timeout_s,
                  const std::function<void()>& idle) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  while (std::chrono::steady_clock::now() < deadline) {
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if (item.revents & ZMQ_POLLIN) {
      zmq::message_t id, body;
      (void)impl_->socket.recv(id, zmq::recv_flags::none);
      if (!id.more()) continue;  // malformed envelope: ignore
      (void)impl_->socket.recv(body, zmq::recv_flags::none);
      while (body.more()) {  // a peer sending extra frames: drain, keep the first
        zmq::message_t extra;
        (void)impl_->socket.recv(extra, zmq::recv_flags::none);
        if (!extra.more()) break;
      }
      peer = id.to_string();
      frame = body.to_string();
      return true;
    }
    if (idle) idle();
  }
  return false;
}

struct Link::Impl {
  zmq::context_t ctx{1};
  zmq::socket_t socket{ctx, zmq::socket_type::dealer};
  pid_t parent = getppid();
  std::string endpoint;
};

Link::Link(const std::string& endpoint, const std::string& role)
    : impl_(std::make_unique<Impl>()) {
  check_loopback(endpoint);
  impl_->endpoint = endpoint;
  impl_->socket.set(zmq::sockopt::routing_id, role);
  impl_->socket.set(zmq::sockopt::linger, 1000);
  impl_->socket.connect(endpoint);
}

Link::~Link() = default;

void Link::send(const std::string& frame) {
  impl_->socket.send(zmq::buffer(frame), zmq::send_flags::none);
}

std::string Link::receive(double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
  while (std::chrono::steady_clock::now() < deadline) {
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if (item.revents & ZMQ_POLLIN) {
      zmq::message_t body;
      (void)impl_->socket.recv(body, zmq::recv_flags::none);
      return body.to_string();
    }
    FSI_CHECK(getppid() == impl_->parent,
              "the coupler that started this process has gone; stopping");
  }
  FSI_FAIL("no message from the coupler at " << impl_->endpoint << " for " << timeout_s
                                             << " s (coupling.timeout); stopping");
}

void Link::report_failure(std::uint64_t window, const std::string& reason) noexcept {
  try {
    send(protocol::encode_reason(protocol::MessageType::Failed, window, reason));
  } catch (...) {  // the coupler may be gone already: nothing more to tell
  }
}

protocol::Frame Link::receive_frame(double timeout_s) {
  const std::string bytes = receive(timeout_s);
  return protocol::decode_frame(bytes.data(), bytes.size(), "the coupler");
}

}  // namespace fsi::transport
