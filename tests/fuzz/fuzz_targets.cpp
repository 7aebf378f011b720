#include "tests/fuzz/fuzz_targets.hpp"

#include "common/case_reader.hpp"
#include "common/error.hpp"
#include "common/protocol.hpp"

namespace fsi::fuzz {

namespace protocol_ns = fsi::protocol;
using protocol_ns::MessageType;

int case_reader(const std::uint8_t* data, std::size_t size) {
  try {
    (void)read_case_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz/case.toml");
  } catch (const fsi::Error&) {  // the expected way to refuse bad input
  }
  return 0;
}

int protocol(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t particles = 2, nodes = 2;  // the handshake the counts are checked against
  try {
    const protocol_ns::Frame f = protocol_ns::decode_frame(data, size, "fuzz");
    switch (f.header.type) {
      case MessageType::FluidHello: (void)protocol_ns::decode_fluid_hello(f); break;
      case MessageType::StructureHello: (void)protocol_ns::decode_structure_hello(f); break;
      case MessageType::Welcome: (void)protocol_ns::decode_welcome(f); break;
      case MessageType::FluidAdvance: (void)protocol_ns::decode_fluid_advance(f, particles); break;
      case MessageType::FluidResult: (void)protocol_ns::decode_fluid_result(f, particles); break;
      case MessageType::StructureAdvance: (void)protocol_ns::decode_structure_advance(f, nodes); break;
      case MessageType::StructureResult: (void)protocol_ns::decode_structure_result(f, nodes); break;
      case MessageType::Reject:
      case MessageType::Stop:
      case MessageType::Failed:
      case MessageType::CheckpointDone: (void)protocol_ns::decode_reason(f); break;
      case MessageType::Checkpoint:
      case MessageType::Rewind: break;
    }
  } catch (const fsi::Error&) {
  }
  return 0;
}

std::vector<std::string> protocol_seeds() {
  std::vector<std::string> s;
  protocol_ns::FluidHello fh;
  fh.solver = "mps";
  fh.l0_m = 0.01;
  fh.depth_m = 0.02;
  fh.dt_s = 1e-4;
  fh.steps = 10;
  fh.positions = {0, 0, 0, 0.1};
  fh.normals = {1, 0, 1, 0};
  fh.lengths = {0.01, 0};
  s.push_back(protocol_ns::encode(fh));
  protocol_ns::StructureHello sh;
  sh.solver = "beam-fem";
  sh.nodes = {0, 0, 0, 0.5};
  sh.elements = {0, 1};
  sh.element_beam = {0};
  sh.beam_names = {"left"};
  sh.beam_widths = {1.0};
  s.push_back(protocol_ns::encode(sh));
  protocol_ns::Welcome w;
  w.dt_fluid_s = 1e-4;
  w.k = 2;
  w.windows = 5;
  w.start_window = 1;
  s.push_back(protocol_ns::encode(w));
  protocol_ns::FluidAdvance fa;
  fa.window = 3;
  fa.displacement = fa.velocity = fa.acceleration = {0.1, 0.2, 0.3, 0.4};
  s.push_back(protocol_ns::encode(fa));
  protocol_ns::FluidResult fr;
  fr.window = 3;
  fr.mean_pressure = {1000, 0};
  s.push_back(protocol_ns::encode(fr));
  protocol_ns::StructureAdvance sa;
  sa.window = 3;
  sa.dt_s = 2e-4;
  sa.loads = {1, 2, 3, 4, 5, 6};
  s.push_back(protocol_ns::encode(sa));
  protocol_ns::StructureResult sr;
  sr.window = 4;
  sr.displacement = sr.velocity = sr.acceleration = {1, 2, 3, 4, 5, 6};
  s.push_back(protocol_ns::encode(sr));
  s.push_back(protocol_ns::encode_reason(MessageType::Stop, 4, "run completed"));
  s.push_back(protocol_ns::encode_frame(MessageType::Checkpoint, 4, ""));
  return s;
}

}  // namespace fsi::fuzz
