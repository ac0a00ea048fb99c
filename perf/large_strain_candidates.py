#!/usr/bin/python3
"""Why does cohesion survive at large strain? Candidates measured side by side (paper Fig. 4,
Fig. 5; docs/validation.md, "Pure-DEM biaxial tests", the bullets from "No preparation gives
every f_n > 0" to "The decision").

A candidate is a preparation (`rev prepare` options: when the contacts get their bonds,
`--bonds`) and a test (`dem biaxial` options: rate, damping, the bond rule). For each candidate and seed:
the prepared REV at sigma0 (contacts, cohesive ones, tensile ones f_n < 0 and the most
tensile f_n / |f_c|: the paper's Fig. 5 has every f_n > 0 and every contact cohesive), then
`dem biaxial` in compression and extension to --strain (10 %), `dem mohr-coulomb`'s peak set
and the line tangent to the mean circles of two windows of |eps1| (4-6 % and the last 2 % of
the test), and the cohesive fraction at 3, 6 and 10 %.

    PYTHONPATH=build/release/python /usr/bin/python3 perf/large_strain_candidates.py OUT \
        --femxdem build/release/apps/femxdem \
        --seeds 1,2,3,4,5 --candidates dense,loose,dense-contacts,frictionless \
        --png FIG.png --fig3b FIG3B.png

Writes OUT/rev_PREP_sN.h5 (one per preparation), OUT/CANDIDATE_sN_{compression,extension}.csv
(a finished file is not made again), OUT/table.md (per seed, then mean and sample deviation
over the seeds); --png draws q/sigma0 and the cohesive fraction against |eps1| (seed mean),
--fig3b the first seed's REV of each candidate at eps1 = 3 % in compression (a run to 3 %).
"""
import argparse
import os
import re
import subprocess

import h5py
import numpy as np

import femxdem

CANDIDATES = {  # name: (rev prepare options, dem biaxial options)
    "dense": (["--bonds", "dense"], []),  # the default of both
    "loose": (["--bonds", "loose"], []),
    "dense-contacts": (["--bonds", "dense-contacts"], []),
    "frictionless": (["--bonds", "frictionless"], []),
    "I3e-6": (["--bonds", "dense"], ["--inertial", "3e-6"]),
    "damping0.1": (["--bonds", "dense"], ["--damping", "0.1"]),
    "damping0.7": (["--bonds", "dense"], ["--damping", "0.7"]),
    "sliding": (["--bonds", "dense"], ["--bond-rule", "opening-or-sliding"]),
}

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--femxdem", default="build/release/apps/femxdem")
ap.add_argument("--seeds", default="1,2,3,4,5")
ap.add_argument("--candidates", default="dense,loose,dense-contacts,frictionless")
ap.add_argument("--particles", default="400")
ap.add_argument("--strain", type=float, default=0.10)
ap.add_argument("--png", default="")
ap.add_argument("--fig3b", default="")
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
seeds = a.seeds.split(",")
cands = a.candidates.split(",")
for b in cands:
    if b not in CANDIDATES:
        ap.error(f"--candidates: unknown candidate {b} (known: {', '.join(CANDIDATES)})")
modes = ("compression", "extension")


def run(args):
    subprocess.run([a.femxdem] + args + ["--threads", "1"], check=True,
                   stdout=subprocess.DEVNULL)


def rev(b, seed):
    prep = CANDIDATES[b][0]
    key = "_".join(o.lstrip("-") for o in prep) or "default"
    path = os.path.join(a.out, f"rev_{key}_s{seed}.h5")
    if not os.path.exists(path):
        run(["rev", "prepare", "--particles", a.particles, "--seed", seed, "--out", path] + prep)
    return path


def curve(b, seed, mode, strain):
    """The curve's CSV; the REV at its end is beside it, .h5 for .csv."""
    tag = "" if strain == a.strain else f"_{100 * strain:g}pc"
    path = os.path.join(a.out, f"{b}_s{seed}_{mode}{tag}.csv")
    if not os.path.exists(path):
        run(["dem", "biaxial", "--rev", rev(b, seed), "--mode", mode, "--strain", str(strain),
             "--csv", path, "--out", path[:-4] + ".h5"] + CANDIDATES[b][1])
    return path


def prepared(path):
    with h5py.File(path, "r") as f:
        fn, coh = np.array(f["/contacts/fn"]), np.array(f["/contacts/cohesive"])
        r = np.array(f["/particles/r"])
        H = np.array(f["/cell/H"]).reshape(2, 2)
        fc = abs(f.attrs["fc"])
    touching = fn != 0
    return dict(contacts=int(touching.sum()), cohesive=int((coh[touching] != 0).sum()),
                tensile=int((fn < 0).sum()), min_fn=fn[touching].min() / fc,
                packing=np.pi * (r * r).sum() / abs(np.linalg.det(H)))


def peak_set(comp, ext):
    out = subprocess.run([a.femxdem, "dem", "mohr-coulomb", "--compression", comp, "--extension",
                          ext], check=True, capture_output=True, text=True).stdout
    p, c = re.findall(r"phi = ([-0-9.]+) deg  C/sigma0 = ([-0-9.]+)", out)[0]
    return float(p), float(c)


