#!/usr/bin/env python3
"""Where the DEM kernel's time goes, by source line (issue 7): joins ncu's per-instruction
stall samples (kernel_profile.sh's sass.csv.gz) with nvdisasm's line table of the same
machine code (sass_lines.sh's dem_lines.sass.gz).
    /usr/bin/python3 perf/gpu/sass_lines.py dem_lines.sass.gz sass.csv.gz [KEPT.sass.gz] [--classes]
Prints the 60 lines with the most stall samples, then the instructions and samples by
execution-count class (pair loop, motion update, per-step code, one warp a step: mostly the
cell owner's update, rarer paths; --classes: the busiest lines of each), the fp64
arithmetic executed, and the opcodes of the busiest lines per warp-iteration of the pair
loop. perf/data/ncu_gathers/ and perf/data/ncu_disc_records/ hold the two files of the
profiles docs/performance.md quotes (the fp64 kernel's section only: the third argument
writes it).
"""
import collections, csv, gzip, os, re, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sass_loops import atomic_loops  # the innermost loops with shared-memory atomics
args = [a for a in sys.argv[1:] if not a.startswith('--')]  # (the files; --classes apart)
# The kernel's section in nvdisasm's listing of the whole cubin: .text.<mangled name>.
WANT = ('DemAdvanceKernel', 'CudaEddE', 'LaunchBoundsILj128ELj4EE')
sections, sections_head, name = {}, {}, None
for text in gzip.open(args[0], 'rt'):
    if text.lstrip().startswith('.section') and '.text.' in text:
        name = text.split('.text.', 1)[1].split(',')[0].strip().strip('"')
        sections[name] = []
        sections_head[name] = text
    elif name:
        sections[name].append(text)
fit = [n for n in sections if all(w in n for w in WANT) and 'InScratchLevelILi1' not in n]
fit.sort(key=lambda n: ('constant_memory' not in n, len(n)))
if not fit:
    sys.exit('sass_lines.py: no section of the fp64 DEM kernel in ' + args[0])
print('kernel:', fit[0][:140])
if len(args) > 2:  # keep that section only (what perf/data/ncu_*/ hold)
    with gzip.open(args[2], 'wt') as keep:
        keep.write(sections_head[fit[0]] + ''.join(sections[fit[0]]))
line_of, cur = {}, None
for text in sections[fit[0]]:
    m = re.search(r'line (\d+)', text) if '##' in text else None
    if m:
        f = re.search(r'File "([^"]+)"', text)
        cur = (f.group(1).split('/')[-1] if f else '?') + ':' + m.group(1)
        continue
    a = re.match(r'\s*/\*([0-9a-f]{4,})\*/', text)
    if a and cur:
        line_of[int(a.group(1), 16)] = cur
rows = list(csv.reader(gzip.open(args[1], 'rt')))
hdr, data = rows[1], rows[2:]
ix = {h: i for i, h in enumerate(hdr)}
base = int(data[0][ix['Address']], 16)
stalls = [h for h in hdr if h.startswith('stall_') and 'Not Issued' not in h]
samp, execd, why = collections.Counter(), collections.Counter(), collections.defaultdict(collections.Counter)
rows_by_count = []  # (instructions executed, samples, line, opcode) per instruction
total = 0
for r in data:
    off = int(r[ix['Address']], 16) - base
    key = line_of.get(off, '?')
    s = int(r[ix['Warp Stall Sampling (All Samples)']] or 0)
    total += s
    samp[key] += s
    e = int(r[ix['Instructions Executed']] or 0)
    execd[key] += e
    src = r[ix['Source']].split()
    op = (src[1] if src and src[0].startswith('@') else (src[0] if src else '?'))
    rows_by_count.append((e, s, key, op, off))
    for h in stalls:
        why[key][h] += int(r[ix[h]] or 0)
print(f'{len(line_of)} instructions with a line, {len(data)} in the profile, {total} samples')
for key, s in samp.most_common(60):
    top = ', '.join(f'{h[6:]} {c / max(s, 1) * 100:.0f}%' for h, c in why[key].most_common(3))
    print(f'{s / total * 100:5.1f}%  {execd[key] / 1e6:9.1f}M inst  {key:34s} {top}')

