#!/usr/bin/env python3
"""The pair loop's body in the DEM kernel's machine code, without a GPU (issue 7): reads the
listing that perf/gpu/sass_offline.sh writes (OUT/dem.sass) and prints, for the fp64
kernel with the shared-memory tag, every innermost loop (a backward branch and its target)
that holds shared-memory atomics, i.e. the pair strips (one per launch variant: with and
without the step sums) and the disc loop: static counts of all its instructions, of its
ATOMS, LDS and global loads/stores. Static counts include paths that rarely run; they are
not executed counts (ncu's, perf/gpu/sass_lines.py).
    bash perf/gpu/sass_offline.sh /tmp/sass && /usr/bin/python3 perf/gpu/sass_loops.py /tmp/sass/dem.sass
"""
import re, sys


def atomic_loops(lines):
    """(first, last) listing-line indices of every innermost loop (a backward branch and
    its target) that holds shared-memory atomics; perf/gpu/sass_lines.py uses it too."""
    label = {}
    for n, t in enumerate(lines):
        m = re.match(r'\s*(\.L_x_\d+):', t)
        if m:
            label[m.group(1)] = n
    loops = []
    for n, t in enumerate(lines):
        m = re.search(r'BRA[^`]*`\((\.L_x_\d+)\)', t)
        if m and m.group(1) in label and label[m.group(1)] < n:
            loops.append((label[m.group(1)], n))
    with_atoms = [l for l in loops if any('ATOMS.' in lines[i] for i in range(l[0], l[1] + 1))]
    return [l for l in with_atoms
            if not any(o != l and l[0] <= o[0] and o[1] <= l[1] for o in with_atoms)]


def main():
    lines, on = [], False
    for text in open(sys.argv[1]):
        if '.text.' in text and ('//' in text.split('.text.')[0] or text.lstrip().startswith('.section')):
            name = text.split('.text.', 1)[1]
            on = ('DemAdvanceKernel' in name and 'CudaEddE' in name and 'InScratchLevelILi0' in name
                  and 'LaunchBoundsILj128ELj4EE' in name and 'constant_memory' in name)
        if on:
            lines.append(text)
    instr = [n for n, t in enumerate(lines) if re.match(r'\s*/\*[0-9a-f]+\*/', t)]
    def count(a, b, what=None):
        return sum(1 for i in instr if a <= i <= b and (what is None or re.search(what, lines[i])))
    innermost = atomic_loops(lines)
    print(f'{len(instr)} instructions in the fp64 shared-memory kernel')
    for a, b in sorted(innermost):
        atoms, lds, lds128, glob = (count(a, b, w) for w in ('ATOMS', ' LDS', r'LDS\.128', 'LDG|STG'))
        print(f'loop at listing lines {a}-{b}: {count(a, b)} instructions, ATOMS {atoms}, '
              f'LDS {lds}, LDS.128 {lds128}, LDG/STG {glob}')


if __name__ == '__main__':
    main()
