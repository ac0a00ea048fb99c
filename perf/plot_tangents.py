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
                     ("err_ctr", "reference repeated, eps changed by 1e-13 relative (its own noise)", "x--"),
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

# The table of docs/tangents.md (every step of the path).
cols = ["step", "eps_yy", "q", "err_fwd", "err_ctr", "err_frozen_start", "err_frozen_end",
        "err_initial", "lam_ref", "lam_fwd", "lam_frozen_end", "E_path", "E_ref", "E_fwd",
        "E_frozen_end", "E_initial"]
print("| " + " | ".join(cols) + " |")
print("|" + "---|" * len(cols))
for r in path:
    cells = []
    for c in cols:
        v = r[c]
        cells.append(f"{int(v)}" if c == "step" else (f"{100 * v:.1f}%" if c == "eps_yy" else
                     (f"{v:.3g}")))
    print("| " + " | ".join(cells) + " |")
print()
print("cost per tangent, REV-steps (mean over the path): base increment "
      f"{path['steps_path'].mean():.0f}, forward copies {path['steps_fwd'].mean():.0f}, "
      f"central copies {path['steps_ctr'].mean():.0f}; frozen CG iterations (largest of 4) "
      f"{path['cg_iterations'].mean():.0f}")
print()
print("| step | eps | err forward | err central |")
print("|---|---|---|---|")
for r in eps:
    print(f"| {int(r['step'])} | {r['eps']:.0e} | {r['err_fwd']:.3g} | {r['err_ctr']:.3g} |")

# Failure counts quoted in docs/tangents.md.
n = len(path)
noisy = path["err_ctr"] > 0.1
print()
print(f"steps: {n}; reference not reproducible (own noise > 10%): {noisy.sum()}")
print(f"lambda_min <= 0: reference {np.sum(path['lam_ref'] <= 0)}, forward "
      f"{np.sum(path['lam_fwd'] <= 0)}, frozen {np.sum(path['lam_frozen_end'] <= 0)}, initial "
      f"{np.sum(path['lam_initial'] <= 0)}")
print(f"biaxial modulus of opposite sign, forward vs reference: "
      f"{np.sum(np.sign(path['E_fwd']) != np.sign(path['E_ref']))}; path slope < 0 on "
      f"{np.sum(path['E_path'] < 0)} steps, where frozen E > 0 on "
      f"{np.sum((path['E_path'] < 0) & (path['E_frozen_end'] > 0))}")
calm = ~noisy
for k in ["err_fwd", "err_frozen_start", "err_frozen_end", "err_initial"]:
    print(f"{k}: median on reproducible steps {np.median(path[k][calm]):.3g}, "
          f"on noisy steps {np.median(path[k][noisy]):.3g}")
print(f"forward copies / base increment REV-steps: "
      f"{np.mean(path['steps_fwd'] / path['steps_path']):.2f}; central: "
      f"{np.mean(path['steps_ctr'] / path['steps_path']):.2f}")
ok = calm & (path["E_ref"] > 0)
ratio = path["E_frozen_end"][ok] / path["E_ref"][ok]
print(f"frozen E / reference E on reproducible steps with E_ref > 0 ({ok.sum()} steps): "
      f"median {np.median(ratio):.2g}, range {ratio.min():.2g} to {ratio.max():.2g}")
