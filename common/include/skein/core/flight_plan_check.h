#pragma once
/// @file
/// Checks of planned flight paths before anything is sent to a UAV: geofence (room box), speed,
/// acceleration and pairwise minimum separation, each reported as the first violation in time.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skein/core/swarm_spec.h"

namespace skein::core {

/// One sample of a planned path: the position at a time.
struct PathSample {
  double time_s = 0.0;
  Vec3 pos_m{};
};

/// The planned path of one UAV, samples in strictly increasing time.
struct FlightPath {
  int uav_id = 0;  ///< the id to report (1-based, as in the config files)
  std::vector<PathSample> samples;
};

/// An axis-aligned box in the world frame, inclusive [m].
struct RoomBox {
  Vec3 min_m = {0, 0, 0};
  Vec3 max_m = {0, 0, 0};
};

/// What a flight plan must respect. An absent geofence or a limit <= 0 is not checked.
struct FlightLimits {
  std::optional<RoomBox> geofence;  ///< the room the UAVs must stay in
  double v_max_mps = 0.0;           ///< speed limit [m/s]
  double a_max_mps2 = 0.0;          ///< acceleration limit [m/s^2]
  double min_separation_m = 0.0;    ///< minimum distance between any two UAVs [m]
};

/// The first breach of one limit.
struct FlightViolation {
  enum class Kind { kGeofence, kVelocity, kAcceleration, kSeparation };
  Kind kind = Kind::kGeofence;
  int uav_id = 0;
  int other_uav_id = 0;  ///< kSeparation: the second UAV (uav_id < other_uav_id); else 0
  double time_s = 0.0;
  int axis = -1;        ///< kGeofence: 0, 1, 2 for x, y, z; else -1
  double value = 0.0;   ///< coordinate [m], speed [m/s], acceleration [m/s^2] or distance [m]
  double limit = 0.0;   ///< the bound it breaks, same unit
  std::string message;  ///< e.g. "UAV 3 leaves the geofence at t = 4.20 s (x = 2.31 m > 2.00 m)"
};

/// Every kind's first violation over all UAVs (at most one per kind), sorted by time (then kind).
/// Empty: the plan passes.
///
/// How each kind is measured (paths are taken as linear between samples):
/// - geofence: every sample inside [room_min, room_max] per axis (a box is convex, so the linear
///   path between two inside samples stays inside). Reported at the first sample outside, with
///   the coordinate and the face it crosses.
/// - velocity: |p_{k+1} - p_k| / (t_{k+1} - t_k), the speed of segment k, reported at t_k.
/// - acceleration: the second difference (v_k - v_{k-1}) / ((t_{k+1} - t_{k-1}) / 2) of the
///   segment velocities, its norm reported at t_k (for uniform samples, (p_{k+1} - 2 p_k +
///   p_{k-1}) / dt^2). The path starts and ends at the speed of its first and last segment.
/// - separation: for every pair and every interval, the closest approach of the two linear
///   segments (exact: the distance is the norm of a linear function of time). Reported at the
///   closest approach within the first interval that comes below the minimum, with its distance.
/// Cost O(N T) for the single-UAV checks and O(N^2 T) for separation: fine for N <= 64 and the
/// thousands of samples of a mission (64 UAVs x 3000 samples: 6e6 segment pairs).
/// @throws std::invalid_argument if a path has non-increasing times or non-finite values, or the
/// paths are not all sampled at the same times (separation compares them sample by sample).
std::vector<FlightViolation> CheckFlightPlan(const std::vector<FlightPath>& paths,
                                             const FlightLimits& limits);

/// The earliest of CheckFlightPlan's violations, or nullopt if the plan passes.
std::optional<FlightViolation> FindFirstViolation(const std::vector<FlightPath>& paths,
                                                  const FlightLimits& limits);

/// The planned path of every agent: p_i(k) = origin + scale r_i(k) at t = k sigma for
/// k = 0..num_steps, with r_i = f_i + h_i the reference of the scenario (skein/core/reference.h).
/// This is how a ground station maps the paper's formation into a room (the paper scales by 1/20).
std::vector<FlightPath> SampleReferencePaths(const SwarmSpec& spec, std::int64_t num_steps,
                                             double scale, const Vec3& origin_m);

}  // namespace skein::core