# Classes. The pair loop: the instructions of every innermost loop (a backward branch and its
# target in the listing) that holds shared-memory atomics, as perf/gpu/sass_loops.py finds
# them (the pair strips, and the disc loop, which runs only where the pair arrays
# overflow). The rest by execution count against the team barriers' (BAR.SYNC: once per
# warp and step at each of the step's barriers, the largest BAR count: R S W for S steps of R REVs with
# teams of W warps): the motion update runs about n / (32 W) times as often per warp (n discs:
# 3.1 for 400 discs and W = 4, four passes), the rarer paths (rebuild, checks) less often.
# "Per iteration" divides by the count that most pair-loop instructions share: one pass
# of a warp through its strip, two pairs per lane (the load-ahead is unrolled by two).
listing = sections[fit[0]]
addr_at = {}
for n, text in enumerate(listing):
    a = re.match(r'\s*/\*([0-9a-f]{4,})\*/', text)
    if a:
        addr_at[n] = int(a.group(1), 16)
innermost = atomic_loops(listing)
count_at = {off: e for e, _, _, _, off in rows_by_count}
largest = max(count_at.values())
# Of those loops, the ones that run often: the rebuild's cell-list loops hold atomics too.
in_pair_loop = set()
for a, b in innermost:
    offs = {addr_at[i] for i in range(a, b + 1) if i in addr_at}
    if max(count_at.get(o, 0) for o in offs) > 0.3 * largest:
        in_pair_loop |= offs
stepc = max([e for e, _, _, op, _ in rows_by_count if op.startswith('BAR')] or [1])
top = collections.Counter(e for e, _, _, _, off in rows_by_count
                          if off in in_pair_loop and e > 0.3 * largest).most_common(1)[0][0]
# Per-step code runs in every warp once a step (the barriers' count); code that one warp of the
# team runs once a step, a quarter of that with 128 threads, is mostly the cell owner's update
# (DemAdvanceKernel::updateCell); equilibrium checks every 25 steps and
# rebuilds fall below both. (The profiles before the cell owner,
# ncu_gathers and ncu_disc_records, count this class inside "rarer paths".)
def kind(e, off):
    return ('pair loop' if off in in_pair_loop else 'motion update' if e >= 2 * stepc
            else 'per-step code' if e >= 0.5 * stepc
            else "one warp a step" if e >= 0.15 * stepc else 'rarer paths')
inst, smp = collections.Counter(), collections.Counter()
for e, s_, _, _, off in rows_by_count:
    inst[kind(e, off)] += e
    smp[kind(e, off)] += s_
all_inst = sum(inst.values())
print(f'by execution class (per warp-iteration of the pair loop: {top / 1e6:.2f}M of them):')
for k in ('pair loop', 'motion update', 'per-step code', "one warp a step", 'rarer paths'):
    print(f'  {k:15s} {inst[k] / all_inst * 100:5.1f}% of {all_inst / 1e9:.2f}e9 instructions, '
          f'{smp[k] / max(total, 1) * 100:5.1f}% of samples, {inst[k] / top:6.1f} per iteration')
fp64 = sum(e for e, _, _, op, _ in rows_by_count if op.split('.')[0] in ('DFMA', 'DMUL', 'DADD'))
print(f'fp64 DFMA + DMUL + DADD: {fp64 / 1e9:.2f}e9 warp instructions')
ops = collections.defaultdict(collections.Counter)
for e, _, key, op, _ in rows_by_count:
    ops[key][op] += e
print('busiest lines, instructions per warp-iteration of the pair loop:')
for key, e in execd.most_common(30):
    mix = ' '.join(f'{o}:{c / top:.1f}' for o, c in ops[key].most_common(6))
    print(f'  {key:34s} {e / top:6.1f}  {mix}')
if '--classes' in sys.argv:  # the lines with the most samples in each class
    per, per_s = collections.defaultdict(collections.Counter), collections.defaultdict(collections.Counter)
    for e, s_, key, _, off in rows_by_count:
        per[kind(e, off)][key] += e
        per_s[kind(e, off)][key] += s_
    for k in ('pair loop', 'motion update', 'per-step code', "one warp a step", 'rarer paths'):
        print(f'{k}: lines with the most samples')
        for key, s_ in per_s[k].most_common(12):
            print(f'  {key:34s} {s_ / max(total, 1) * 100:5.2f}% of samples, '
                  f'{per[k][key] / all_inst * 100:5.2f}% of instructions')
