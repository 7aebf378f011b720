#include "coupler/weak_coupling.hpp"

#include "common/checkpoint.hpp"
#include "common/error.hpp"
#include "common/protocol.hpp"
#include "common/results.hpp"
#include "common/summary.hpp"
#include "common/transport.hpp"
#include "coupler/acceleration.hpp"
#include "coupler/interface_mapping.hpp"
#include "coupler/processes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <unistd.h>

namespace fsi::coupling {

namespace fs = std::filesystem;
namespace protocol = fsi::protocol;
using protocol::MessageType;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string hms(double s) {
  char b[32];
  const long t = std::lround(s);
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

/// The structure executable: structure.command if given (a path, relative to the working
/// folder or else to the case folder), fsi-structure otherwise.
std::string structure_executable(const Case& scene, const std::string& bin_dir) {
  if (scene.structure.command.empty()) return bin_dir + "/fsi-structure";
  fs::path p = scene.structure.command;
  if (!fs::exists(p) && p.is_relative() && fs::exists(fs::path(scene.directory) / p))
    p = fs::path(scene.directory) / p;
  FSI_CHECK(fs::exists(p), "structure.command: " << scene.structure.command
                                                 << " not found (relative to the working folder "
                                                    "or to the case folder "
                                                 << scene.directory << ")");
  return fs::absolute(p).string();
}

/// One coupled run's state and its messages.
class Session {
public:
  Session(const Case& scene, const CoupledRunOptions& o)
      : scene_(scene), o_(o), hub_(scene.coupling.endpoint, scene.coupling.curve_keys) {}

  int run() {
    summary_.case_name = scene_.name;
    summary_.effects = active_effects(scene_);
    const std::string structure_exe = structure_executable(scene_, o_.bin_dir);
    structure_name_ = scene_.structure.command.empty()
                          ? std::string("fsi-structure")
                          : fs::path(structure_exe).filename().string();
    summary_.processes = {"fsi-coupler", "fsi-fluid", structure_name_};
    summary_.choices["coupling.scheme"] = scene_.coupling.scheme;
    if (scene_.coupling.loads == "follower") {
      summary_.choices["coupling.loads"] = "follower";
      std::cout << "[coupler] loads: follower (turned with each section's rotation; structure.solver = "
                << scene_.structure.solver << ")" << std::endl;
    }
    if (!scene_.coupling.scheme_reason.empty()) {
      summary_.choices["coupling.scheme_reason"] = scene_.coupling.scheme_reason;
      std::cout << "[coupler] " << scene_.coupling.scheme_reason << std::endl;
    }
    summary_path_ = (fs::path(o_.out_dir) / "summary.json").string();
    summary_.write(summary_path_);
    try {
      start(structure_exe);
      handshake();
      loop();
      finish();
      return 0;
    } catch (const std::exception& e) {
      fail(e.what());
      return 1;
    }
  }

private:
  void start(const std::string& structure_exe) {
    const std::string ep = hub_.endpoint();
    std::cout << "[coupler] endpoint " << ep << std::endl;
    auto args = [&](const std::string& exe) {
      std::vector<std::string> a{exe,    "couple",  "--case",  o_.case_path,
                                 "--out", o_.out_dir, "--connect", ep};
      for (const auto& s : o_.overrides) a.insert(a.end(), {"--set", s});
      if (!scene_.coupling.curve_keys.empty()) a.insert(a.end(), {"--keys", scene_.coupling.curve_keys});
      return a;
    };
    procs_.spawn("fsi-fluid", args(o_.bin_dir + "/fsi-fluid"));
    procs_.spawn(structure_name_, args(structure_exe));
  }

  /// Next frame from `peer` of `type`; a Failed message, a dead process or silence for
  /// coupling.timeout is an error naming the participant.
  protocol::Frame expect(const std::string& peer, MessageType type) {
    const double timeout = scene_.coupling.timeout_s;
    std::string from, bytes;
    if (!hub_.receive(from, bytes, timeout, [&] { procs_.check(); }))
      FSI_FAIL(name_of(peer) << " did not answer for " << timeout
                             << " s (coupling.timeout) in window " << window_);
    protocol::Frame f = protocol::decode_frame(bytes.data(), bytes.size(), name_of(from));
    if (f.header.type == MessageType::Failed)
      FSI_FAIL(name_of(from) << " failed: " << protocol::decode_reason(f));
    FSI_CHECK(from == peer, "unexpected " << protocol::to_string(f.header.type) << " from "
                                          << name_of(from) << " while waiting for "
                                          << name_of(peer));
    FSI_CHECK(f.header.type == type, "expected " << protocol::to_string(type) << " from "
                                                 << name_of(peer) << ", got "
                                                 << protocol::to_string(f.header.type));
    return f;
  }

  /// Sends to a participant; if that fails, a dead process is the better explanation.
  void send(const std::string& peer, const std::string& frame) {
    try {
      hub_.send(peer, frame);
    } catch (const fsi::Error&) {
      procs_.wait_all(0.5);  // let a process that just died be reaped
      procs_.check();
      throw;
    }
  }

  std::string name_of(const std::string& role) const {
    return role == "fluid" ? "fsi-fluid" : role == "structure" ? structure_name_ : role;
  }

  void handshake() {
    try {
      expect_any_hello();
      expect_any_hello();
      FSI_CHECK(fluid_hello_ && structure_hello_, "handshake: both participants must say hello");
      mapping_ = std::make_unique<InterfaceMapping>(*fluid_hello_, *structure_hello_);
      const long steps = scene_.time.steps();
      FSI_CHECK(fluid_hello_->steps == steps,
                "fsi-fluid announces " << fluid_hello_->steps << " steps, the case has " << steps);
      FSI_CHECK(steps % scene_.coupling.k == 0,
                "time.end must be a whole number of coupling windows: " << steps
                    << " fluid steps are not divisible by coupling.k = " << scene_.coupling.k);
    } catch (const fsi::Error& e) {
      for (const char* peer : {"fluid", "structure"}) {
        try {
          hub_.send(peer, protocol::encode_reason(MessageType::Reject, 0, e.what()));
        } catch (...) {  // a participant that never connected
        }
      }
      rejected_ = true;
      throw;
    }
    windows_ = scene_.time.steps() / scene_.coupling.k;
    const long every = scene_.time.checkpoint_every();
    FSI_CHECK(every % scene_.coupling.k == 0,
              "time.checkpoint_interval must be a whole number of coupling windows: "
                  << every << " fluid steps are not divisible by coupling.k = " << scene_.coupling.k);
    checkpoint_windows_ = every / scene_.coupling.k;
    FSI_CHECK(scene_.coupling.scheme != "implicit" || scene_.time.output_every() % scene_.coupling.k == 0,
              "coupling.scheme = \"implicit\" writes outputs at window ends: time.output_interval must be a "
              "whole number of windows (coupling.k time.dt = "
                  << scene_.coupling.k * scene_.time.dt_s << " s)");
    if (o_.resume) {
      const auto latest = checkpoint::latest(o_.out_dir);
      FSI_CHECK(latest, "--resume " << o_.out_dir << ": the run has no complete checkpoint ("
                                    << checkpoint::folder(o_.out_dir) / "latest"
                                    << " is missing): it ran without time.checkpoint_interval "
                                       "or stopped before the first one; run it again");
      FSI_CHECK(static_cast<long>(*latest) < windows_,
                "--resume " << o_.out_dir << ": its checkpoint is at window " << *latest
                            << ", the run has only " << windows_);
      start_ = *latest;
    }
    open_results();
    protocol::Welcome w;
    w.dt_fluid_s = scene_.time.dt_s;
    w.k = scene_.coupling.k;
    w.windows = windows_;
    w.start_window = static_cast<std::int64_t>(start_);
    w.scheme = scene_.coupling.scheme == "implicit" ? 1 : 0;
    send("fluid", protocol::encode(w));
    send("structure", protocol::encode(w));
    const auto init = protocol::decode_structure_result(expect("structure", MessageType::StructureResult),
                                                        structure_hello_->node_count());
    FSI_CHECK(init.window == start_, "the structure's initial state must be window " << start_
                                                                                     << ", got " << init.window);
    state_ = init;
    // The structure starts unloaded: its initial acceleration is computed with zero loads.
    prev_loads_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * structure_hello_->node_count()));
    if (start_ > 0) restore_checkpoint();
    summary_.counts = {{"interface_particles", double(mapping_->particle_count())},
                       {"nodes", double(mapping_->node_count())},
                       {"windows", double(windows_)},
                       {"k", double(scene_.coupling.k)}};
    std::cout << "[coupler] handshake: " << mapping_->particle_count()
              << " structural particles (fluid solver " << fluid_hello_->solver << ") on "
              << mapping_->node_count() << " nodes (structure solver " << structure_hello_->solver
              << ", window load " << to_string(structure_hello_->window_load) << "); " << windows_
              << " windows of k = " << scene_.coupling.k << std::endl;
    summary_.choices["structure.window_load"] = to_string(structure_hello_->window_load);  // as announced
  }

