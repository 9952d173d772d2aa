#include "skein/core/flight_plan_check.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <tuple>

#include "skein/core/reference.h"
#include "skein/core/vec3.h"

namespace skein::core {
namespace {

using Kind = FlightViolation::Kind;

std::string Format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

/// Decimals to print a value and the limit it breaks with: 2, or more until the two differ, so a
/// breach never reads "0.20 m (minimum 0.20 m)".
int Decimals(double value, double limit) {
  int d = 2;
  while (d < 6 && Format("%.*f", d, value) == Format("%.*f", d, limit)) ++d;
  return d;
}

/// Keeps the earlier of `best` and `candidate` (ties: the one found first).
void KeepEarliest(std::optional<FlightViolation>& best, FlightViolation candidate) {
  if (!best || candidate.time_s < best->time_s) best = std::move(candidate);
}

void Validate(const std::vector<FlightPath>& paths) {
  for (const FlightPath& path : paths) {
    const std::string who = "CheckFlightPlan: UAV " + std::to_string(path.uav_id);
    if (path.samples.empty()) throw std::invalid_argument(who + " has no samples");
    for (std::size_t k = 0; k < path.samples.size(); ++k) {
      const PathSample& s = path.samples[k];
      if (!std::isfinite(s.time_s) || !std::isfinite(s.pos_m[0]) || !std::isfinite(s.pos_m[1]) ||
          !std::isfinite(s.pos_m[2])) {
        throw std::invalid_argument(who + ": sample " + std::to_string(k) + " is not finite");
      }
      if (k > 0 && !(s.time_s > path.samples[k - 1].time_s)) {
        throw std::invalid_argument(who + ": sample times must increase strictly (sample " +
                                    std::to_string(k) + ")");
      }
    }
  }
  for (std::size_t p = 1; p < paths.size(); ++p) {
    const auto& a = paths[0].samples;
    const auto& b = paths[p].samples;
    bool same = a.size() == b.size();
    for (std::size_t k = 0; same && k < a.size(); ++k) {
      same = std::abs(a[k].time_s - b[k].time_s) <= 1e-9 * std::max(1.0, std::abs(a[k].time_s));
    }
    if (!same) {
      throw std::invalid_argument("CheckFlightPlan: UAV " + std::to_string(paths[p].uav_id) +
                                  " is not sampled at the same times as UAV " +
                                  std::to_string(paths[0].uav_id));
    }
  }
}

std::optional<FlightViolation> FirstGeofence(const std::vector<FlightPath>& paths,
                                             const RoomBox& box) {
  static const char kAxis[] = {'x', 'y', 'z'};
  std::optional<FlightViolation> best;
  for (const FlightPath& path : paths) {
    bool found = false;
    for (const PathSample& s : path.samples) {
      if (found || (best && s.time_s >= best->time_s)) break;
      for (int a = 0; a < 3; ++a) {
        const double x = s.pos_m[a];
        const bool low = x < box.min_m[a];
        if (!low && !(x > box.max_m[a])) continue;
        FlightViolation v;
        v.kind = Kind::kGeofence;
        v.uav_id = path.uav_id;
        v.time_s = s.time_s;
        v.axis = a;
        v.value = x;
        v.limit = low ? box.min_m[a] : box.max_m[a];
        const int d = Decimals(x, v.limit);
        v.message = Format("UAV %d leaves the geofence at t = %.2f s (%c = %.*f m %c %.*f m)",
                           path.uav_id, s.time_s, kAxis[a], d, x, low ? '<' : '>', d, v.limit);
        KeepEarliest(best, std::move(v));
        found = true;
        break;
      }
    }
  }
  return best;
}

Vec3 SegmentVelocity(const std::vector<PathSample>& s, std::size_t k) {
  const Vec3 d = Sub(s[k + 1].pos_m, s[k].pos_m);
  const double dt = s[k + 1].time_s - s[k].time_s;
  return {d[0] / dt, d[1] / dt, d[2] / dt};
}

std::optional<FlightViolation> FirstSpeed(const std::vector<FlightPath>& paths, double v_max) {
  std::optional<FlightViolation> best;
  for (const FlightPath& path : paths) {
    const auto& s = path.samples;
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      if (best && s[k].time_s >= best->time_s) break;
      const double speed = Norm(SegmentVelocity(s, k));
      if (!(speed > v_max)) continue;
      FlightViolation v;
      v.kind = Kind::kVelocity;
      v.uav_id = path.uav_id;
      v.time_s = s[k].time_s;
      v.value = speed;
      v.limit = v_max;
      const int d = Decimals(speed, v_max);
      v.message = Format("UAV %d flies at %.*f m/s at t = %.2f s (maximum %.*f m/s)", path.uav_id,
                         d, speed, s[k].time_s, d, v_max);
      KeepEarliest(best, std::move(v));
      break;
    }
  }
  return best;
}

std::optional<FlightViolation> FirstAcceleration(const std::vector<FlightPath>& paths,
                                                 double a_max) {
  std::optional<FlightViolation> best;
  for (const FlightPath& path : paths) {
    const auto& s = path.samples;
    for (std::size_t k = 1; k + 1 < s.size(); ++k) {
      if (best && s[k].time_s >= best->time_s) break;
      const Vec3 dv = Sub(SegmentVelocity(s, k), SegmentVelocity(s, k - 1));
      const double half_span = 0.5 * (s[k + 1].time_s - s[k - 1].time_s);
      const double accel = Norm(dv) / half_span;
      if (!(accel > a_max)) continue;
      FlightViolation v;
      v.kind = Kind::kAcceleration;
      v.uav_id = path.uav_id;
      v.time_s = s[k].time_s;
      v.value = accel;
      v.limit = a_max;
      const int d = Decimals(accel, a_max);
      v.message = Format("UAV %d accelerates at %.*f m/s^2 at t = %.2f s (maximum %.*f m/s^2)",
                         path.uav_id, d, accel, s[k].time_s, d, a_max);
      KeepEarliest(best, std::move(v));
      break;
    }
  }
  return best;
}

std::optional<FlightViolation> FirstSeparation(const std::vector<FlightPath>& paths,
                                               double min_sep) {
  if (paths.size() < 2) return std::nullopt;
  const std::size_t num_samples = paths[0].samples.size();
  for (std::size_t k = 0; k < num_samples; ++k) {
    std::optional<FlightViolation> best;
    for (std::size_t a = 0; a < paths.size(); ++a) {
      for (std::size_t b = a + 1; b < paths.size(); ++b) {
        const auto& sa = paths[a].samples;
        const auto& sb = paths[b].samples;
        // Relative position over interval [t_k, t_{k+1}]: r(u) = r0 + u dr, u in [0, 1]; a single
        // last sample is its own interval.
        const Vec3 r0 = Sub(sb[k].pos_m, sa[k].pos_m);
        double u = 0.0;
        double dist = Norm(r0);
        if (k + 1 < num_samples) {
          const Vec3 dr = Sub(Sub(sb[k + 1].pos_m, sa[k + 1].pos_m), r0);
          const double dr2 = Dot(dr, dr);
          if (dr2 > 0.0) u = std::clamp(-Dot(r0, dr) / dr2, 0.0, 1.0);
          const Vec3 r = {r0[0] + u * dr[0], r0[1] + u * dr[1], r0[2] + u * dr[2]};
          dist = Norm(r);
        }
        if (!(dist < min_sep)) continue;
        const double t = k + 1 < num_samples ? sa[k].time_s + u * (sa[k + 1].time_s - sa[k].time_s)
                                             : sa[k].time_s;
        int i = paths[a].uav_id, j = paths[b].uav_id;
        if (i > j) std::swap(i, j);
        FlightViolation v;
        v.kind = Kind::kSeparation;
        v.uav_id = i;
        v.other_uav_id = j;
        v.time_s = t;
        v.value = dist;
        v.limit = min_sep;
        const int d = Decimals(dist, min_sep);
        v.message = Format("UAVs %d and %d are %.*f m apart at t = %.2f s (minimum %.*f m)", i, j,
                           d, dist, t, d, min_sep);
        KeepEarliest(best, std::move(v));
      }
    }
    if (best) return best;
  }
  return std::nullopt;
}

}  // namespace

