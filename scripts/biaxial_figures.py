#!/usr/bin/python3
"""Figures of the pure-DEM biaxial tests (docs/validation.md, "Pure-DEM biaxial tests").

  biaxial_figures.py curve OUT.png A.csv [B.csv ...]   Fig. 3a: q/sigma0 and eps_v vs eps1
  biaxial_figures.py rev OUT.png STATE.h5              Fig. 3b: discs and contact forces
  biaxial_figures.py revs OUT.png [TITLE=]STATE.h5 ...  the same for several states
  biaxial_figures.py strain OUT.png REF.h5 CUR.h5      Fig. 9: strain map, Delaunay triangles

Curves are CSVs of `femxdem dem biaxial`; states are REV HDF5 files (/particles/{x,y,r},
/contacts/{i,j,fn,cohesive}, /cell/H). Needs Debian's /usr/bin/python3 (numpy, h5py,
matplotlib)."""
import sys

import h5py
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.patches import Circle, Polygon
import matplotlib.tri as mtri


def read_curve(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return data


def fig_curve(png, paths):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax2 = ax.twinx()
    for k, p in enumerate(paths):
        d = read_curve(p)
        col = "C%d" % (k % 10)
        lab = p.rsplit("/", 1)[-1].replace(".csv", "")
        ax.plot(100 * d["eps1"], d["q_over_sigma0"], "-", color=col, lw=1.2, label=lab)
        ax2.plot(100 * d["eps1"], 100 * d["eps_v"], "--", color=col, lw=1)
    ax.set_xlabel(r"$\varepsilon_1$ (%)")
    ax.set_ylabel(r"$q/\sigma_0 = (\sigma_1-\sigma_2)/\sigma_0$ (solid)")
    ax2.set_ylabel(r"$\varepsilon_v$ (%) (dashed, compression > 0)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def read_state(path):
    with h5py.File(path, "r") as f:
        H = np.array(f["/cell/H"]).reshape(2, 2)
        x, y, r = (np.array(f["/particles/" + k]) for k in ("x", "y", "r"))
        ci, cj = np.array(f["/contacts/i"]), np.array(f["/contacts/j"])
        fn, coh = np.array(f["/contacts/fn"]), np.array(f["/contacts/cohesive"])
    return H, x, y, r, ci, cj, fn, coh


def reduced(H, x, y):
    s = np.linalg.solve(H, np.vstack([x, y]))
    return s - np.floor(s)


def draw_rev(ax, path, title=None):
    """Discs and contact-force lines of one REV state into ax (paper Fig. 3b)."""
    H, x, y, r, ci, cj, fn, coh = read_state(path)
    s = reduced(H, x, y)
    X = H @ s
    corners = H @ np.array([[0, 1, 1, 0], [0, 0, 1, 1]])
    cell = Polygon(corners.T, closed=True, fill=False, ec="k", lw=1)
    discs = []
    for dx in (-1, 0, 1):  # periodic images near the edges, clipped to the cell
        for dy in (-1, 0, 1):
            sh = H @ np.array([dx, dy])
            discs += [Circle((X[0, i] + sh[0], X[1, i] + sh[1]), r[i]) for i in range(len(r))]
    ax.add_patch(cell)  # first, so that its data transform is set for the clip path
    pc = PatchCollection(discs, fc="0.85", ec="0.55", lw=0.3)
    ax.add_collection(pc)
    pc.set_clip_path(cell)
    ds = s[:, cj] - s[:, ci]
    ds -= np.floor(ds + 0.5)
    b = H @ ds
    seg = np.stack([X[:, ci].T, (X[:, ci] + b).T], axis=1)
    width = 1.2 * np.abs(fn) / np.abs(fn).mean()
    colors = np.where(coh[:] != 0, "red", "green")
    lc = LineCollection(seg, linewidths=width, colors=colors)
    ax.add_collection(lc)
    ax.set_aspect("equal")
    pad = 0.03 * np.ptp(corners[0])
    ax.set_xlim(corners[0].min() - pad, corners[0].max() + pad)
    ax.set_ylim(corners[1].min() - pad, corners[1].max() + pad)
    ax.set_axis_off()
    head = title + "\n" if title else path.rsplit("/", 1)[-1] + ": "
    ax.set_title("%s%d discs, %d contacts (%d cohesive, red); width $\\propto f_n$"
                 % (head, len(r), len(ci), int((coh != 0).sum())), fontsize=9)


def fig_rev(png, path):
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_rev(ax, path)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


def fig_revs(png, paths):
    """Several REV states side by side, two a row; a path may be TITLE=STATE.h5."""
    cols = min(2, len(paths))
    rows = (len(paths) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 5 * rows), squeeze=False)
    for ax, p in zip(axes.flat, paths):
        title, _, path = p.rpartition("=")
        draw_rev(ax, path, title or None)
    for ax in axes.flat[len(paths):]:
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(png, dpi=80)


def fig_strain(png, ref, cur):
    """Second invariant of the strain between two states on the Delaunay triangles of the
    reference centres: per triangle F from the edge vectors (minimum image in reduced
    coordinates, so triangles across the periodic boundary are kept), small-strain-free
    Green-Lagrange E = (F^T F - I)/2, and eps_d = sqrt(((E_xx - E_yy)/2)^2 + E_xy^2) (the
    maximum shear strain, sqrt of -J2 of the 2D deviator)."""
    H0, x0, y0, r0, *_ = read_state(ref)
    H1, x1, y1, r1, *_ = read_state(cur)
    if len(r0) != len(r1):
        sys.exit("the two states hold different particle counts")
    s0, s1 = reduced(H0, x0, y0), reduced(H1, x1, y1)
    n = len(r0)
    # Triangulate the reference centres with their periodic images, keep triangles whose
    # first vertex (lowest index in the tiled array order) lies in the central cell.
    offs = [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)]
    S = np.hstack([s0 + np.array(o)[:, None] for o in offs])
    P = H0 @ S
    tri = mtri.Triangulation(P[0], P[1])
    t = tri.triangles
    centre = (S[:, t].mean(axis=2))
    keep = np.all((centre >= 0) & (centre < 1), axis=0)
    t = t[keep]
    idx = t % n
    def edges(H, s, i, j):
        d = s[:, j] - s[:, i]
        d -= np.floor(d + 0.5)
        return H @ d
    A = np.stack([edges(H0, s0, idx[:, 0], idx[:, 1]), edges(H0, s0, idx[:, 0], idx[:, 2])], axis=2)
    B = np.stack([edges(H1, s1, idx[:, 0], idx[:, 1]), edges(H1, s1, idx[:, 0], idx[:, 2])], axis=2)
    A = np.moveaxis(A, 1, 0)  # (tri, 2, 2): columns are the edge vectors
    B = np.moveaxis(B, 1, 0)
    F = B @ np.linalg.inv(A)
    E = 0.5 * (np.transpose(F, (0, 2, 1)) @ F - np.eye(2))
    ed = np.sqrt((0.5 * (E[:, 0, 0] - E[:, 1, 1])) ** 2 + E[:, 0, 1] ** 2)
    fig, ax = plt.subplots(figsize=(7, 6))
    trip = mtri.Triangulation(P[0], P[1], t)
    vmax = np.percentile(ed, 98)
    m = ax.tripcolor(trip, facecolors=ed, cmap="inferno", vmin=0, vmax=vmax)
    corners = H0 @ np.array([[0, 1, 1, 0], [0, 0, 1, 1]])
    ax.set_xlim(corners[0].min(), corners[0].max())
    ax.set_ylim(corners[1].min(), corners[1].max())
    fig.colorbar(m, ax=ax, shrink=0.8, label=r"$\varepsilon_d = \sqrt{((E_{xx}-E_{yy})/2)^2+E_{xy}^2}$")
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("%d discs: strain from %s to %s (mean %.3f)"
                 % (n, ref.rsplit("/", 1)[-1], cur.rsplit("/", 1)[-1], ed.mean()), fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    kind, png, args = sys.argv[1], sys.argv[2], sys.argv[3:]
    if kind == "curve":
        fig_curve(png, args)
    elif kind == "rev":
        fig_rev(png, args[0])
    elif kind == "revs":
        fig_revs(png, args)
    elif kind == "strain":
        fig_strain(png, args[0], args[1])
    else:
        sys.exit(__doc__)
