#!/usr/bin/env bash
# disk_full.sh FEMXDEM TMPDIR: outputs written onto a file system that fills up. Each command
# must end with exit 1 and a message naming the file, without a crash (HDF5 used to crash at
# exit after a failed flush), keep the earlier file of that name byte for byte and leave no
# .part behind. Needs root and a tmpfs mount; exits 77 (CTest: skipped) where it has neither.
set -u
exe=$1 tmp=$2
full=$tmp/full
mkdir -p "$full"
mountpoint -q "$full" && umount "$full"
if [ "$(id -u)" != 0 ] || ! mount -t tmpfs -o size=64k femxdem-full "$full" 2>/dev/null; then
  echo "skipped: mounting a small tmpfs needs root"
  exit 77
fi
trap 'umount "$full" 2>/dev/null' EXIT
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false OMP_WAIT_POLICY=passive
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
"$exe" rev prepare --particles 20 --seed 1 --threads 1 --out "$tmp/rev.h5" > /dev/null || exit 1
# check NAME PATTERN COMMAND...: exit 1, the message matches, no signal, no .part.
check() {
  local name=$1 pattern=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  [ "$rc" = 1 ] || fail "$name: exit $rc, expected 1: $(tail -3 <<< "$out")"
  grep -Eq -- "$pattern" <<< "$out" || fail "$name: message does not match /$pattern/: $(tail -3 <<< "$out")"
  [ -z "$(find "$full" -name '*.part')" ] || fail "$name: left $(find "$full" -name '*.part')"
  echo "ok: $name: $(grep -m1 error <<< "$out")"
}
# Fill the file system, leaving 8 KiB: the REV file (about 14 KiB) is created and its
# writes fail on the way.
echo "the earlier curve" > "$full/c.csv"
echo "the earlier REV" > "$full/q.h5"
dd if=/dev/zero of="$full/filler" bs=1k count=48 2> /dev/null
check "rev deform --out onto a full disk" "q\.h5.*(full|space)" \
  "$exe" rev deform --rev "$tmp/rev.h5" --grad 0,0,0,-1e-4 --threads 1 --out "$full/q.h5"
[ "$(cat "$full/q.h5")" = "the earlier REV" ] || fail "rev deform changed the earlier q.h5"
dd if=/dev/zero of="$full/pad" bs=1k count=8 2> /dev/null # now full: the curve fails too
check "dem biaxial --csv onto a full disk" "c\.csv|o\.h5" \
  "$exe" dem biaxial --rev "$tmp/rev.h5" --strain 0.002 --threads 1 --csv "$full/c.csv" \
  --out "$full/o.h5"
[ "$(cat "$full/c.csv")" = "the earlier curve" ] || fail "dem biaxial changed the earlier c.csv"
rm -f "$full/pad"
check "fem biaxial --out onto a full disk" "full/run|space|full disk" \
  "$exe" fem biaxial --mesh 4x8 --steps 3 --threads 1 --out "$full/run"
[ "$fails" = 0 ] || exit 1
echo "disk full: every command failed cleanly and kept the earlier files"