  void expect_any_hello() {
    const double timeout = scene_.coupling.timeout_s;
    std::string from, bytes;
    if (!hub_.receive(from, bytes, timeout, [&] { procs_.check(); }))
      FSI_FAIL("handshake: a participant did not connect within " << timeout
                                                                 << " s (coupling.timeout)");
    const protocol::Frame f = protocol::decode_frame(bytes.data(), bytes.size(), name_of(from));
    if (f.header.type == MessageType::Failed)
      FSI_FAIL(name_of(from) << " failed: " << protocol::decode_reason(f));
    if (from == "fluid" && !fluid_hello_) {
      fluid_hello_ = std::make_unique<protocol::FluidHello>(protocol::decode_fluid_hello(f));
      return;
    }
    if (from == "structure" && !structure_hello_) {
      structure_hello_ =
          std::make_unique<protocol::StructureHello>(protocol::decode_structure_hello(f));
      return;
    }
    FSI_FAIL("handshake: unexpected " << protocol::to_string(f.header.type) << " from \"" << from
                                      << "\"");
  }

  /// The coupler's part of a checkpoint: its accumulators and the structure's kinematics,
  /// which the restored structure must reproduce exactly.
  void save_checkpoint() {
    out_->flush();
    const auto w = static_cast<std::uint64_t>(window_);
    for (const char* peer : {"fluid", "structure"}) {
      send(peer, protocol::encode_frame(MessageType::Checkpoint, w, ""));
      const auto f = expect(peer, MessageType::CheckpointDone);
      FSI_CHECK(f.header.window == w, "CheckpointDone for window " << f.header.window
                                                                   << " from " << name_of(peer)
                                                                   << ", expected " << w);
    }
    protocol::Writer s;
    for (double v : {work_, exchange_, fluid_total_, structure_total_}) s.f64(v);
    s.f64s(state_.displacement);
    s.f64s(state_.velocity);
    s.f64s(state_.acceleration);
    s.f64s(std::vector<double>(prev_loads_.data(), prev_loads_.data() + prev_loads_.size()));
    s.f64(wall_before_ + since(wall0_));  // the run's wall time so far, all launches together
    s.f64(work_window_);
    s.f64s(prev_displacement_);  // since session 21: the resumed "secant" predictor's y_(n-1)
    checkpoint::save(o_.out_dir, "coupler", w, s);
    checkpoint::commit(o_.out_dir, w);  // only now is window w the one to resume from
  }

