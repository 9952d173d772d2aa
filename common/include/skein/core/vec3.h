#pragma once
/// @file
/// Vec3 arithmetic shared by the planners, checks and loaders: component-wise, left to right, so
/// every caller gets the same bits as the expressions written out.

#include <cmath>

#include "skein/core/swarm_spec.h"

namespace skein::core {

inline Vec3 Add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 Sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 Scale(const Vec3& a, double k) { return {a[0] * k, a[1] * k, a[2] * k}; }
inline double Dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double Norm(const Vec3& v) { return std::sqrt(Dot(v, v)); }
/// |a - b| by std::hypot (no overflow for large components).
inline double Distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

}  // namespace skein::core
