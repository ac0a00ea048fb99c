#!/usr/bin/python3
"""Mohr circles and Mohr-Coulomb lines (paper Fig. 4) from the CSV written by
`femxdem dem mohr-coulomb --circles` (called by `--png`). Usage: plot_mohr.py circles.csv out.png"""
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main(src, png):
    rows = list(csv.DictReader(open(src)))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, state, title in zip(axes, ("peak", "large"), ("(a) peak", "(b) large strain")):
        sel = [r for r in rows if r["state"] == state]
        smax = 0
        for r in sel:
            s1, s3 = float(r["sigma1_over_sigma0"]), float(r["sigma3_over_sigma0"])
            c, rad = 0.5 * (s1 + s3), 0.5 * (s1 - s3)
            t = [math.pi * k / 100 for k in range(101)]
            ax.plot([c + rad * math.cos(a) for a in t], [rad * math.sin(a) for a in t],
                    label="circle %s" % r["circle"])
            smax = max(smax, s1)
        phi, coh = float(sel[0]["phi_deg"]), float(sel[0]["c_over_sigma0"])
        tp = math.tan(math.radians(phi))
        xs = [min(0.0, -coh / tp if tp > 0 else 0.0), 1.1 * smax]
        ax.plot(xs, [x * tp + coh for x in xs], "k-", lw=2,
                label=r"$\tau = \sigma_n \tan\varphi + C$: $\varphi$ = %.1f°, C/$\sigma_0$ = %.2f"
                % (phi, coh))
        ax.axhline(0, color="0.6", lw=0.5)
        ax.axvline(0, color="0.6", lw=0.5)
        ax.set_aspect("equal")
        ax.set_xlabel(r"$\sigma_n/\sigma_0$")
        ax.set_ylabel(r"$\tau/\sigma_0$")
        ax.set_title(title)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    # Written whole or not at all, like every output of femxdem (docs/errors.md).
    part = png + ".part"
    try:
        fig.savefig(part, dpi=130, format="png")
        os.replace(part, png)
    finally:
        if os.path.exists(part):
            os.remove(part)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