std::vector<FlightViolation> CheckFlightPlan(const std::vector<FlightPath>& paths,
                                             const FlightLimits& limits) {
  Validate(paths);
  std::vector<FlightViolation> out;
  auto add = [&](std::optional<FlightViolation> v) {
    if (v) out.push_back(std::move(*v));
  };
  if (limits.geofence) add(FirstGeofence(paths, *limits.geofence));
  if (limits.v_max_mps > 0.0) add(FirstSpeed(paths, limits.v_max_mps));
  if (limits.a_max_mps2 > 0.0) add(FirstAcceleration(paths, limits.a_max_mps2));
  if (limits.min_separation_m > 0.0) add(FirstSeparation(paths, limits.min_separation_m));
  std::stable_sort(out.begin(), out.end(), [](const FlightViolation& a, const FlightViolation& b) {
    return std::tie(a.time_s, a.kind) < std::tie(b.time_s, b.kind);
  });
  return out;
}

std::optional<FlightViolation> FindFirstViolation(const std::vector<FlightPath>& paths,
                                                  const FlightLimits& limits) {
  std::vector<FlightViolation> all = CheckFlightPlan(paths, limits);
  if (all.empty()) return std::nullopt;
  return std::move(all.front());
}

std::vector<FlightPath> SampleReferencePaths(const SwarmSpec& spec, std::int64_t num_steps,
                                             double scale, const Vec3& origin_m) {
  if (num_steps < 0) throw std::invalid_argument("SampleReferencePaths: num_steps must be >= 0");
  const ReferenceModel model(spec);
  std::vector<FlightPath> paths(static_cast<std::size_t>(spec.num_agents));
  std::vector<Reference> refs;
  for (int i = 0; i < spec.num_agents; ++i) {
    paths[static_cast<std::size_t>(i)].uav_id = i + 1;
    paths[static_cast<std::size_t>(i)].samples.reserve(static_cast<std::size_t>(num_steps) + 1);
  }
  for (std::int64_t k = 0; k <= num_steps; ++k) {
    model.FillAll(k, &refs);
    const double t = static_cast<double>(k) * spec.sigma_s;
    for (int i = 0; i < spec.num_agents; ++i) {
      const Vec3& p = refs[static_cast<std::size_t>(i)].pos;
      paths[static_cast<std::size_t>(i)].samples.push_back(
          {t,
           {origin_m[0] + scale * p[0], origin_m[1] + scale * p[1], origin_m[2] + scale * p[2]}});
    }
  }
  return paths;
}

}  // namespace skein::core
