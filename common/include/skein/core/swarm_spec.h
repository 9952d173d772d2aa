#pragma once
/// @file
/// The plain description of a swarm scenario (agents, gains, topology, link and delay models,
/// formation, deployment). Pure data with in-class defaults; parsed from YAML by skein/config.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace skein::core {

/// A 3-vector in the world frame W (x, y, z), metres or metres per second as named.
using Vec3 = std::array<double, 3>;

/// Feedback gains K = [k1, k2] applied per axis (paper: K = I_3 (x) [k1, k2]).
/// k1 multiplies the position error [1/s^2], k2 the velocity error [1/s].
struct Gains {
  double k1 = 0.08;
  double k2 = 0.13;
};

/// An undirected, reciprocal base-graph link between agents i and j (0-based, i != j).
struct Edge {
  int i = 0;
  int j = 0;
};

/// How each undirected link survives from step to step.
struct LinkModelSpec {
  enum class Kind { kBernoulli, kGilbertElliott };
  Kind kind = Kind::kBernoulli;
  /// Bernoulli: probability that a link is alive at a step, independently per link and step.
  double p = 1.0;
  /// Gilbert–Elliott: a two-state (good/bad) Markov chain per link. Survival probability in each
  /// state, and the per-step transition probabilities good->bad and bad->good.
  double p_good = 1.0;
  double p_bad = 0.0;
  double good_to_bad = 0.0;
  double bad_to_good = 1.0;
};

/// One delay law, in steps: either a fixed T, or uniform on {0..tau_m} drawn every step.
struct DelaySpec {
  enum class Kind { kFixed, kUniform };
  Kind kind = Kind::kFixed;
  int steps = 0;  ///< T for kFixed, 0 <= T <= tau_m.
};

/// A per-directed-link override of the channel delay law (from -> to, 0-based).
struct ChannelDelayOverride {
  int from = 0;
  int to = 0;
  DelaySpec delay;
};

/// Internal delays (per agent, tau_ii) and channel delays (per directed link, tau_ji).
struct DelayModelSpec {
  double t_m_s = 0.0;  ///< delay bound t_m [s]; tau_m = ceil(t_m / sigma).
  DelaySpec internal_default;
  std::vector<std::optional<DelaySpec>> internal_per_agent;  ///< size N or empty
  DelaySpec channel_default;
  std::vector<ChannelDelayOverride> channel_per_link;
};

/// The desired time-varying formation f_i(t) (position and velocity per axis).
struct FormationSpec {
  enum class Kind {
    kCirclePrinted,     ///< the paper's circle, velocity as a backward difference (as printed)
    kCircleConsistent,  ///< the same circle with f_x(t+1) = f_x(t) + sigma f_v(t) (default)
    kLine,              ///< agents on a line: f_i = i * spacing * direction, static
    kOffsets,           ///< explicit static offsets per agent
  };
  Kind kind = Kind::kCircleConsistent;
  double radius_m = 1.0;       ///< circle radius (paper: 5 sigma = 1 m)
  int period_steps = 48;       ///< steps per revolution (paper: omega = pi/24 per step)
  double spacing_m = 1.0;      ///< line spacing
  Vec3 direction = {1, 0, 0};  ///< line direction (normalised on load)
  std::vector<Vec3> offsets;   ///< kOffsets: one per agent [m]
};

/// How h_i(t) moves along its straight line (skein/core/motion_profile.h).
enum class MotionProfileKind {
  kConstantVelocity,  ///< the paper's line: constant velocity, then hold (default)
  kMinJerk,           ///< rest to rest, s(tau) = D (10 tau^3 - 15 tau^4 + 6 tau^5)
  kTrapezoid,         ///< rest to rest: constant acceleration, cruise, constant deceleration
};

/// A deployment trajectory h_i(t) (paper Section III-C, Eq. 21): a straight line from `start` that
/// reaches `target` and then holds there.
struct TrajectorySpec {
  Vec3 start = {0, 0, 0};     ///< [m]
  Vec3 target = {0, 0, 0};    ///< [m]
  Vec3 velocity = {0, 0, 0};  ///< [m/s]; kConstantVelocity: must point from start to target (or
                              ///< be zero). Smooth profiles ignore it (the planner writes the peak
                              ///< velocity here, for reports).
  MotionProfileKind profile = MotionProfileKind::kConstantVelocity;
  /// Smooth profiles: the arrival step K >= 1 (duration K sigma); ignored by kConstantVelocity.
  std::int64_t duration_steps = 0;
  /// kTrapezoid: the ramp acceleration [m/s^2], > 0; the cruise speed follows from the distance
  /// and the duration. Ignored by the other profiles.
  double accel_mps2 = 0.0;
};

/// The motion profile of a deployment plan and its limits. A limit of 0 means "none".
struct MotionProfileSpec {
  MotionProfileKind kind = MotionProfileKind::kConstantVelocity;
  double v_max_mps = 0.0;   ///< speed limit along the line [m/s]; 0: none
  double a_max_mps2 = 0.0;  ///< acceleration limit [m/s^2]; 0: none (required by kTrapezoid)
};

/// One sub-formation of case 2 (paper Section III-C): its UAVs share one trajectory h (h_i = h_j)
/// to the target area's centre, and fly the group's formation offsets f_i around it, so that
/// UAV i ends at O_i = area + f_i.
struct DeploymentGroup {
  std::vector<int> agents;    ///< 0-based agent indices, distinct
  Vec3 area = {0, 0, 0};      ///< the target area's centre, where h ends [m]
  std::vector<Vec3> offsets;  ///< f_i per member, in `agents` order [m]
  std::optional<Vec3> start;  ///< where h starts [m]; default: see DeploymentPlanSpec::starts
};

