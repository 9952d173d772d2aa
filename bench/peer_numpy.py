#!/usr/bin/python3
"""The formation protocol of Eq. 12 written the way a researcher would: vectorised numpy.

This is the peer that bench/run_benchmarks.sh compares skein's reference simulator against. It
runs the same maths as core::Simulator (skein/core/simulator.h, controller.h):

  per step t, for every agent i (3 axes, decoupled):
    s(x, v, r) = k1 (x - r_x) + k2 (v - r_v)
    u_i = ff_i - s_i(t - tau_ii) + sum over alive links j-i of [s_j(t - tau_ji) - s_i(t - tau_ii)]
    x_i <- x_i + sigma v_i,  v_i <- v_i + sigma u_i

with every undirected link alive with probability p per step (a link is reciprocal), internal
delays tau_ii and channel delays tau_ji uniform on {0..tau_m} per step, the constant initial
function before step 0, and the consistent circle formation (radius 1 m, 48 steps per turn):
P_i(t) = R [sin(w t + phi_i), cos(w t + phi_i), 0], f_v(t) = (P(t+1) - P(t)) / sigma,
ff(t) = (f_v(t+1) - f_v(t)) / sigma.

Everything per step is vectorised over agents and directed channels: state arrays of shape (N, 3),
a history ring of shape (tau_m + 1, N, 3) for x and v, edges as index arrays, delayed samples
gathered with fancy indexing and neighbour sums with np.bincount. No Python loop runs over agents
or edges inside the timed loop. Link survival and delays come from numpy's Generator (PCG64): the
peer does not reproduce skein's counter-based hash, so trajectories agree only in distribution
(with p = 1 and tau_m = 0 they agree with skein to rounding). Setup (graph, initial states) uses
skein's SplitMix64 so that both programs run on the same graph from the same initial states.

Run it with /usr/bin/python3 (Debian's python3-numpy); prints one JSON object. agent_steps_per_s
is per CPU second of this process (like Google Benchmark's items_per_second); the numpy calls used
here are single-threaded.
"""

import argparse
import json
import math
import sys
import time

import numpy as np

MASK64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
GRAPH_SEED = 0x5EED0006  # tests/bench/simulator_bench.cc kGraphSeed
MATCHINGS = 6


def splitmix64(x):
    """SplitMix64 finaliser (skein/core/random.h), on a Python int."""
    x = (x + GOLDEN) & MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & MASK64
    return x ^ (x >> 31)


def splitmix64_np(x):
    """SplitMix64 on a uint64 array (wrapping arithmetic)."""
    x = x.astype(np.uint64) + np.uint64(GOLDEN)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def to_index(draw, n):
    return ((draw >> 32) * n) >> 32


def ring_edges(n):
    if n == 2:
        return [(0, 1)]
    return [(i, (i + 1) % n) for i in range(n)]


def regular6_edges(n):
    """Union of six random perfect matchings without repeated edges, bit-identical to
    MakeRegular6() in tests/bench/simulator_bench.cc (setup only, not timed)."""
    if n <= MATCHINGS + 1:
        return [(i, j) for i in range(n) for j in range(i + 1, n)]
    if n % 2:
        raise SystemExit("regular6 needs an even N")
    base = splitmix64(GRAPH_SEED)
    counter = 0
    seen = set()
    edges = []
    for _ in range(MATCHINGS):
        for attempt in range(100000):
            # The draws of one shuffle are independent of the shuffle, so make them in one go.
            ks = np.arange(counter, counter + n - 1, dtype=np.uint64) + np.uint64(base)
            draws = splitmix64_np(ks)
            counter += n - 1
            perm = list(range(n))
            for step, i in enumerate(range(n - 1, 0, -1)):
                j = int(to_index(int(draws[step]), i + 1))
                perm[i], perm[j] = perm[j], perm[i]
            pairs = [(min(perm[k], perm[k + 1]), max(perm[k], perm[k + 1])) for k in range(0, n, 2)]
            if not any(p in seen for p in pairs):
                seen.update(pairs)
                edges.extend(pairs)
                break
        else:
            raise SystemExit("no matching found")
    return sorted(edges)


def initial_states(n, seed, position_range=5.0, velocity_range=0.0):
    """MakeInitialStates() of skein (stream kInitialState = 5, step 0): uniform in a box."""
    key = splitmix64(splitmix64(seed) ^ 0)
    entity = (np.arange(n, dtype=np.uint64)[:, None] << np.uint64(8)) | np.arange(6, dtype=np.uint64)
    draws = splitmix64_np(np.uint64(key) ^ splitmix64_np((np.uint64(5) << np.uint64(56)) ^ entity))
    unit = (draws >> np.uint64(11)).astype(np.float64) * 2.0**-53
    x = (2.0 * unit[:, :3] - 1.0) * position_range
    v = (2.0 * unit[:, 3:] - 1.0) * velocity_range
    return x, v


