#!/usr/bin/env python3
"""Active lanes of the DEM kernel's instructions (issue 7), from ncu's per-instruction table
(kernel_profile.sh's sass.csv.gz: "Instructions Executed" per warp, "Thread Instructions
Executed" per lane):
    /usr/bin/python3 perf/gpu/lane_use.py perf/data/ncu_cell_owner/sass.csv.gz
Instructions executed equally often run in one code path; the pair loop's two unrolled
halves (one listed pair each) are the two most-executed counts that hold shared-memory atomic
adds (ATOMS.ADD). For those, the instructions by
their mean active lanes, and what the ones under 30 lanes (the touching pairs' path: law,
roundings, atomics) would issue packed into full warps: their thread instructions / 32
(docs/performance.md, "What limits the Cuda kernel").
"""
import collections, csv, gzip, io, sys

rows = list(csv.reader(io.TextIOWrapper(gzip.open(sys.argv[1]), 'utf-8')))
head, data = rows[1], rows[2:]
warp_col, thread_col = head.index('Instructions Executed'), head.index('Thread Instructions Executed')
source_col = head.index('Source')
instr = [(float(r[warp_col] or 0), float(r[thread_col] or 0), r[source_col]) for r in data]
atomic_counts = {w for w, _, text in instr if 'ATOMS.ADD' in text}
instr = [(w, t) for w, t, _ in instr if w > 0]
total = sum(w for w, _ in instr)
print(f'{total:.3e} warp instructions, {sum(t for _, t in instr) / 32 / total:.3f} of their lanes active')
by_count = collections.Counter()
for w, _ in instr:
    by_count[w] += 1
loop_counts = sorted(sorted(atomic_counts & set(by_count), key=lambda c: c * by_count[c])[-2:])
partial_warp = partial_thread = 0.0
for count in loop_counts:
    groups = collections.defaultdict(lambda: [0, 0.0, 0.0])
    for w, t in instr:
        if w == count:
            g = groups[round(t / w)]
            g[0] += 1; g[1] += w; g[2] += t
    for lanes in sorted(groups):
        n, w, t = groups[lanes]
        print(f'executed {count:.0f} times: {n:3d} instructions with {lanes:2d} lanes, '
              f'{w:.3e} warp instructions')
        if lanes < 30:
            partial_warp += w; partial_thread += t
packed = partial_thread / 32
print(f'under 30 lanes: {partial_warp:.3e} warp instructions, {packed:.3e} packed into full warps, '
      f'{(partial_warp - packed) / total * 100:.1f} % of all fewer')
