#!/usr/bin/env bash
# iso_tangents.sh FEMXDEM REV.h5: the three tangents of an isotropic REV and their relative
# differences (Frobenius), as quoted in docs/tangents.md.
set -euo pipefail
exe=$1 rev=$2
out=$(mktemp -d)
run() { OMP_PROC_BIND=false OMP_WAIT_POLICY=passive "$exe" rev tangent --rev "$rev" --threads 1 "$@"; }
run --method initial | tee "$out/initial"
run --method frozen | tee "$out/frozen"
run --method numerical | tee "$out/numerical"
run --method numerical --central | tee "$out/central"
run --method numerical --central --eps 1e-6 | tee "$out/central_1e-6"
/usr/bin/python3 - "$out" <<'PY'
import sys, numpy as np
d = sys.argv[1]
def mat(name):
    rows = [l.split()[1:5] for l in open(f"{d}/{name}") if l.startswith("  s_")][:4]
    return np.array(rows, float)
ref = mat("central")
for n in ["initial", "frozen", "numerical", "central_1e-6"]:
    print(f"|{n} - central(1e-5)|_F / |central(1e-5)|_F = {np.linalg.norm(mat(n) - ref) / np.linalg.norm(ref):.2e}")
f = mat("frozen")
print(f"|frozen - frozen^T|_F / |frozen|_F = {np.linalg.norm(f - f.T) / np.linalg.norm(f):.2e} (Cauchy; dP/dF is symmetric)")
PY
rm -rf "$out"