class Circle:
    """Consistent circle formation, vectorised over agents; one sin/cos array per step."""

    def __init__(self, n, sigma, radius=1.0, period=48):
        self.n = n
        self.sigma = sigma
        self.radius = radius
        self.omega = 2.0 * math.pi / period
        self.phi = 2.0 * math.pi * np.arange(n) / n

    def position(self, t):
        a = self.omega * t + self.phi
        p = np.zeros((self.n, 3))
        p[:, 0] = self.radius * np.sin(a)
        p[:, 1] = self.radius * np.cos(a)
        return p


def run(n, graph, steps, tau_m, p, sigma=0.2, k1=0.08, k2=0.13, seed=20240601, warmup=8):
    edges = ring_edges(n) if graph == "ring" else regular6_edges(n)
    e = np.array(edges, dtype=np.int64).reshape(-1, 2)
    num_edges = len(e)
    # Directed channels: c < E is a -> b, c >= E is b -> a; the sample of src goes to dst.
    src = np.concatenate([e[:, 0], e[:, 1]])
    dst = np.concatenate([e[:, 1], e[:, 0]])
    chan_edge = np.concatenate([np.arange(num_edges), np.arange(num_edges)])
    rng = np.random.default_rng(seed)

    x, v = initial_states(n, seed)
    depth = tau_m + 1  # slots for steps t - tau_m .. t; step t+1 replaces t - tau_m after use
    hx = np.repeat(x[None, :, :], depth, axis=0)  # constant initial function for t < 0
    hv = np.repeat(v[None, :, :], depth, axis=0)
    agents = np.arange(n)
    circle = Circle(n, sigma)
    # Formation positions P(t), P(t+1), P(t+2), rolled forward one step at a time.
    p0, p1, p2 = circle.position(0), circle.position(1), circle.position(2)

    def step(t, x, v, p0, p1, p2):
        alive = rng.random(num_edges) < p
        tau_self = rng.integers(0, tau_m + 1, size=n)
        tau_chan = rng.integers(0, tau_m + 1, size=2 * num_edges)
        # r(t) and the feedforward from the formation positions.
        rv_now = (p1 - p0) / sigma
        rv_next = (p2 - p1) / sigma
        ff = (rv_next - rv_now) / sigma
        # Own samples xi_i(t - tau_ii) and their error terms.
        slot_self = (t - tau_self) % depth
        s_self = k1 * (hx[slot_self, agents] - p0) + k2 * (hv[slot_self, agents] - rv_now)
        # Neighbour samples over alive channels only.
        live = np.flatnonzero(alive[chan_edge])
        cs, cd = src[live], dst[live]
        slot = (t - tau_chan[live]) % depth
        s_j = k1 * (hx[slot, cs] - p0[cs]) + k2 * (hv[slot, cs] - rv_now[cs])
        diff = s_j - s_self[cd]
        u = ff - s_self
        for a in range(3):  # three axes, not agents or edges
            u[:, a] += np.bincount(cd, weights=diff[:, a], minlength=n)
        x_next = x + sigma * v
        v_next = v + sigma * u
        w = (t + 1) % depth
        hx[w] = x_next
        hv[w] = v_next
        return x_next, v_next, p1, p2, circle.position(t + 3)

    t = 0
    for _ in range(warmup):
        x, v, p0, p1, p2 = step(t, x, v, p0, p1, p2)
        t += 1
    # CPU time of this process, as Google Benchmark's items_per_second uses by default, so that a
    # busy machine penalises neither side; wall time is reported too.
    start_cpu, start_wall = time.process_time(), time.perf_counter()
    for _ in range(steps):
        x, v, p0, p1, p2 = step(t, x, v, p0, p1, p2)
        t += 1
    seconds = time.process_time() - start_cpu
    wall = time.perf_counter() - start_wall
    err = x - p0  # p0 is now P(t) for the state's step t
    return {
        "impl": "numpy",
        "numpy": np.__version__,
        "n": n,
        "graph": graph,
        "edges": num_edges,
        "steps": steps,
        "tau_m": tau_m,
        "p": p,
        "cpu_seconds": seconds,
        "wall_seconds": wall,
        "agent_steps_per_s": n * steps / seconds,
        "agent_steps_per_s_wall": n * steps / wall,
        "final_rms_error_m": float(np.sqrt(np.mean(np.sum(err * err, axis=1)))),
        "final_x": x[: min(n, 4)].tolist(),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4096)
    ap.add_argument("--graph", choices=["ring", "regular6"], default="ring")
    ap.add_argument("--steps", type=int, default=0,
                    help="timed steps (default: 1e6 agent-steps, 200 to 50000 steps)")
    ap.add_argument("--tau-m", type=int, default=2)
    ap.add_argument("--p", type=float, default=0.7)
    ap.add_argument("--seed", type=int, default=20240601)
    args = ap.parse_args(argv)
    steps = args.steps or max(200, min(50_000, 1_000_000 // args.n))
    json.dump(run(args.n, args.graph, steps, args.tau_m, args.p, seed=args.seed), sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
