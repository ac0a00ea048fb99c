#!/usr/bin/python3
"""The load-displacement curve of one boundary group of a `femxdem fem` run.

    /usr/bin/python3 scripts/load_displacement.py RUN_DIR --group top [--component y]
        [--out FIG.png]

Reads RUN_DIR/groups.csv (a row per converged step: each group's mean displacement
NAME_ux, NAME_uy and the force NAME_Rx, NAME_Ry the supports and loads there exert on the
body) and draws, for the chosen group and component, the force against the displacement,
both with their sign turned as geomechanics counts them (a settlement and a load pushing
into the body positive): -R against -u. Writes RUN_DIR/load_displacement_GROUP.png unless
--out says otherwise, and prints the largest load and the displacement at it. With --map
it also draws the eps_D map (eps_I - eps_II per element, on the deformed mesh) at the last
step, or at --map-step N, from RUN_DIR/results.h5 into RUN_DIR/epsD_map.png: where the
failure mechanism of a footing or a band shows. `femxdem fem solve` problems and
`fem biaxial` runs alike (the biaxial test's own figures: scripts/fem_dem_figures.py).
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--group", required=True, help="a boundary group of the mesh, e.g. top")
    ap.add_argument("--component", choices=["x", "y"], default="y")
    ap.add_argument("--out", default="")
    ap.add_argument("--map", action="store_true", help="also draw the eps_D map")
    ap.add_argument("--map-step", type=int, default=-1, help="the step of the map (default last)")
    a = ap.parse_args()
    path = f"{a.run}/groups.csv"
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e.strerror} (a finished `femxdem fem` run writes it)")
    if not rows:
        sys.exit(f"{path}: no steps")
    u_col, r_col = f"{a.group}_u{a.component}", f"{a.group}_R{a.component}"
    if u_col not in rows[0]:
        groups = sorted({c[: -len("_ux")] for c in rows[0] if c.endswith("_ux")})
        sys.exit(f"--group {a.group}: the mesh has no such group (groups: {', '.join(groups)})")
    pts = [(-float(r[u_col]), -float(r[r_col])) for r in rows if r[u_col] != ""]
    if not pts:
        sys.exit(f"{path}: no step records group {a.group}")
    u, load = zip(*pts)
    k = max(range(len(load)), key=load.__getitem__)
    print(f"{a.group}: largest load {load[k]:.6g} at displacement {u[k]:.6g} "
          f"(step {k} of {len(load) - 1})")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(u, load, "o-", ms=3)
    ax.plot([u[k]], [load[k]], "r*", ms=10, label=f"largest load {load[k]:.4g}")
    ax.set_xlabel(rf"$-u_{a.component}$ of {a.group} (mean)")
    ax.set_ylabel(rf"$-R_{a.component}$ on {a.group} (force on the body)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = a.out or f"{a.run}/load_displacement_{a.group}.png"
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")
    if a.map:
        draw_map(a.run, a.map_step)


def draw_map(run, step):
    import h5py
    import numpy as np
    from matplotlib.collections import PolyCollection

    from fem_dem_figures import deformed_elements  # beside this script

    path = f"{run}/results.h5"
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"{path}: cannot read it ({e})")
    with f:
        steps = sorted(k for k in f.keys() if k.startswith("step_"))
        if not steps:
            sys.exit(f"{path}: no steps")
        if not -len(steps) <= step < len(steps):
            sys.exit(f"--map-step {step}: the run has steps 0 to {len(steps) - 1}")
        name = steps[step]
        polys, eps_d = deformed_elements(f, name)
        time = float(f[name].attrs.get("time", float("nan")))
    xy = np.concatenate(polys)
    w, h = xy[:, 0].ptp(), xy[:, 1].ptp()
    fig, ax = plt.subplots(figsize=(min(9.0, 2.0 + 5.0 * w / max(h, 1e-12)), 5.0))
    pc = PolyCollection(polys, array=eps_d, cmap="viridis", edgecolors="k", linewidths=0.3)
    ax.add_collection(pc)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_title(rf"$\varepsilon_D$ at {name} (time {time:g})")
    fig.colorbar(pc, ax=ax, shrink=0.8)
    fig.tight_layout()
    out = f"{run}/epsD_map.png"
    fig.savefig(out, dpi=130)
    print(f"wrote {out} (eps_D up to {eps_d.max():.4g})")


if __name__ == "__main__":
    main()