  void restore_checkpoint() {
    const std::string saved = checkpoint::load(o_.out_dir, "coupler", start_);
    protocol::Reader r(saved, "coupler checkpoint");
    work_ = r.f64("work");
    exchange_ = r.f64("exchange");
    fluid_total_ = r.f64("fluid_total");
    structure_total_ = r.f64("structure_total");
    const std::size_t n = 3 * structure_hello_->node_count();
    const bool same = r.f64s("displacement", static_cast<long>(n)) == state_.displacement &&
                      r.f64s("velocity", static_cast<long>(n)) == state_.velocity &&
                      r.f64s("acceleration", static_cast<long>(n)) == state_.acceleration;
    if (!r.at_end()) {  // checkpoints before session 6 lack the previous loads (work_ then lags)
      const auto prev = r.f64s("previous_loads", static_cast<long>(n));
      prev_loads_ = Eigen::Map<const Eigen::VectorXd>(prev.data(), static_cast<Eigen::Index>(prev.size()));
    }
    if (!r.at_end()) wall_before_ = r.f64("wall_time");  // absent before session 8
    // absent before session 15: unknown from here on
    work_window_ = r.at_end() ? std::numeric_limits<double>::quiet_NaN() : r.f64("work_window");
    // absent before session 21: the first window after the resume then predicts from v_n
    if (!r.at_end()) prev_displacement_ = r.f64s("previous_displacement", static_cast<long>(n));
    r.finish();
    FSI_CHECK(same, "--resume: " << structure_name_ << " restored a state at window " << start_
                                 << " that differs from the coupler's checkpoint (files of "
                                    "different runs in "
                                 << checkpoint::folder(o_.out_dir) << "?)");
    std::cout << "[coupler] resuming at window " << start_ << " of " << windows_ << " (t = "
              << time_at(static_cast<long>(start_)) << " s)" << std::endl;
  }

