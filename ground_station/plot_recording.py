#!/usr/bin/python3
"""Plots a run like the paper's figures, from states.csv and links.csv as written by
`skein-sim --out DIR` or `skein-ground export --db PATH --out DIR`.

Writes into --out:
  trajectories_3d.png   3-D trajectory of every agent (start o, end x)
  positions.png         x, y, z against time per agent (Figs. 2, 5, 7, 10)
  link_status.png       one step trace per link over the first --link-steps steps (Fig. 4)
  control_input.png     u_x, u_y, u_z against time per agent (Figs. 3, 6, 8)
  formation_error.png   |e_i| = |x_i - r_i| against time per agent, log scale (Figs. 9, 11)

Run with /usr/bin/python3 (Debian python3-matplotlib); uses the Agg backend, no display needed.
"""

import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402

AXES = ("x", "y", "z")
DPI = 150
# Smallest error drawn on the log-scale plot [m]; exact zeros would vanish from it.
ERROR_FLOOR_M = 1e-16


def read_csv(path):
    """Returns {column: numpy array}; empty fields become NaN."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{path}: empty file")
        rows = [r for r in reader if r]
    columns = {}
    for k, name in enumerate(header):
        columns[name] = np.array([float(r[k]) if r[k] != "" else np.nan for r in rows])
    return columns


def per_agent(states):
    """Splits the state columns by agent id: {agent: {column: array ordered by step}}."""
    out = {}
    agents = states["agent"].astype(int)
    for a in sorted(set(agents.tolist())):
        mask = agents == a
        order = np.argsort(states["step"][mask], kind="stable")
        out[a] = {name: col[mask][order] for name, col in states.items()}
    return out


def plot_trajectories_3d(agents, path):
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    for a, s in agents.items():
        (line,) = ax.plot(s["x"], s["y"], s["z"], lw=1.0, label=f"UAV {a}")
        ax.scatter(s["x"][:1], s["y"][:1], s["z"][:1], color=line.get_color(), marker="o")
        ax.scatter(s["x"][-1:], s["y"][-1:], s["z"][-1:], color=line.get_color(), marker="x")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    ax.set_title("Trajectories (o start, x end)")
    ax.legend(loc="upper left", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_per_axis(agents, columns, labels, title, path):
    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for ax, column, label in zip(axs, columns, labels):
        for a, s in agents.items():
            ax.plot(s["t_s"], s[column], lw=1.0, label=f"UAV {a}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axs[0].set_title(title)
    axs[0].legend(loc="upper right", fontsize="small", ncol=min(4, len(agents)))
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_link_status(links, steps_shown, path):
    step = links["step"].astype(int)
    keep = step < steps_shown
    pairs = sorted({(int(i), int(j)) for i, j in zip(links["i"][keep], links["j"][keep])},
                   key=lambda p: (min(p), max(p)))
    fig, axs = plt.subplots(max(1, len(pairs)), 1, figsize=(8, 1.2 + 0.9 * len(pairs)),
                            sharex=True, squeeze=False)
    for ax, (i, j) in zip(axs[:, 0], pairs):
        mask = keep & (links["i"].astype(int) == i) & (links["j"].astype(int) == j)
        order = np.argsort(step[mask], kind="stable")
        ax.step(step[mask][order], links["alive"][mask][order], where="post", lw=1.2)
        ax.set_ylim(-0.2, 1.2)
        ax.set_yticks([0, 1])
        ax.set_ylabel(f"({i},{j})", rotation=0, labelpad=18)
        ax.grid(True, alpha=0.3)
    axs[0, 0].set_title(f"Link status, first {steps_shown} steps (1 = connected)")
    axs[-1, 0].set_xlabel("time step")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_formation_error(agents, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for a, s in agents.items():
        e = np.sqrt(s["ex"] ** 2 + s["ey"] ** 2 + s["ez"] ** 2)
        ax.semilogy(s["t_s"], np.maximum(e, ERROR_FLOOR_M), lw=1.0, label=f"UAV {a}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|x_i - r_i| [m]")
    ax.set_title("Formation error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dir", required=True, help="directory with states.csv and links.csv")
    parser.add_argument("--out", help="directory for the PNGs (default: --dir)")
    parser.add_argument("--link-steps", type=int, default=50,
                        help="steps shown in link_status.png (default: 50, as in Fig. 4)")
    args = parser.parse_args(argv)
    out = args.out or args.dir
    if args.link_steps < 1:
        parser.error("--link-steps must be >= 1")

    states_path = os.path.join(args.dir, "states.csv")
    links_path = os.path.join(args.dir, "links.csv")
    try:
        states = read_csv(states_path)
    except (OSError, ValueError) as e:
        print(f"plot_recording: {e}", file=sys.stderr)
        return 1
    if len(states["step"]) == 0:
        print(f"plot_recording: {states_path} has no rows", file=sys.stderr)
        return 1
    os.makedirs(out, exist_ok=True)
    agents = per_agent(states)
    written = []

    def target(name):
        path = os.path.join(out, name)
        written.append(path)
        return path

    plot_trajectories_3d(agents, target("trajectories_3d.png"))
    plot_per_axis(agents, AXES, [f"{a} [m]" for a in AXES], "Positions",
                  target("positions.png"))
    if os.path.exists(links_path):
        links = read_csv(links_path)
        if len(links["step"]) > 0:
            plot_link_status(links, args.link_steps, target("link_status.png"))
        else:
            print(f"plot_recording: {links_path} has no rows; no link_status.png",
                  file=sys.stderr)
    else:
        print(f"plot_recording: no {links_path}; no link_status.png", file=sys.stderr)
    plot_per_axis(agents, ("ux", "uy", "uz"), [f"u_{a} [m/s²]" for a in AXES],
                  "Control input", target("control_input.png"))
    plot_formation_error(agents, target("formation_error.png"))
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
