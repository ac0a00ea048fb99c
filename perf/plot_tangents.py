#!/usr/bin/python3
"""Plots of docs/tangents.md from the CSV files of perf/tangent_study.

    /usr/bin/python3 perf/plot_tangents.py docs/tangents   # reads/writes that folder
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

d = sys.argv[1] if len(sys.argv) > 1 else "docs/tangents"
path = np.genfromtxt(f"{d}/path.csv", delimiter=",", names=True)
eps = np.genfromtxt(f"{d}/eps.csv", delimiter=",", names=True)
e = 100 * path["eps_yy"]

fig, (a, b) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
a.plot(e, path["q"], "k.-")
a.set_ylabel(r"$q/\sigma_0 = (\sigma_{yy}-\sigma_{xx})/\sigma_0$")
a.set_title(r"biaxial path, $\sigma_{xx}$ held (servo), $h_{yy} = -10^{-3}$ per step")
a.grid(alpha=0.3)
for key, lab, st in [("err_fwd", "numerical, forward (default eps)", "o-"),
                     ("err_ctr", "numerical, central (default eps)", "x--"),
                     ("err_frozen_end", "frozen contacts (trial state)", "s-"),
                     ("err_frozen_start", "frozen contacts (start of step)", "^:"),
                     ("err_initial", "initial elastic", "d-")]:
    b.semilogy(e, np.maximum(path[key], 1e-6), st, ms=4, label=lab)
b.set_xlabel(r"$-\varepsilon_{yy}$ (%)")
b.set_ylabel(r"$\|T - T_{ref}\|_F / \|T_{ref}\|_F$")
b.axhline(1, color="grey", lw=0.8)
b.legend(fontsize=8)
b.grid(alpha=0.3, which="both")
fig.tight_layout()
fig.savefig(f"{d}/error_along_path.png", dpi=110)

fig, ax = plt.subplots(figsize=(6.5, 4.5))
for k, s in enumerate(np.unique(eps["step"])):
    m = eps["step"] == s
    q = path["q"][path["step"] == s][0]
    c = f"C{k}"
    ax.loglog(eps["eps"][m], np.maximum(eps["err_fwd"][m], 1e-6), "o-", color=c,
              label=f"step {int(s)} (q/σ0 = {q:.2f}), forward")
    ax.loglog(eps["eps"][m], np.maximum(eps["err_ctr"][m], 1e-6), "x--", color=c,
              label=f"step {int(s)}, central")
ax.set_xlabel(r"perturbation $\epsilon$")
ax.set_ylabel(r"error against the reference")
ax.set_title(r"eps sensitivity (reference: central, $\epsilon = 10^{-5}$)")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{d}/eps_sensitivity.png", dpi=110)

fig, (a, b) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
a.plot(e, path["E_path"], "k.-", label="path slope (DEM)")
for key, lab, st in [("E_ref", "reference", "o-"), ("E_fwd", "forward", "x--"),
                     ("E_frozen_end", "frozen", "s-"), ("E_initial", "initial", "d-")]:
    a.plot(e, path[key], st, ms=4, label=lab)
a.set_yscale("symlog", linthresh=10)
a.axhline(0, color="grey", lw=0.8)
a.set_ylabel(r"$d\sigma_{yy}/d\varepsilon_{yy}|_{\sigma_{xx}}$ / $\sigma_0$ (tension +)")
a.legend(fontsize=8)
a.grid(alpha=0.3)
for key, lab, st in [("lam_ref", "reference", "o-"), ("lam_fwd", "forward", "x--"),
                     ("lam_frozen_end", "frozen", "s-"), ("lam_initial", "initial", "d-")]:
    b.plot(e, path[key], st, ms=4, label=lab)
b.set_yscale("symlog", linthresh=10)
b.axhline(0, color="grey", lw=0.8)
b.set_ylabel(r"min eigenvalue, sym. part, sym. strains / $\sigma_0$")
b.set_xlabel(r"$-\varepsilon_{yy}$ (%)")
b.legend(fontsize=8)
b.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(f"{d}/moduli.png", dpi=110)
print("wrote", f"{d}/error_along_path.png", f"{d}/eps_sensitivity.png", f"{d}/moduli.png")