  /// coupling.h5, opened before the Welcome: a resume that cannot continue it fails before the
  /// participants cut their files back to the checkpoint.
  void open_results() {
    const std::string h5 = (fs::path(o_.out_dir) / "coupling.h5").string();
    out_ = start_ > 0 ? std::make_unique<ResultsFile>(h5, scene_, "coupler", time_at(static_cast<long>(start_)))
                      : std::make_unique<ResultsFile>(h5, scene_, "coupler");
    series_ = out_->add_probe(
        "interface", {{"force_fluid_x", "N"}, {"force_fluid_y", "N"}, {"force_structure_x", "N"},
                      {"force_structure_y", "N"}, {"force_reported_x", "N/m"},
                      {"force_reported_y", "N/m"}, {"work", "J"}, {"work_window", "J"}, {"latency", "s"},
                      {"fluid_compute", "s"}, {"structure_compute", "s"}, {"structure_energy", "J"},
                      {"iterations", "1"}, {"residual", "1"}});
    // The implicit scheme's every pass (the interface probe holds each window's last): its
    // residual, and the largest window-mean pressure on the interface, 0 where the fluid's
    // negative-pressure clamp makes the fixed-point map flat (docs/stability.md, "The window load").
    if (scene_.coupling.scheme == "implicit")
      passes_ = out_->add_probe("passes", {{"window", "1"}, {"pass", "1"}, {"residual", "1"},
                                           {"pressure_max", "Pa"}});
  }

  /// Time at the start of window w [s]: always a step count times dt.
  double time_at(long w) const { return static_cast<double>(w * scene_.coupling.k) * scene_.time.dt_s; }

