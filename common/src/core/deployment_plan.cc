#include "skein/core/deployment_plan.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/core/motion_profile.h"
#include "skein/core/vec3.h"

namespace skein::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A duration within this relative margin of the shortest allowed one is accepted (rounding).
constexpr double kDurationTolerance = 1e-9;

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

const char* ProfileName(MotionProfileKind k) {
  switch (k) {
    case MotionProfileKind::kConstantVelocity:
      return "constant_velocity";
    case MotionProfileKind::kMinJerk:
      return "min_jerk";
    case MotionProfileKind::kTrapezoid:
      return "trapezoid";
  }
  return "?";
}

struct Line {
  TrajectorySpec spec;
  double duration_s = 0.0;
  double peak_speed_mps = 0.0;
};

/// One straight-line h from `start` to `end` under the plan's timing; `who` names it in errors.
Line PlanLine(const DeploymentPlanSpec& plan, const Vec3& start, const Vec3& end, double sigma_s,
              const std::string& who) {
  const MotionProfileSpec& profile = plan.profile;
  const MotionLimits limits{profile.v_max_mps > 0.0 ? profile.v_max_mps : kInf,
                            profile.a_max_mps2 > 0.0 ? profile.a_max_mps2 : kInf};
  Line line;
  line.spec.start = start;
  line.spec.target = end;
  line.spec.profile = profile.kind;
  const Vec3 d = Sub(end, start);
  const double distance = Norm(d);
  if (distance == 0.0) {
    // Holds at the start; a smooth profile still needs a valid duration.
    if (profile.kind != MotionProfileKind::kConstantVelocity) {
      line.spec.duration_steps = 1;
      line.spec.accel_mps2 = std::isfinite(limits.a_max_mps2) ? limits.a_max_mps2 : 1.0;
    }
    return line;
  }
  // The continuous duration T, before rounding to steps.
  double t_s = 0.0;
  double t_min_s = 0.0;
  switch (profile.kind) {
    case MotionProfileKind::kConstantVelocity: {
      if (plan.speed_mps > 0.0) {
        t_s = distance / plan.speed_mps;
      } else if (plan.duration_s > 0.0) {
        t_s = plan.duration_s;
      } else if (std::isfinite(limits.v_max_mps)) {
        t_s = distance / limits.v_max_mps;
      } else {
        throw std::invalid_argument(who + ": constant_velocity needs a speed, a duration or v_max");
      }
      if (std::isfinite(limits.v_max_mps)) t_min_s = distance / limits.v_max_mps;
      break;
    }
    case MotionProfileKind::kMinJerk:
      if (std::isinf(limits.v_max_mps) && std::isinf(limits.a_max_mps2)) {
        if (!(plan.duration_s > 0.0)) {
          throw std::invalid_argument(who + ": min_jerk needs a duration, v_max or a_max");
        }
      } else {
        t_min_s = MinJerkProfile::MinDuration(distance, limits);
      }
      t_s = plan.duration_s > 0.0 ? plan.duration_s : t_min_s;
      break;
    case MotionProfileKind::kTrapezoid:
      if (std::isinf(limits.a_max_mps2)) {
        throw std::invalid_argument(who + ": trapezoid needs a_max");
      }
      t_min_s = TrapezoidProfile::MinDuration(distance, limits);
      t_s = plan.duration_s > 0.0 ? plan.duration_s : t_min_s;
      break;
  }
  if (t_s < t_min_s * (1.0 - kDurationTolerance)) {
    const std::string what = plan.speed_mps > 0.0
                                 ? "speed " + Num(plan.speed_mps) +
                                       " m/s exceeds v_max = " + Num(limits.v_max_mps) + " m/s"
                                 : "duration " + Num(t_s) + " s is too short";
    throw std::invalid_argument(who + ": " + what + " (" + Num(distance) + " m under v_max = " +
                                Num(limits.v_max_mps) + " m/s, a_max = " + Num(limits.a_max_mps2) +
                                " m/s^2 takes at least " + Num(t_min_s) + " s)");
  }
  // Whole steps, rounded up; the 1e-9 keeps 50 / 0.2 at 250.
  const double steps = std::ceil(t_s / sigma_s - kDurationTolerance);
  if (!(steps < 1e15)) throw std::invalid_argument(who + ": the duration is too long");
  const std::int64_t k = std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
  const double duration = static_cast<double>(k) * sigma_s;
  line.duration_s = duration;
  const Vec3 unit = Scale(d, 1.0 / distance);
  switch (profile.kind) {
    case MotionProfileKind::kConstantVelocity:
      // Trajectory recovers K = round(D / (|v| sigma)) = k from this velocity exactly.
      line.spec.velocity = Scale(d, 1.0 / duration);
      line.peak_speed_mps = distance / duration;
      break;
    case MotionProfileKind::kMinJerk: {
      line.spec.duration_steps = k;
      line.peak_speed_mps = MinJerkProfile(distance, duration).peak_speed_mps();
      line.spec.velocity = Scale(unit, line.peak_speed_mps);
      break;
    }
    case MotionProfileKind::kTrapezoid: {
      line.spec.duration_steps = k;
      line.spec.accel_mps2 = limits.a_max_mps2;
      line.peak_speed_mps = TrapezoidProfile(distance, duration, limits.a_max_mps2).cruise_mps();
      line.spec.velocity = Scale(unit, line.peak_speed_mps);
      break;
    }
  }
  return line;
}

std::string Uav(int i) { return "UAV " + std::to_string(i + 1); }

}  // namespace

