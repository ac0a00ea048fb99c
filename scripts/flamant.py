#!/usr/bin/python3
"""The stresses under the axis of a strip load against Flamant's half-space (docs/problems.md,
"The elastic strip load against Flamant").

  flamant.py DIR [--b 0.5] [--p 1] [--check TOL --zmax ZB]

DIR is a finished `femxdem fem solve` run of examples/footing_elastic.toml (or a mesh of
examples/footing.geo): a uniform pressure p on the half-width b at the surface, the axis of
symmetry at the smallest x. For the Gauss points of the column next to the axis, by depth z
below the surface (the mesh's largest y), prints sigma_yy and sigma_xx (compression
positive) against
    sigma_yy(0, z) = p/pi (a + sin a),  sigma_xx(0, z) = p/pi (a - sin a),  a = 2 atan(b/z).
--check TOL: exit 1 unless sigma_yy is within TOL (relative) of Flamant's at every point
with z <= ZB * b (and at least three such points). Needs /usr/bin/python3 with h5py.
"""
import argparse
import math
import sys

import h5py
import numpy as np

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
ap.add_argument("dir")
ap.add_argument("--b", type=float, default=0.5, help="half-width of the load")
ap.add_argument("--p", type=float, default=1.0, help="the pressure")
ap.add_argument("--check", type=float, help="relative tolerance on sigma_yy (exit 1 beyond)")
ap.add_argument("--zmax", type=float, default=0.9, help="--check: up to this depth / b")
a = ap.parse_args()

with h5py.File(f"{a.dir}/results.h5", "r") as f:
    steps = sorted(k for k in f if k.startswith("step_"))
    if not steps:
        sys.exit(f"flamant.py: {a.dir}/results.h5 holds no step")
    xy = f["mesh/gauss_points"][()]
    cauchy = f[f"{steps[-1]}/gauss/cauchy"][()]  # xx, xy, yx, yy; tension positive
    surface = f["mesh/geometry"][()][:, 1].max()

x0 = xy[:, 0].min()
column = np.where(np.abs(xy[:, 0] - x0) < 1e-9)[0]
column = column[np.argsort(surface - xy[column, 1])]
print(f"{a.dir}: {len(column)} Gauss points under the axis (x = {x0:.4g}), b = {a.b}, p = {a.p}")
print(f"{'z/b':>7} {'syy FEM':>9} {'Flamant':>9} {'error':>8} {'sxx FEM':>9} {'Flamant':>9} {'diff/p':>8}")
bad, checked = [], 0
for k in column:
    z = surface - xy[k, 1]
    al = 2 * math.atan(a.b / z)
    syy, sxx = a.p / math.pi * (al + math.sin(al)), a.p / math.pi * (al - math.sin(al))
    fyy, fxx = -cauchy[k, 3], -cauchy[k, 0]
    err = fyy / syy - 1
    print(f"{z / a.b:7.3f} {fyy:9.4f} {syy:9.4f} {100 * err:+7.2f}% {fxx:9.4f} {sxx:9.4f} "
          f"{(fxx - sxx) / a.p:+8.4f}")
    if a.check is not None and z <= a.zmax * a.b:
        checked += 1
        if abs(err) > a.check:
            bad.append(f"z/b = {z / a.b:.3f}: {100 * err:+.2f} %")
if a.check is not None:
    if checked < 3 or bad:
        sys.exit(f"flamant.py: sigma_yy not within {100 * a.check:g} % of Flamant's at z <= "
                 f"{a.zmax} b ({checked} points): " + "; ".join(bad))
    print(f"{checked} points with z <= {a.zmax} b within {100 * a.check:g} % of Flamant's sigma_yy")