/// A deployment mission as a user writes it (`deployment_plan:` in the scenario file); the planner
/// (skein/core/deployment_plan.h) turns it into per-agent trajectories h_i and offsets f_i.
struct DeploymentPlanSpec {
  enum class Case {
    kIndependent,    ///< case 1: each UAV to its own target, f_i = 0
    kSubFormations,  ///< case 2: groups share h and fly a formation within the group
  };
  Case kind = Case::kIndependent;
  /// UAV start positions, one per agent [m]; empty: the origin for every UAV (the paper's h(0)).
  std::vector<Vec3> starts;
  /// kIndependent: N targets [m]. With `assign` the planner matches UAVs to them (minimum total
  /// distance, skein/core/assignment.h); without, targets[i] is agent i's.
  std::vector<Vec3> targets;
  bool assign = true;
  std::vector<DeploymentGroup> groups;  ///< kSubFormations: every agent in exactly one group
  /// Timing: at most one of these is > 0. speed: constant_velocity only [m/s]; duration: every
  /// trajectory takes this long [s]. Neither: the fastest the limits allow (or v_max for
  /// constant_velocity).
  double speed_mps = 0.0;
  double duration_s = 0.0;
  MotionProfileSpec profile;
};

/// Initial agent states: drawn uniformly from a box by the counter-based random function, or
/// given explicitly.
struct InitialStateSpec {
  enum class Kind { kRandom, kExplicit };
  Kind kind = Kind::kRandom;
  double position_range_m = 5.0;  ///< kRandom: each position component uniform in [-r, r]
  double velocity_range_mps = 0.0;
  std::vector<Vec3> positions;   ///< kExplicit: one per agent
  std::vector<Vec3> velocities;  ///< kExplicit: one per agent, or empty for zero
};

/// Everything that defines a scenario. Agent indices are 0-based here; files use 1..N.
struct SwarmSpec {
  std::string name;
  int num_agents = 0;
  double sigma_s = 0.2;  ///< time slot sigma [s]
  Gains gains;
  std::vector<Edge> edges;
  LinkModelSpec link;
  DelayModelSpec delays;
  FormationSpec formation;
  std::vector<TrajectorySpec> deployment;  ///< empty: no deployment (h = 0); else one per agent
  /// The `deployment_plan:` this scenario was written with, if any. `deployment` and `formation`
  /// already hold its result; core::PlanDeployment(*deployment_plan, ...) recomputes the report.
  std::optional<DeploymentPlanSpec> deployment_plan;
  bool delay_compensated = false;  ///< compare delayed samples with r at the sample's own step
  InitialStateSpec initial;
  std::uint64_t seed = 1;
  std::int64_t steps = 1000;
  double divergence_threshold_m = 1.0e3;  ///< an error above this means divergence

  /// tau_m = ceil(t_m / sigma), with a 1e-9 tolerance so that 0.4 / 0.2 gives 2. Saturates at
  /// INT_MAX (and is 0 for t_m or sigma <= 0) instead of overflowing; the loader refuses anything
  /// above kMaxTauMSteps.
  int tau_m() const;
};

// ---- Input limits ------------------------------------------------------------------------------
// Every process loads the same file, and the loader refuses a scenario outside these limits, so a
// scenario that one process accepts runs in all of them (config/README.md, "Limits").

inline constexpr int kMaxAgents = 8192;     ///< num_agents (dense analyses: N x N matrices)
inline constexpr double kMinSigmaS = 1e-4;  ///< the time slot sigma [s] (10 kHz)
inline constexpr double kMaxSigmaS = 10.0;  ///< [s]
inline constexpr double kMaxAbsGain = 1e4;  ///< |k1| [1/s^2] and |k2| [1/s]
inline constexpr int kMaxTauMSteps = 32;    ///< tau_m: netem keeps 32 steps of history
inline constexpr std::int64_t kMaxSteps = 100'000'000;   ///< steps (231 days at sigma = 0.2 s)
inline constexpr double kMaxCoordinateM = 1e5;           ///< |any position component| [m] (100 km)
inline constexpr double kMaxSpeedMps = 1e3;              ///< |any velocity component|, speeds [m/s]
inline constexpr double kMaxAccelMps2 = 1e4;             ///< accelerations [m/s^2]
inline constexpr double kMaxDurationS = 1e7;             ///< a deployment duration [s] (116 days)
inline constexpr double kMaxDivergenceThresholdM = 1e5;  ///< divergence_threshold [m]
/// What one step of one agent, and of one link, costs in the outputs that grow with steps: a row
/// of skein-sim's states.csv (measured 356 bytes with full-precision numbers) or of the ground
/// station's recording (similar), and a row of links.csv / the links table. Upper estimates.
inline constexpr std::int64_t kStateRowBytes = 512;
inline constexpr std::int64_t kLinkRowBytes = 64;
/// The cap on steps * (N * kStateRowBytes + links * kLinkRowBytes): 16 GiB.
inline constexpr std::int64_t kMaxOutputBytes = std::int64_t{16} << 30;

/// ceil(t_m / sigma - 1e-9) as an integer, saturated to [0, INT_MAX]: no overflow for any finite
/// (or infinite) input.
int TauMSteps(double t_m_s, double sigma_s);

/// The bytes one step adds to the outputs: N * kStateRowBytes + 2 * edges * kLinkRowBytes
/// (links.csv has one row per edge; the recording may hold both orientations).
std::int64_t OutputBytesPerStep(const SwarmSpec& spec);

/// The largest `steps` this scenario may run: min(kMaxSteps, kMaxOutputBytes /
/// OutputBytesPerStep). A command-line override of the steps (skein-sim --steps, skein-ground
/// --steps) should be checked against it too.
std::int64_t MaxSteps(const SwarmSpec& spec);

}  // namespace skein::core
