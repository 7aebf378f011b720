#pragma once
// How a structural solver holds the load of one coupling window over its step
// (structure.window_load), shared by the structure solvers, the protocol's StructureHello and
// the coupler, which pairs its interface work to what the structure announces.

#include <optional>
#include <string_view>

namespace fsi {

/// Linear: the load goes linearly from the previous window's to this one's across the step (the
/// trapezoidal rule of average-acceleration Newmark), so the beams' energy changes by
/// (F_n + F_n+1) / 2 . du, and a window-mean load acts half a window late. Constant: this load
/// acts over the whole step, as the fluid applied it over the window (the paper's Eq. 1 mean, a
/// midpoint rule), so the energy changes by F_n+1 . du.
enum class WindowLoad { Linear, Constant };

inline const char* to_string(WindowLoad w) { return w == WindowLoad::Linear ? "linear" : "constant"; }

/// The WindowLoad named `s` ("linear" | "constant"), or nothing.
inline std::optional<WindowLoad> window_load_from_string(std::string_view s) {
  if (s == "linear") return WindowLoad::Linear;
  if (s == "constant") return WindowLoad::Constant;
  return std::nullopt;
}

/// Where in a step of length dt_s ending at t_n+1 a load given as a function of time is sampled
/// for this solver: t_n+1 minus the returned lag. A held load (Constant) stands for the whole
/// step, so it is sampled at the step's middle; a linear one reaches its value at the step's end.
/// The structure-only loop and the coupled participant both sample the beams' own loads so.
inline double load_sample_lag(WindowLoad w, double dt_s) { return w == WindowLoad::Constant ? 0.5 * dt_s : 0.0; }

}  // namespace fsi