def window_set(dc, de, lo, hi):
    """The line tangent to the mean circles (compression, extension) over lo < |eps1| <= hi,
    fitted as `dem mohr-coulomb` fits it."""
    circles = []
    for d in (dc, de):
        e = np.abs(d["eps1"])
        m = (e > lo) & (e <= hi)
        circles += [d["sigma1_over_sigma0"][m].mean(), d["sigma2_over_sigma0"][m].mean()]
    fit = femxdem.mohr_coulomb_fit(*circles)
    return fit if fit is not None else (float("nan"), float("nan"))


def at(d, eps, col):
    e = np.abs(d["eps1"])
    return float(np.interp(eps, e, d[col])) if e.max() >= eps - 1e-9 else float("nan")


windows = [(0.04, 0.06), (a.strain - 0.02, a.strain)]
rows = []
for b in cands:
    for seed in seeds:
        info = prepared(rev(b, seed))
        d = {m: np.genfromtxt(curve(b, seed, m, a.strain), delimiter=",", names=True)
             for m in modes}
        paths = [curve(b, seed, m, a.strain) for m in modes]
        row = dict(candidate=b, seed=seed, **info, peak_q=d["compression"]["q_over_sigma0"].max())
        row["phi_p"], row["C_p"] = peak_set(*paths)
        for k, (lo, hi) in enumerate(windows):
            row[f"phi_{k}"], row[f"C_{k}"] = window_set(d["compression"], d["extension"], lo, hi)
        for eps in (0.03, 0.06, a.strain):
            for m in modes:
                row[f"coh_{m[0]}{100 * eps:g}"] = at(d[m], eps, "cohesive_fraction")
        rows.append(row)
        print(b, seed, {k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()},
              flush=True)

w0 = f"{100 * windows[0][0]:g}–{100 * windows[0][1]:g} %"
w1 = f"{100 * windows[1][0]:g}–{100 * windows[1][1]:g} %"
e3 = f"{100 * a.strain:g}"
head = ("| candidate | seed | contacts (cohesive, tensile) | min f_n/\\|f_c\\| | packing | peak q/σ0 | "
        f"φ_p, C_p/σ0 | φ, C/σ0 over {w0} | φ, C/σ0 over {w1} | cohesive at 3 / 6 / {e3} %: "
        "compression; extension |\n" + "| --- " * 10 + "|\n")


def line(r, sd=None):
    def f(k, fmt):
        v = fmt.format(r[k])
        return v if sd is None else v + " ± " + fmt.format(sd[k])
    coh = lambda m: " / ".join(f"{r[f'coh_{m}{e:g}']:.2f}" for e in (3, 6, 100 * a.strain))
    return (f"| {r['candidate']} | {r['seed']} | {r['contacts']:.0f} ({r['cohesive']:.0f}, "
            f"{r['tensile']:.0f}) | {r['min_fn']:.3f} | {r['packing']:.4f} | {f('peak_q', '{:.2f}')} | "
            f"{f('phi_p', '{:.1f}')}°, {f('C_p', '{:.2f}')} | {f('phi_0', '{:.1f}')}°, "
            f"{f('C_0', '{:.2f}')} | {f('phi_1', '{:.1f}')}°, {f('C_1', '{:.2f}')} | "
            f"{coh('c')}; {coh('e')} |\n")


with open(os.path.join(a.out, "table.md"), "w") as out:
    out.write(head)
    for r in rows:
        out.write(line(r))
    out.write("\nMean ± sample standard deviation over the seeds " + a.seeds + ":\n\n" + head)
    for b in cands:
        sub = [r for r in rows if r["candidate"] == b]
        keys = [k for k, v in sub[0].items() if isinstance(v, (int, float, np.floating))]
        mean = {k: np.mean([r[k] for r in sub]) for k in keys}
        sd = {k: np.std([r[k] for r in sub], ddof=1) if len(sub) > 1 else 0 for k in keys}
        out.write(line(dict(mean, candidate=b, seed="mean"), sd))
print(open(os.path.join(a.out, "table.md")).read())

if a.png or a.fig3b:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

if a.png:
    grid = np.linspace(0, a.strain, 201)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, b in enumerate(cands):
        col = f"C{k}"
        for m, ls in zip(modes, ("-", "--")):
            qs, cs = [], []
            for seed in seeds:
                d = np.genfromtxt(curve(b, seed, m, a.strain), delimiter=",", names=True)
                e = np.abs(d["eps1"])
                qs.append(np.interp(grid, e, d["q_over_sigma0"]))
                cs.append(np.interp(grid, e, d["cohesive_fraction"]))
            lab = f"{b}, {m}"
            ax[0].plot(100 * grid, np.mean(qs, axis=0), ls, color=col, lw=1, label=lab)
            ax[1].plot(100 * grid, np.mean(cs, axis=0), ls, color=col, lw=1, label=lab)
    ax[0].set_ylabel("q/σ0, mean over the seeds")
    ax[1].set_ylabel("cohesive fraction of the contacts, mean over the seeds")
    for x in ax:
        x.set_xlabel("|ε1| (%)")
        x.grid(alpha=0.3)
    ax[1].legend(fontsize=7, title=f"candidate (seeds {a.seeds})", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)

if a.fig3b:
    seed = seeds[0]
    states = []
    for b in cands:
        state = curve(b, seed, "compression", 0.03)[:-4] + ".h5"
        states.append(f"{b}, seed {seed}, eps1 3 %={state}")
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run(["/usr/bin/python3", os.path.join(here, "..", "scripts", "biaxial_figures.py"),
                    "revs", a.fig3b] + states, check=True)
