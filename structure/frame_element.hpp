#pragma once
// The 2D Euler-Bernoulli frame element: two nodes, 3 DOFs per node (u, v, theta), linear axial
// and Hermite-cubic transverse interpolation. Local DOF order: (u1, v1, theta1, u2, v2, theta2)
// with u along the element axis (node 1 -> node 2), v along the axis rotated +90 degrees and
// theta counter-clockwise. Global DOF order is the same with (x, y, theta).
// Source: Przemieniecki, Theory of Matrix Structural Analysis (1968), Sec. 5.4 and 11.3;
// Cook et al., Concepts and Applications of FEA, 4th ed., Sec. 2.4, 11.3.
// Units: SI; per unit of out-of-plane width when EA, EI, rhoA are per metre.

#include <Eigen/Core>

namespace fsi::structure {

using Vec2 = Eigen::Vector2d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Section and material of a prismatic member.
struct FrameSection {
  double ea_n = 0.0;       ///< axial rigidity E A [N]
  double ei_n_m2 = 0.0;    ///< bending rigidity E I [N m^2]
  double rho_a_kg_m = 0.0; ///< mass per length rho A [kg/m]
};

/// Local stiffness [N/m, N, N m] of an element of length `length_m`: EA/L axial bar plus the
/// exact Euler-Bernoulli bending stiffness (12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L).
Mat6 local_stiffness(double length_m, const FrameSection& section);

/// Local consistent mass [kg, kg m, kg m^2]: rhoAL/6 [2 1; 1 2] axially and
/// rhoAL/420 [156 22L 54 -13L; ...] transversely (rotary inertia neglected).
Mat6 local_consistent_mass(double length_m, const FrameSection& section);

/// Rotation T with local = T * global for an element whose axis has direction
/// (cos, sin) = (c, s); global matrices are T^T K_local T.
Mat6 rotation(double c, double s);

/// Consistent nodal loads (local coordinates) of a transverse line load [N/m] varying linearly
/// from q_start at node 1 to q_end at node 2, acting along local +v: the integral of the Hermite
/// shape functions times q. Returns (0, F1, M1, 0, F2, M2) with
///   F1 = L (7 q1 + 3 q2) / 20,   M1 =  L^2 (3 q1 + 2 q2) / 60,
///   F2 = L (3 q1 + 7 q2) / 20,   M2 = -L^2 (2 q1 + 3 q2) / 60.
/// Uniform q gives (qL/2, qL^2/12, qL/2, -qL^2/12); F1 + F2 = L (q1 + q2) / 2 exactly.
Vec6 consistent_line_load(double length_m, double q_start_n_m, double q_end_n_m);

/// Consistent nodal loads (global coordinates: Fx, Fy, Mz at a, then at b) [N, N, N m] of a
/// distributed force per length w [N/m] (a global vector, e.g. p * width * normal, or rho A g)
/// varying linearly from w_start at point a to w_end at point b along the straight element a-b.
/// The axial component uses the linear shape functions (L (2 w1 + w2)/6, L (w1 + 2 w2)/6),
/// the transverse one consistent_line_load(). The force sum equals L (w_start + w_end) / 2.
Vec6 consistent_line_load_global(const Vec2& a, const Vec2& b, const Vec2& w_start,
                                 const Vec2& w_end);

}  // namespace fsi::structure