  void loop() {
    const bool implicit = scene_.coupling.scheme == "implicit";
    if (implicit) {
      acceleration_ = make_acceleration(scene_.coupling.acceleration, scene_.coupling.relaxation,
                                        scene_.coupling.reused_windows);
      if (auto* iqn = dynamic_cast<IqnIls*>(acceleration_.get())) {
        std::vector<double> w(3 * mapping_->node_count(), 1.0);
        const double lever = std::max(mapping_->rotation_lever(), 1e-12);
        for (std::size_t i = 2; i < w.size(); i += 3) w[i] = lever;
        iqn->set_weights(std::move(w));
        std::cout << "[coupler] iqn-ils: rotations weighted by " << lever << " m" << std::endl;
      }
    }
    const bool follower = scene_.coupling.loads == "follower";  // loads turned with the wall
    const std::size_t np = mapping_->particle_count(), nn = mapping_->node_count();
    const double dt_s = scene_.time.dt_s * scene_.coupling.k;
    const long every_windows = std::max(1L, scene_.time.output_every() / scene_.coupling.k);
    const auto t_run = Clock::now();
    auto last_progress = Clock::now() - std::chrono::seconds(10);
    const bool tty = isatty(STDERR_FILENO);
    for (window_ = static_cast<long>(start_); window_ < windows_; ++window_) {
      if (checkpoint_windows_ > 0 && window_ > static_cast<long>(start_) &&
          window_ % checkpoint_windows_ == 0)
        save_checkpoint();
      // One attempt at the window: the fluid moves the structural particles from y_n with the
      // nodal velocity and acceleration given, the structure answers the window-mean loads.
      const auto attempt = [&](const std::vector<double>& vel, const std::vector<double>& acc) {
        Attempt a;
        protocol::FluidAdvance adv;
        adv.window = static_cast<std::uint64_t>(window_);
        mapping_->particle_kinematics(state_.displacement, vel, acc, adv.displacement, adv.velocity,
                                      adv.acceleration);
        auto t0 = Clock::now();
        send("fluid", protocol::encode(adv));
        a.fr = protocol::decode_fluid_result(expect("fluid", MessageType::FluidResult), np);
        a.rt_fluid = since(t0);
        FSI_CHECK(a.fr.window == adv.window, "FluidResult for window " << a.fr.window << ", expected "
                                                                       << adv.window);
        a.loads = mapping_->nodal_loads(a.fr.mean_pressure, follower ? &state_.displacement : nullptr);
        protocol::StructureAdvance sa;
        sa.window = adv.window;
        sa.dt_s = dt_s;
        sa.loads.assign(a.loads.data(), a.loads.data() + a.loads.size());
        t0 = Clock::now();
        send("structure", protocol::encode(sa));
        a.next = protocol::decode_structure_result(expect("structure", MessageType::StructureResult), nn);
        a.rt_structure = since(t0);
        FSI_CHECK(a.next.window == adv.window + 1, "StructureResult for window " << a.next.window
                                                       << ", expected " << adv.window + 1);
        return a;
      };
      Attempt at;
      int iterations = 1;
      double residual = 0.0;
      double latency = 0.0, fluid_s = 0.0, structure_s = 0.0;
      const auto account = [&](const Attempt& a) {
        latency += (a.rt_fluid - a.fr.compute_s) + (a.rt_structure - a.next.compute_s);
        fluid_s += a.fr.compute_s;
        structure_s += a.next.compute_s;
      };
      if (!implicit) {
        at = attempt(state_.velocity, state_.acceleration);
        account(at);
      } else {
        // Fixed-point iterations on the end-of-window displacement y_{n+1}, accelerated by
        // coupling.acceleration (coupler/acceleration.hpp); the fluid moves the particles
        // linearly from y_n to the iterate over the window (velocity (y - y_n) / dt_s, no
        // acceleration). The first iterate: coupling.predictor (common/case.hpp).
        const std::size_t m = 3 * nn;
        std::vector<double> y(m), zero(m, 0.0), vel(m), r(m);
        const bool secant = scene_.coupling.predictor == "secant" && !prev_displacement_.empty();
        for (std::size_t i = 0; i < m; ++i)
          y[i] = secant ? 2.0 * state_.displacement[i] - prev_displacement_[i]
                        : state_.displacement[i] + dt_s * state_.velocity[i];
        acceleration_->start_window();
        for (iterations = 1;; ++iterations) {
          if (iterations > 1)
            for (const char* peer : {"fluid", "structure"})
              send(peer, protocol::encode_frame(MessageType::Rewind, static_cast<std::uint64_t>(window_), ""));
          for (std::size_t i = 0; i < m; ++i) vel[i] = (y[i] - state_.displacement[i]) / dt_s;
          at = attempt(vel, zero);
          account(at);
          double rr = 0.0, hh = 0.0;
          for (std::size_t i = 0; i < m; ++i) {
            r[i] = at.next.displacement[i] - y[i];
            rr += r[i] * r[i];
            hh += at.next.displacement[i] * at.next.displacement[i];
          }
          // |H(x) - x| / |H(x)|; where H(x) is exactly zero (a structure unloaded and at rest),
          // r = -x: relative to the iterate instead, the residual's whole size, 1 (it used to
          // print sqrt(rr / 1e-300), ~1e148). Both zero: rr = 0, converged.
          residual = std::sqrt(rr / std::max(hh > 0.0 ? hh : rr, 1e-300));
          const auto& pm = at.fr.mean_pressure;
          out_->record(passes_, time_at(window_ + 1),
                       {double(window_), double(iterations), residual,
                        pm.empty() ? 0.0 : *std::max_element(pm.begin(), pm.end())});
          if (residual <= scene_.coupling.tolerance || rr == 0.0) break;
          if (iterations >= scene_.coupling.max_iterations) {
            ++unconverged_;
            break;
          }
          acceleration_->next(y, at.next.displacement);
        }
        iterations_total_ += iterations;
        iterations_max_ = std::max(iterations_max_, iterations);
      }
      const Eigen::VectorXd& loads = at.loads;
      const auto& fr = at.fr;
      auto next = std::move(at.next);
      const Vec2 f_fluid = mapping_->fluid_force(fr.mean_pressure, follower ? &state_.displacement : nullptr);
      Vec2 f_struct = Vec2::Zero();
      for (std::size_t i = 0; i < nn; ++i) f_struct += Vec2(loads[3 * i], loads[3 * i + 1]);
      // Work of the interface loads on the structure's displacement increment, paired as the
      // structure holds its load (StructureHello::window_load). "linear": the mean of the
      // window's and the previous window's loads, as Newmark's average-acceleration rule makes
      // the beam's energy change exactly (F_n + F_n+1) / 2 . du minus damping; F_n+1 . du alone is
      // then biased when the load chatters from window to window (measured: -2660 J/m over the
      // paper's ten periods against 2.6 J/m of beam energy). "constant": F_n+1 . du.
      const bool held = structure_hello_->window_load == WindowLoad::Constant;
      for (std::size_t i = 0; i < 3 * nn; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        const double f = held ? loads[k] : 0.5 * (prev_loads_[k] + loads[k]);
        work_ += f * (next.displacement[i] - state_.displacement[i]);
        // The same with the window's own load, as the fluid applies it while it moves the wall
        // linearly over the window: F_n+1 . du. work_ - work_window_ is what Newmark's half-window
        // lag of the load makes at the interface (O(window), so it grows with coupling.k).
        work_window_ += loads[k] * (next.displacement[i] - state_.displacement[i]);
      }
      prev_loads_ = loads;
      prev_displacement_ = std::move(state_.displacement);
      state_ = std::move(next);
      exchange_ += latency;
      fluid_total_ += fluid_s;
      structure_total_ += structure_s;
      const double t = time_at(window_ + 1);
      out_->record(series_, t,
                   {f_fluid.x(), f_fluid.y(), f_struct.x(), f_struct.y(), fr.force_x, fr.force_y,
                    work_, work_window_, latency, fluid_s, structure_s, state_.energy_j, double(iterations), residual});
      if ((window_ + 1) % every_windows == 0) out_->flush();
      summary_.steps = (window_ + 1) * scene_.coupling.k;
      summary_.simulated_time_s = t;
      if (since(last_progress) >= (tty ? 0.5 : 10.0) || window_ + 1 == windows_) {
        last_progress = Clock::now();
        const double frac = double(window_ + 1) / double(windows_);
        const double el = since(t_run);
        // Rates and ETA from this run's own windows (a resumed run started at start_).
        const double done = double(window_ + 1 - static_cast<long>(start_)) / double(windows_ - static_cast<long>(start_));
        char line[160];
        std::snprintf(line, sizeof line,
                      "[coupler] t = %.4f s of %.4f s (%5.1f%%), %.0f fluid steps/s, ETA %s",
                      t, scene_.time.end_s, 100.0 * frac,
                      double((window_ + 1 - static_cast<long>(start_)) * scene_.coupling.k) / std::max(el, 1e-9),
                      hms(el * (1.0 - done) / std::max(done, 1e-12)).c_str());
        std::cerr << (tty ? "\r" : "") << line << (tty ? "" : "\n") << std::flush;
      }
    }
    if (tty) std::cerr << "\n";
    summary_.module_wall_s = {{"fluid", fluid_total_}, {"structure", structure_total_},
                              {"exchange", exchange_}};
    summary_.figures["interface_work_j"] = work_;
    if (implicit) {
      const double done = static_cast<double>(windows_ - static_cast<long>(start_));
      summary_.figures["iterations_mean"] = static_cast<double>(iterations_total_) / std::max(1.0, done);
      summary_.figures["iterations_max"] = iterations_max_;
      summary_.figures["unconverged_windows"] = static_cast<double>(unconverged_);
      if (unconverged_ > 0)
        std::cerr << "[coupler] warning: " << unconverged_ << " windows stopped at coupling.max_iterations = "
                  << scene_.coupling.max_iterations << " above coupling.tolerance" << std::endl;
    }
    out_->flush();
  }

