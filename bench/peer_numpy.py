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

The graph is the benchmark's (--n with --graph ring or regular6), or N and the base graph of a
scenario file (--config: its `edges:` list or its `topology:` generator, read with python3-yaml).
The generators (ring, complete, grid, random_regular) are a separate Python implementation of the
scheme documented in skein/core/topology_generator.h (random_regular generalises this peer's
original regular6 builder). --print-edges prints the edges instead of running, and the ctest tests
topology.peer_numpy_* check that they are the edges skein's loader generates, in the same order.

Run it with /usr/bin/python3 (Debian's python3-numpy and python3-yaml); prints one JSON object.
agent_steps_per_s is per CPU second of this process (like Google Benchmark's items_per_second); the
numpy calls used here are single-threaded.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
import yaml

MASK64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
GRAPH_SEED = 0x5EED0006  # kDefaultRandomRegularSeed (skein/core/topology_generator.h)
MATCHINGS = 6  # the benchmarks' regular6 graph
MAX_RANDOM_REGULAR_DEGREE = 16  # kMaxRandomRegularDegree
MAX_SHUFFLES_PER_MATCHING = 100000  # kMaxShufflesPerMatching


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


# ---- Base graphs: the generators documented in skein/core/topology_generator.h (same edges, same
# order), implemented separately in Python, and the `edges:` / `topology:` keys of a scenario file.


def ring_edges(n):
    """i -- (i+1) mod N; N = 2 is one edge and N = 1 has none."""
    if n <= 2:
        return [(0, 1)] if n == 2 else []
    return [(i, (i + 1) % n) for i in range(n)]


def complete_edges(n):
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


def grid_edges(rows, cols, wrap):
    """Agent (r, c) is r * cols + c; each links to its right, then its lower neighbour. With wrap
    the last column (row) links back to the first unless the dimension is 1 or 2, where that edge
    does not exist or already does."""
    def step(position, length):
        if position + 1 < length:
            return position + 1
        return 0 if wrap and length >= 3 else None

    edges = []
    for r in range(rows):
        for c in range(cols):
            right, below = step(c, cols), step(r, rows)
            if right is not None:
                edges.append((r * cols + c, r * cols + right))
            if below is not None:
                edges.append((r * cols + c, below * cols + c))
    return edges


def random_regular_edges(n, degree, seed):
    """Union of `degree` random perfect matchings without repeated edges (setup only, not timed).
    Draw k is SplitMix64(SplitMix64(seed) + k), counted over every shuffle, rejected ones too; a
    matching is a Fisher-Yates shuffle (j = to_index(draw, i + 1) for i = N-1 .. 1) paired as
    (perm[2m], perm[2m+1]), redrawn if it repeats an edge. For N <= degree + 1: the complete graph."""
    if n <= degree + 1:
        return complete_edges(n)
    if n % 2:
        raise SystemExit(f"random_regular: num_agents must be even, got {n}")
    base = splitmix64(seed)
    counter = 0
    seen = set()
    edges = []
    for matching in range(degree):
        for attempt in range(MAX_SHUFFLES_PER_MATCHING):
            # The draws of one shuffle are independent of the shuffle, so make them in one go.
            ks = np.arange(n - 1, dtype=np.uint64) + np.uint64((base + counter) & MASK64)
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
            raise SystemExit(f"random_regular: no perfect matching without a repeated edge in "
                             f"{MAX_SHUFFLES_PER_MATCHING} shuffles (matching {matching + 1} of {degree})")
    return sorted(edges)


def regular6_edges(n):
    """The benchmarks' 6-regular graph: MakeEdges(n, Graph::kRegular6) in
    tests/bench/simulator_bench.cc."""
    return random_regular_edges(n, MATCHINGS, GRAPH_SEED)


def _integer(value, what, lo, hi=None):
    if isinstance(value, bool) or not isinstance(value, int) or value < lo or (hi is not None and value > hi):
        limit = f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]"
        raise SystemExit(f"{what}: expected {limit}, found {value!r}")
    return value


def _keys(section, allowed, what):
    unknown = sorted(set(section) - set(allowed))
    if unknown:
        raise SystemExit(f"{what}: unknown key(s) {', '.join(map(str, unknown))} (allowed: {', '.join(allowed)})")


def topology_edges(n, topology):
    """The edges of a scenario's `topology: {kind: ...}` map (config/README.md)."""
    if not isinstance(topology, dict) or "kind" not in topology:
        raise SystemExit(f"topology: expected a map with a kind, found {topology!r}")
    kind = topology["kind"]
    if kind in ("ring", "complete"):
        _keys(topology, ["kind"], f"topology kind '{kind}'")
        return ring_edges(n) if kind == "ring" else complete_edges(n)
    if kind == "grid":
        _keys(topology, ["kind", "rows", "cols", "wrap"], "topology kind 'grid'")
        rows = _integer(topology.get("rows"), "topology.rows", 1)
        cols = _integer(topology.get("cols"), "topology.cols", 1)
        wrap = topology.get("wrap", False)
        if not isinstance(wrap, bool):
            raise SystemExit(f"topology.wrap: expected true or false, found {wrap!r}")
        if rows * cols != n:
            raise SystemExit(f"topology: grid: rows x cols = {rows} x {cols} = {rows * cols}, but num_agents = {n}")
        return grid_edges(rows, cols, wrap)
    if kind == "random_regular":
        _keys(topology, ["kind", "degree", "seed"], "topology kind 'random_regular'")
        degree = _integer(topology.get("degree"), "topology.degree", 1, MAX_RANDOM_REGULAR_DEGREE)
        seed = _integer(topology.get("seed", GRAPH_SEED), "topology.seed", 0, MASK64)
        return random_regular_edges(n, degree, seed)
    raise SystemExit(f"topology.kind: unknown kind {kind!r} (allowed: ring, complete, grid, random_regular)")


def scenario_graph(path):
    """(N, kind, edges) of a scenario file: `edges:` (agent ids 1..N, made 0-based) or `topology:`,
    exactly one of them. Only these keys are read; skein's loader checks the rest."""
    with open(path, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    if not isinstance(scenario, dict):
        raise SystemExit(f"{path}: the document must be a map of scenario keys")
    n = _integer(scenario.get("num_agents"), f"{path}: num_agents", 1)
    if ("edges" in scenario) == ("topology" in scenario):
        raise SystemExit(f"{path}: give exactly one of 'edges' and 'topology'")
    if "topology" in scenario:
        edges = topology_edges(n, scenario["topology"])
        return n, scenario["topology"]["kind"], edges
    if not isinstance(scenario["edges"], list):
        raise SystemExit(f"{path}: edges: expected a sequence of [i, j], found {scenario['edges']!r}")
    edges = []
    for k, edge in enumerate(scenario["edges"]):
        if not isinstance(edge, list) or len(edge) != 2:
            raise SystemExit(f"{path}: edges[{k}]: expected [i, j], found {edge!r}")
        i, j = (_integer(a, f"{path}: edges[{k}]", 1, n) - 1 for a in edge)
        edges.append((i, j))
    return n, "edges", edges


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


def run(n, graph, edges, steps, tau_m, p, sigma=0.2, k1=0.08, k2=0.13, seed=20240601, warmup=8):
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
    ap.add_argument("--n", type=int, help="number of agents (default 4096)")
    ap.add_argument("--graph", choices=["ring", "regular6"], help="benchmark graph (default ring)")
    ap.add_argument("--config", metavar="SCENARIO_YAML",
                    help="take N and the graph (edges: or topology:) from this scenario instead of "
                    "--n and --graph; the other settings stay those of the options below")
    ap.add_argument("--print-edges", action="store_true",
                    help="print the graph's edges, one 0-based 'i j' per line, and exit")
    ap.add_argument("--steps", type=int, default=0,
                    help="timed steps (default: 1e6 agent-steps, 200 to 2000 steps; the C++ bench also times "
                         "flights of 2000 steps, before converged errors underflow to subnormals)")
    ap.add_argument("--tau-m", type=int, default=2)
    ap.add_argument("--p", type=float, default=0.7)
    ap.add_argument("--seed", type=int, default=20240601)
    args = ap.parse_args(argv)
    if args.config is not None:
        if args.n is not None or args.graph is not None:
            ap.error("--config gives N and the graph; do not combine it with --n or --graph")
        n, graph, edges = scenario_graph(args.config)
    else:
        n, graph = args.n or 4096, args.graph or "ring"
        edges = ring_edges(n) if graph == "ring" else regular6_edges(n)
    if args.print_edges:
        sys.stdout.writelines(f"{i} {j}\n" for i, j in edges)
        return
    steps = args.steps or max(200, min(2000, 1_000_000 // n))
    json.dump(run(n, graph, edges, steps, args.tau_m, args.p, seed=args.seed), sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
