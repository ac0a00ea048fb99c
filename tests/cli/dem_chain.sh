#!/usr/bin/env bash
# dem_chain.sh FEMXDEM TMPDIR: a small REV through `dem biaxial` (CSV columns of issue 3,
# finite values), a test asked beyond what the sample can do (clear message, exit != 0, the
# points before the stop finite), and `dem mohr-coulomb` refusing curves without a plateau.
set -u
exe=$1; tmp=$2/dem_chain; mkdir -p "$tmp"; cd "$tmp" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
"$exe" rev prepare --particles 64 --seed 3 --out rev.h5 --threads 1 > prep.log 2>&1 || fail "prepare: $(cat prep.log)"
"$exe" dem biaxial --rev rev.h5 --mode compression --strain 0.003 --point-every 5e-4 \
  --inertial 1e-4 --csv c.csv --out c.h5 --threads 1 > c.log 2>&1 || fail "compression: $(cat c.log)"
head -1 c.csv | grep -q '^eps1,q_over_sigma0,eps_v,coordination,cohesive_fraction,inertial_number' \
  || fail "CSV header: $(head -1 c.csv)"
[ "$(wc -l < c.csv)" -eq 8 ] || fail "expected 7 points in c.csv"
grep -qi nan c.csv && fail "NaN in c.csv"
grep -q "peak q/sigma0" c.log || fail "no peak line: $(cat c.log)"
"$exe" dem biaxial --rev rev.h5 --mode extension --strain 0.003 --point-every 5e-4 \
  --inertial 1e-4 --csv e.csv --out e.h5 --threads 1 > e.log 2>&1 || fail "extension: $(cat e.log)"
# A test goes on from the final state of an earlier one: its points start where that one
# stopped (eps1 counts from preparation) and go on in the same direction.
"$exe" dem biaxial --rev c.h5 --mode compression --strain 0.004 --point-every 5e-4 \
  --inertial 1e-4 --csv c2.csv --out c2.h5 --threads 1 > c2.log 2>&1 || fail "continued: $(cat c2.log)"
[ "$(wc -l < c2.csv)" -eq 4 ] || fail "expected the start and 2 points in c2.csv: $(cat c2.csv)"
awk -F, 'NR == 2 && ($1 < 0.00299 || $1 > 0.00301) { exit 1 } NR == 4 && ($1 < 0.00399 || $1 > 0.00401) { exit 1 }' c2.csv ||
  fail "continued curve: $(cut -d, -f1 c2.csv | tr '\n' ' ')"
# ... and refuses a test that would first undo that strain, or that has nothing left to do.
"$exe" dem biaxial --rev c.h5 --mode extension --strain 0.003 --inertial 1e-4 --csv x.csv \
  --out x.h5 --threads 1 > x.log 2>&1 && fail "extension of a compressed REV accepted"
grep -q "would first undo that strain" x.log || fail "message: $(cat x.log)"
"$exe" dem biaxial --rev c.h5 --mode compression --strain 0.002 --inertial 1e-4 --csv x.csv \
  --out x.h5 --threads 1 > x.log 2>&1 && fail "a test already done accepted"
grep -q "ask for more than 0.003" x.log || fail "message: $(cat x.log)"
[ -e x.csv ] && fail "a refused test wrote x.csv"
# Beyond what the sample can do: compressed until the cell would be too thin, or the lateral
# stress is lost on the way; either way a message, a non-zero exit and finite points.
"$exe" dem biaxial --rev rev.h5 --mode compression --strain 0.85 --point-every 0.01 \
  --inertial 1e-3 --csv big.csv --out big.h5 --threads 1 > big.log 2>&1 && fail "expected failure"
grep -Eq "stopped at eps1 = .*test is incomplete" big.log || fail "message: $(cat big.log)"
grep -qi nan big.csv && fail "NaN in big.csv"
out=$("$exe" dem mohr-coulomb --compression c.csv --extension e.csv 2>&1) && fail "mohr-coulomb accepted curves without plateau"
grep -q "does not reach |eps1| > 0.04" <<<"$out" || fail "mohr-coulomb message: $out"
# Several pairs (one a seed): each pair's sets, then their mean and spread. Two copies of one
# pair spread by nothing; two different pairs give the mean of their own angles.
out=$("$exe" dem mohr-coulomb --compression c.csv c.csv --extension e.csv e.csv --large-strain 0.002 2>&1) ||
  fail "mohr-coulomb of two pairs: $out"
grep -Eq "peak +phi = [-0-9.]+ \+- 0\.00 deg" <<<"$out" || fail "two equal pairs spread: $out"
out=$("$exe" dem mohr-coulomb --compression c.csv c2.csv --extension e.csv e.csv --large-strain 0.002 2>&1) ||
  fail "mohr-coulomb of two different pairs: $out"
awk '/^  peak        \(I, II\)/ && n < 2 { s += $(NF - 4); n++ }
     /^  peak         phi =/ { m = $4 }
     END { if (n != 2 || (s / 2 - m) > 0.01 || (m - s / 2) > 0.01) exit 1 }' <<<"$out" ||
  fail "mean of two pairs' peak angles: $out"
echo "ok"