  void finish() {
    for (const char* peer : {"fluid", "structure"})
      send(peer, protocol::encode_reason(MessageType::Stop, window_, protocol::kStopCompleted));
    if (!procs_.wait_all(60.0)) FSI_FAIL("participants did not exit within 60 s after Stop");
    FSI_CHECK(procs_.all_succeeded(), "a participant failed at the end: "
                                          << join(procs_.exit_report()));
    if (start_ > 0) {  // a resumed run: its cost is the launches' wall up to the checkpoint and this one
      summary_.figures["resumed_at_window"] = static_cast<double>(start_);
      summary_.figures["wall_time_this_launch_s"] = since(wall0_);
    }
    summary_.complete(summary_path_, wall_before_ + since(wall0_));
    std::cout << "[coupler] completed " << windows_ << " windows in " << summary_.wall_time_s
              << " s wall; results in " << o_.out_dir << std::endl;
  }

  void fail(const std::string& why) {
    std::cerr << "\n[coupler] error: " << why << std::endl;
    // Ask politely, then make sure: everyone is gone within about 4 s.
    for (const char* peer : {"fluid", "structure"}) {
      if (rejected_) break;  // a Reject already told them
      try {
        hub_.send(peer, protocol::encode_reason(MessageType::Stop, window_, protocol::stop_on_error(why)));
      } catch (...) {
      }
    }
    if (!procs_.wait_all(2.0)) procs_.terminate_all(2.0);
    try {
      if (out_) out_->flush();
    } catch (...) {
    }
    summary_.fail(summary_path_,
                  why + " [at t = " + std::to_string(summary_.simulated_time_s) + " s, window " +
                      std::to_string(window_) + "; " + join(procs_.exit_report()) + "]",
                  since(wall0_));
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s;
  }

