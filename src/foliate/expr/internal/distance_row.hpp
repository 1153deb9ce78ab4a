#pragma once
// The derivative row of a signed distance, shared by the expression node and
// the distance rows of the batch evaluator (not installed).
#include "foliate/core/types.hpp"
#include "foliate/scene/signed_distance.hpp"

namespace foliate::detail {

/// Fills out[0, cols) with the derivative row of d = n · (p_b − p_a) for
/// witness points fixed in their bodies and the normal fixed in the world:
/// n · (v_b(p_b) − v_a(p_a)) pushed over every column of the frames' 6 x cols
/// blocks A and B (rows ṗ then ω of the owner frames at T_a, T_b), plus the
/// second-order term of the fixed witness points in the bias column,
/// n · (ω_b × (ω_b × r_b) − ω_a × (ω_a × r_a)).
inline void distance_row(const DistanceResult& d, const Iso3& ta, const Iso3& tb, const double* a,
                         const double* b, int cols, int velocity_col, int bias_col, double* out) {
  const Vec3& n = d.normal;
  const Vec3 ra = d.point_a - ta.translation();
  const Vec3 rb = d.point_b - tb.translation();
  const Vec3 ca = ra.cross(n);  // ω · (r × n) = n · (ω × r)
  const Vec3 cb = rb.cross(n);
  const double* a0 = a;
  const double* a1 = a + cols;
  const double* a2 = a + 2 * cols;
  const double* a3 = a + 3 * cols;
  const double* a4 = a + 4 * cols;
  const double* a5 = a + 5 * cols;
  const double* b0 = b;
  const double* b1 = b + cols;
  const double* b2 = b + 2 * cols;
  const double* b3 = b + 3 * cols;
  const double* b4 = b + 4 * cols;
  const double* b5 = b + 5 * cols;
  for (int j = 0; j < cols; ++j) {
    out[j] = n.x() * (b0[j] - a0[j]) + n.y() * (b1[j] - a1[j]) + n.z() * (b2[j] - a2[j]) + cb.x() * b3[j] +
             cb.y() * b4[j] + cb.z() * b5[j] - ca.x() * a3[j] - ca.y() * a4[j] - ca.z() * a5[j];
  }
  const Vec3 wa(a3[velocity_col], a4[velocity_col], a5[velocity_col]);
  const Vec3 wb(b3[velocity_col], b4[velocity_col], b5[velocity_col]);
  out[bias_col] += n.dot(wb.cross(wb.cross(rb)) - wa.cross(wa.cross(ra)));
}

}  // namespace foliate::detail
