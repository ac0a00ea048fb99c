#!/usr/bin/python3
"""What a scripted REV path costs: ten increments of simple shear on one REV, driven three
ways, in alternated rounds (docs/python.md, "Cost of a call").

  cli     ten `femxdem rev deform` processes, each reading the last one's file
  rev     ten Rev.deform calls (the same command in this process, through a file)
  batch   ten RevBatch.deform calls (no file, the REV stays in the batch)

    PYTHONPATH=build/release/python /usr/bin/python3 perf/python_calls.py \
        build/release/apps/femxdem REV.h5 [--rounds 5] [--step 1e-4]

Prints each round's seconds and the medians. Every variant runs on one thread. cli and rev
do the same DEM work and end in the same bits (checked each round). batch keeps the REV in
the batch between increments, as a coupled run does: no file, and no reload, which keeps
only touching contacts and relaxes the REV before the next increment; its end stress is
printed against cli's.
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import femxdem

parser = argparse.ArgumentParser()
parser.add_argument("exe")
parser.add_argument("rev")
parser.add_argument("--rounds", type=int, default=5)
parser.add_argument("--step", type=float, default=1e-4, help="shear increment h_xy per call")
a = parser.parse_args()
femxdem.initialize(threads=1)
start = femxdem.Rev.load(a.rev)
h = np.array([[0.0, a.step], [0.0, 0.0]])
tmp = tempfile.mkdtemp(prefix="femxdem-calls-")


def cli():
    path = a.rev
    for k in range(10):
        nxt = os.path.join(tmp, f"s{k}.h5")
        subprocess.run([a.exe, "rev", "deform", "--rev", path, "--grad", f"0,{a.step!r},0,0",
                        "--out", nxt, "--threads", "1"], check=True, stdout=subprocess.DEVNULL)
        path = nxt
    return femxdem.Rev.load(path)


def rev():
    r = start.copy()
    for _ in range(10):
        r.deform(h)
    return r


def batch():
    b = femxdem.RevBatch([start])
    for _ in range(10):
        b.deform(h)
        b.commit()
    return b.rev(0)


times = {"cli": [], "rev": [], "batch": []}
for round_ in range(a.rounds):
    ends = {}
    for name, f in (("cli", cli), ("rev", rev), ("batch", batch)):
        t = time.perf_counter()
        ends[name] = f()
        times[name].append(time.perf_counter() - t)
    same = np.array_equal(ends["rev"].stress, ends["cli"].stress)
    gap = np.abs(ends["batch"].stress - ends["cli"].stress).max() / start.params["sigma0"]
    print(f"round {round_ + 1}: " + "  ".join(f"{n} {times[n][-1]:.2f} s" for n in times)
          + f"  rev = cli bit for bit: {same}; batch - cli: max |d sigma|/sigma0 {gap:.1e}")
print("medians: " + "  ".join(f"{n} {statistics.median(v):.2f} s" for n, v in times.items()))