  const Case& scene_;
  const CoupledRunOptions& o_;
  Clock::time_point wall0_ = Clock::now();
  double wall_before_ = 0.0;  ///< wall time of earlier launches up to the resumed checkpoint [s]
  transport::Hub hub_;
  ProcessGroup procs_;
  RunSummary summary_;
  std::string summary_path_, structure_name_;
  std::unique_ptr<protocol::FluidHello> fluid_hello_;
  std::unique_ptr<protocol::StructureHello> structure_hello_;
  std::unique_ptr<InterfaceMapping> mapping_;
  std::unique_ptr<ResultsFile> out_;
  protocol::StructureResult state_;
  long windows_ = 0, window_ = 0;
  std::uint64_t start_ = 0;       ///< first window of this run (> 0: resumed)
  long checkpoint_windows_ = 0;   ///< windows between checkpoints (0: none)
  double work_ = 0.0, exchange_ = 0.0, fluid_total_ = 0.0, structure_total_ = 0.0;
  double work_window_ = 0.0;  ///< the interface work with each window's own load (see loop())
  Eigen::VectorXd prev_loads_;  ///< the previous window's nodal loads (work_)
  std::vector<double> prev_displacement_;  ///< y_(n-1), the implicit "secant" predictor's (empty: none yet)
  long iterations_total_ = 0, unconverged_ = 0;  ///< implicit scheme
  std::unique_ptr<FixedPointAcceleration> acceleration_;  ///< implicit scheme
  int iterations_max_ = 0;
  int series_ = -1;  ///< the "interface" probe of coupling.h5
  int passes_ = -1;  ///< its "passes" probe (implicit scheme)
  struct Attempt {
    protocol::FluidResult fr;
    Eigen::VectorXd loads;
    protocol::StructureResult next;
    double rt_fluid = 0.0, rt_structure = 0.0;
  };
  bool rejected_ = false;
};

}  // namespace

int run_weak_coupling(const Case& scene, const CoupledRunOptions& options) {
  return Session(scene, options).run();
}

}  // namespace fsi::coupling