std::string DeploymentPlan::Describe() const {
  std::string out;
  if (assignment) out += "assignment (minimum total distance):\n" + assignment->Describe() + "\n";
  char buf[256];
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const TrajectorySpec& h = trajectories[i];
    const Vec3 s = Add(h.start, offsets[i]);
    const Vec3& o = targets[i];
    std::string group;
    if (group_of[i] >= 0) group = ", group " + std::to_string(group_of[i] + 1);
    std::snprintf(buf, sizeof buf,
                  "UAV %zu: (%.2f, %.2f, %.2f) -> (%.2f, %.2f, %.2f) m%s, %s, %.2f s, peak %.2f "
                  "m/s\n",
                  i + 1, s[0], s[1], s[2], o[0], o[1], o[2], group.c_str(), ProfileName(h.profile),
                  duration_s[i], peak_speed_mps[i]);
    out += buf;
  }
  if (!out.empty()) out.pop_back();
  return out;
}

DeploymentPlan PlanDeployment(const DeploymentPlanSpec& spec, int num_agents, double sigma_s) {
  if (num_agents < 1 || !(sigma_s > 0.0)) {
    throw std::invalid_argument("PlanDeployment: needs num_agents >= 1 and sigma > 0");
  }
  const auto n = static_cast<std::size_t>(num_agents);
  if (!spec.starts.empty() && spec.starts.size() != n) {
    throw std::invalid_argument("deployment plan: " + std::to_string(spec.starts.size()) +
                                " start positions for " + std::to_string(n) + " UAVs");
  }
  const std::vector<Vec3> starts =
      spec.starts.empty() ? std::vector<Vec3>(n, Vec3{0, 0, 0}) : spec.starts;
  DeploymentPlan plan;
  plan.trajectories.resize(n);
  plan.offsets.assign(n, Vec3{0, 0, 0});
  plan.targets.resize(n);
  plan.duration_s.assign(n, 0.0);
  plan.peak_speed_mps.assign(n, 0.0);
  plan.group_of.assign(n, -1);

  if (spec.kind == DeploymentPlanSpec::Case::kIndependent) {
    if (spec.targets.size() != n) {
      throw std::invalid_argument("deployment plan: " + std::to_string(spec.targets.size()) +
                                  " targets for " + std::to_string(n) + " UAVs");
    }
    if (spec.assign) plan.assignment = AssignTargets(starts, spec.targets);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j =
          spec.assign ? static_cast<std::size_t>(plan.assignment->target_of[i]) : i;
      const Line line = PlanLine(spec, starts[i], spec.targets[j], sigma_s, Uav(int(i)));
      plan.trajectories[i] = line.spec;
      plan.targets[i] = spec.targets[j];
      plan.duration_s[i] = line.duration_s;
      plan.peak_speed_mps[i] = line.peak_speed_mps;
    }
    return plan;
  }

  // Case 2: the groups must partition the agents.
  for (std::size_t g = 0; g < spec.groups.size(); ++g) {
    const DeploymentGroup& group = spec.groups[g];
    const std::string name = "group " + std::to_string(g + 1);
    if (group.agents.empty()) throw std::invalid_argument(name + " has no UAVs");
    if (group.offsets.size() != group.agents.size()) {
      throw std::invalid_argument(name + ": " + std::to_string(group.offsets.size()) +
                                  " offsets for " + std::to_string(group.agents.size()) + " UAVs");
    }
    for (const int a : group.agents) {
      if (a < 0 || a >= num_agents) {
        throw std::invalid_argument(name + ": UAV " + std::to_string(a + 1) + " does not exist");
      }
      int& slot = plan.group_of[static_cast<std::size_t>(a)];
      if (slot >= 0) {
        throw std::invalid_argument(Uav(a) + " is in group " + std::to_string(slot + 1) +
                                    " and in " + name);
      }
      slot = static_cast<int>(g);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (plan.group_of[i] < 0) throw std::invalid_argument(Uav(int(i)) + " is in no group");
  }
  for (std::size_t g = 0; g < spec.groups.size(); ++g) {
    const DeploymentGroup& group = spec.groups[g];
    Vec3 start = {0, 0, 0};
    if (group.start) {
      start = *group.start;
    } else if (!spec.starts.empty()) {
      for (std::size_t m = 0; m < group.agents.size(); ++m) {
        start =
            Add(start, Sub(starts[static_cast<std::size_t>(group.agents[m])], group.offsets[m]));
      }
      start = Scale(start, 1.0 / static_cast<double>(group.agents.size()));
    }
    const Line line = PlanLine(spec, start, group.area, sigma_s, "group " + std::to_string(g + 1));
    for (std::size_t m = 0; m < group.agents.size(); ++m) {
      const auto i = static_cast<std::size_t>(group.agents[m]);
      plan.trajectories[i] = line.spec;  // h_i = h_j within the group
      plan.offsets[i] = group.offsets[m];
      plan.targets[i] = Add(group.area, group.offsets[m]);
      plan.duration_s[i] = line.duration_s;
      plan.peak_speed_mps[i] = line.peak_speed_mps;
    }
  }
  return plan;
}

void ApplyDeploymentPlan(const DeploymentPlan& plan, SwarmSpec* spec) {
  spec->deployment = plan.trajectories;
  spec->formation = FormationSpec{};
  spec->formation.kind = FormationSpec::Kind::kOffsets;
  spec->formation.offsets = plan.offsets;
}

}  // namespace skein::core
