#!/usr/bin/python3
"""The shear band of a coupled biaxial run: its angle and position, and their difference
against a reference run on the same mesh.

    /usr/bin/python3 scripts/band.py RUN_DIR [--at EPS1] [--reference REF_DIR] [--json OUT]
                                     [--png OUT.png]

The band is the straight strip across the sample, one band width wide, that carries the
most deviatoric strain beyond the sample's mean: for every direction (1 degree apart, 10 to
170 degrees from the horizontal) and every offset (1/200 of the sample diagonal apart), the
sum of eps_D - mean eps_D over the elements whose reference centroid lies in the strip
(a uniform field scores about 0 for every strip, long or short, so the length of a strip
across the sample does not favour steep ones). The width is twice the mean element size (sqrt of the mean element area): a band
of FEM x DEM is one to two elements wide. Reported (in the reference configuration):

- angle: of the strip's axis from the horizontal, in (0, 180): below 90 the band rises to
  the right, above 90 it falls;
- position: the height where the axis crosses the vertical through the sample's centre,
  as a fraction of the sample height (0 bottom, 1 top);
- share: the fraction of all the eps_D above the mean that lies inside the strip (near 1
  where all of it gathers in the band).

--png draws eps_D on the reference mesh with the band's axis and edges (and the
reference's axis, dashed). eps_D is read from RUN_DIR/results.h5 at the step nearest to EPS1 (default: the last).
With --reference, the same for REF_DIR at the same eps1 and the differences: angle in
degrees, position in sample heights. Bands of opposite inclination (a conjugate pair whose
stronger arm swaps) show as an angle difference near 2 (90 - angle); the script names that
case.
"""
import argparse
import json
import math
import sys

import h5py
import numpy as np


def read(run, at):
    try:
        f = h5py.File(f"{run}/results.h5", "r")
    except OSError as e:
        sys.exit(f"{run}/results.h5: {e} (a femxdem fem biaxial results directory is needed)")
    with f:
        geo = f["mesh/geometry"][()][:, :2]
        topo = f["mesh/topology"][()]
        steps = [k for k in f.keys() if k.startswith("step_")]
        axial = [k for k in steps if int(f[k].attrs.get("stage", 1)) == 1]
        if not axial:
            sys.exit(f"{run}/results.h5: no axial step")
        eps = {k: float(f[k].attrs["eps1"]) for k in axial}
        key = max(axial, key=lambda k: eps[k]) if at is None else min(axial, key=lambda k: abs(eps[k] - at))
        epsD = f[f"{key}/cell/eps_D"][()]
    return geo, topo, epsD, eps[key]


def band(geo, topo, epsD):
    corners = geo[topo[:, :4]]  # Q8: the first four nodes are the corners
    c = corners.mean(axis=1)
    x, y = corners[..., 0], corners[..., 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
    w = 2.0 * math.sqrt(area.mean())
    lo, hi = geo.min(axis=0), geo.max(axis=0)
    centre = 0.5 * (lo + hi)
    height = hi[1] - lo[1]
    if w > 0.5 * (hi[0] - lo[0]):
        return "coarse"
    excess = epsD - epsD.mean()
    total = np.maximum(0.0, excess).sum()
    if total <= 1e-12 * max(1e-300, float(np.abs(epsD).max())):
        return None
    diag = float(np.hypot(*(hi - lo)))
    best = None
    for deg in range(10, 171):
        t = math.radians(deg)
        normal = np.array([-math.sin(t), math.cos(t)])
        d = (c - centre) @ normal  # signed distance of each centroid to the axis through the centre
        for off in np.arange(-0.5 * diag, 0.5 * diag, diag / 200.0):
            s = excess[np.abs(d - off) <= 0.5 * w].sum()
            if best is None or s > best[0]:
                best = (s, deg, off)
    s, deg, off = best
    t = math.radians(deg)
    normal = np.array([-math.sin(t), math.cos(t)])
    inside = np.abs((c - centre) @ normal - off) <= 0.5 * w
    s = np.maximum(0.0, excess[inside]).sum()
    # The axis: points p with (p - centre) . normal = off; at x = centre x, y = centre y + off / cos t.
    y = centre[1] + off / math.cos(t)
    return {"angle_deg": float(deg), "position": float((y - lo[1]) / height), "share": float(s / total),
            "width": w, "centre_y": float(y), "box": [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])]}


