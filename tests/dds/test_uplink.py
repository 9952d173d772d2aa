"""The Crazyflie uplink through the whole stack: agents, netem and the ground station as real
processes over DDS, and skein-cfsim serving four simulated Crazyflies over UDP. The ground station
flies them from the agents' live states (streaming) or from uploaded poly4d trajectories, lands
them at the end, and refuses a plan that breaks the fleet's limits before sending anything.

Expected targets are derived here, independently of the planner: case 1's assignment by brute force
over all permutations, case 2's O_i = area + f_i, then p_R = offset + scale p_W."""
import itertools
import math

import pytest
import yaml

from skein_launch import SwarmOptions, run_swarm
from swarm_checks import QOS, repo_path

# The simulated drones land below their targets: tracking (< 1 cm here) plus the agents' remaining
# formation error at the end (~1e-2 m of the world, 0.5 mm in the room) plus the landing's drift.
TARGET_BOUND_M = 0.03
LANDED_Z_M = 0.02


def data(name):
    return repo_path("tests", "data", name)


def load(name):
    with open(data(name), encoding="utf-8") as f:
        return yaml.safe_load(f)


def to_room(fleet, p):
    s = fleet["skein"]
    return [s["offset"][k] + s["scale"] * p[k] for k in range(3)]


def case1_targets(scenario):
    """Minimum total distance assignment of the initial positions to the targets, by brute force."""
    starts = scenario["initial"]["positions"]
    targets = scenario["deployment_plan"]["targets"]
    best = min(itertools.permutations(range(len(targets))),
               key=lambda perm: sum(math.dist(starts[i], targets[perm[i]]) for i in range(len(starts))))
    return [targets[best[i]] for i in range(len(starts))]


def case2_targets(scenario):
    out = {}
    for group in scenario["deployment_plan"]["groups"]:
        for uav, offset in zip(group["uavs"], group["offsets"]):
            out[uav] = [group["area"][k] + offset[k] for k in range(3)]
    return [out[i] for i in sorted(out)]


def final_poses(result):
    """(x, y, z) of every simulated drone at the end, by port order (= agent order here)."""
    drones = sorted(result.cfsim_stats["drones"], key=lambda d: d["port"])
    return [(d["final_pose"]["x_m"], d["final_pose"]["y_m"], d["final_pose"]["z_m"]) for d in drones]


def check_uplink(result, n):
    uplink = result.ground_stats["uplink"]
    assert uplink["landing"] == "mission_end", uplink
    assert len(uplink["uavs"]) == n
    for uav in uplink["uavs"]:
        assert not uav["lost"], uav
        assert uav["tracking_max_m"] < 0.1, uav  # the fleet's tracking bound, else it had landed
    for d in result.cfsim_stats["drones"]:
        assert d["malformed"] == 0 and d["watchdog_shutdowns"] == 0, d
    return uplink


@pytest.mark.parametrize("scenario,fleet,targets", [
    ("uplink_case1.yaml", "crazyflies_case1.yaml", case1_targets),
    ("uplink_case2.yaml", "crazyflies_case2.yaml", case2_targets),
], ids=["case1", "case2"])
def test_deployment_lands_the_drones_at_the_scaled_targets(swarm, scenario, fleet, targets):
    result = swarm(data(scenario), mode="realtime", crazyflies=data(fleet), cfsim=True, timeout_s=150)
    uplink = check_uplink(result, 4)
    f = load(fleet)
    expected = [to_room(f, t) for t in targets(load(scenario))]
    for i, (pose, want) in enumerate(zip(final_poses(result), expected), start=1):
        assert math.dist(pose[:2], want[:2]) < TARGET_BOUND_M, f"UAV {i}: {pose} vs target {want}"
        assert pose[2] < LANDED_Z_M, f"UAV {i} did not land: {pose}"
    for uav in uplink["uavs"]:
        assert uav["setpoints"] >= 20 * 250 * 0.2 * 0.9, uav  # 20 Hz over the 50 s mission


def test_the_circle_is_streamed_and_tracked(swarm):
    result = swarm(data("uplink_circle.yaml"), mode="realtime", crazyflies=data("crazyflies_circle.yaml"),
                   cfsim=True, timeout_s=120)
    uplink = check_uplink(result, 4)
    # The paper reports the hardware within 5 cm of its setpoints; the simulated position loop with
    # the swarm's velocity as feed-forward does far better.
    for uav in uplink["uavs"]:
        assert uav["tracking_rms_m"] < 0.05, uav
    assert 0 < uplink["latency_p50_ms"] <= uplink["latency_p99_ms"] < 250, uplink
    for d in result.cfsim_stats["drones"]:
        assert d["setpoints"] >= 20 * 100 * 0.2 * 0.9, d
        assert d["final_pose"]["z_m"] < LANDED_Z_M, d


def test_an_uploaded_trajectory_is_flown(swarm):
    result = swarm(data("uplink_circle.yaml"), mode="realtime", crazyflies=data("crazyflies_circle.yaml"),
                   cfsim=True, uplink="upload", timeout_s=120)
    uplink = check_uplink(result, 4)
    for uav in uplink["uavs"]:
        assert uav["pieces"] >= 1 and uav["fit_error_m"] <= 0.01, uav  # --fit-error's default
        assert uav["tracking_max_m"] < uav["fit_error_m"] + 0.1, uav
        assert uav["setpoints"] == 0, uav  # flown by the high-level commander, nothing streamed
    for d in result.cfsim_stats["drones"]:
        assert d["mem_writes"] >= 132 // 24, d  # every piece written in 24-byte packets
        assert d["final_pose"]["z_m"] < LANDED_Z_M, d


def test_a_plan_outside_the_geofence_is_refused_before_anything_is_sent(build_dir, domain, tmp_path):
    fleet = load("crazyflies_case1.yaml")
    fleet["skein"]["geofence"] = {"min": [-1, -1, 0], "max": [0.5, 1, 2]}  # the targets reach x = 0.65
    path = tmp_path / "fleet.yaml"
    path.write_text(yaml.safe_dump(fleet))
    result = run_swarm(SwarmOptions(config=data("uplink_case1.yaml"), build=build_dir, qos=QOS, domain=domain,
                                    out=str(tmp_path / "run"), mode="realtime", crazyflies=str(path), cfsim=True,
                                    timeout_s=60, match_timeout_s=5))
    assert result.ground is not None and result.ground.returncode == 2, result.report_lines()
    for d in result.cfsim_stats["drones"]:
        assert d["packets"] == 0, d