def draw(path, geo, topo, epsD, e1, b, rb):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    order = [0, 4, 1, 5, 2, 6, 3, 7]
    fig, ax = plt.subplots(figsize=(3.8, 6))
    pc = PolyCollection([geo[e[order]] for e in topo], array=epsD, cmap="viridis", edgecolors="k",
                        linewidths=0.3)
    ax.add_collection(pc)
    x0, y0, x1, y1 = b["box"]
    xm = 0.5 * (x0 + x1)
    for band_, style, label in ((b, "-", "band"), (rb, "--", "reference's band")):
        if band_ is None:
            continue
        t = math.radians(band_["angle_deg"])
        for shift, lw in ((0.0, 1.6), (-0.5, 0.7), (0.5, 0.7)):
            # The axis and the strip's edges, half the width away along the normal.
            xs = np.array([x0, x1])
            ys = band_["centre_y"] + shift * band_["width"] / math.cos(t) + math.tan(t) * (xs - xm)
            ax.plot(xs, ys, "r" + style, lw=lw, label=label if shift == 0 else None)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(rf"$\varepsilon_D$ at $\varepsilon_1$ = {100 * e1:.2f} %", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    fig.colorbar(pc, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--at", type=float, help="eps1 (e.g. 0.02) of the step to measure; default the last")
    ap.add_argument("--reference", help="a run on the same mesh with tighter settings")
    ap.add_argument("--json", help="write the numbers to this file")
    ap.add_argument("--png", help="draw eps_D and the band's axis into this file")
    a = ap.parse_args()
    if a.at is not None and not (0 < a.at < 1):
        sys.exit(f"--at {a.at}: an axial strain in (0, 1), e.g. 0.02")
    geo, topo, epsD, e1 = read(a.run, a.at)
    out = {"run": a.run, "eps1": e1, "band": band(geo, topo, epsD)}
    if out["band"] == "coarse":
        sys.exit(f"{a.run}: the mesh is too coarse to place a band (a strip two elements wide is "
                 "wider than half the sample); use a mesh of at least four elements across")
    if out["band"] is None:
        sys.exit(f"{a.run}: eps_D is uniform at eps1 = {e1}: no band")
    b = out["band"]
    print(f"{a.run} at eps1 {100 * e1:.3f} %: band at {b['angle_deg']:.0f} deg from the horizontal, "
          f"crossing the centre line at {b['position']:.3f} of the height, {100 * b['share']:.0f} % of "
          f"the excess eps_D in a strip {b['width']:.3f} wide")
    rb = None
    if a.reference:
        rgeo, rtopo, repsD, re1 = read(a.reference, e1)
        if rgeo.shape != geo.shape or not np.allclose(rgeo, geo):
            sys.exit(f"--reference {a.reference}: another mesh than {a.run}'s")
        rb = band(rgeo, rtopo, repsD)
        if rb is None:
            sys.exit(f"{a.reference}: eps_D is uniform at eps1 = {re1}: no band")
        da = b["angle_deg"] - rb["angle_deg"]
        dp = b["position"] - rb["position"]
        out.update(reference=a.reference, reference_eps1=re1, reference_band=rb,
                   angle_error_deg=da, position_error=dp)
        print(f"{a.reference} at eps1 {100 * re1:.3f} %: band at {rb['angle_deg']:.0f} deg, crossing "
              f"at {rb['position']:.3f}, {100 * rb['share']:.0f} %")
        note = ""
        if (b["angle_deg"] - 90) * (rb["angle_deg"] - 90) < 0:
            note = " (opposite inclinations: the other arm of a conjugate pair)"
        print(f"difference: angle {da:+.0f} deg, position {dp:+.3f} of the height{note}")
    if a.png:
        draw(a.png, geo, topo, epsD, e1, b, rb)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()
