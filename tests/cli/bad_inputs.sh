#!/usr/bin/env bash
# bad_inputs.sh FEMXDEM TMPDIR CASEFILE [FILTER]: the table-driven test of bad inputs.
#
# Every line of CASEFILE (bad_inputs/cases.txt) is one command, nearly always one that must be
# refused, and how it must end:
#   name | expected exit code | regex | arguments after the binary
# The regex (grep -E, case-insensitive) must match the combined stdout and stderr. In the
# arguments, @DATA@ is tests/cli/data, @W@ the case's scratch folder (cwd of the command,
# holding a copy of every fixture file below and of the fixture folders the arguments name),
# @RO@ a folder this user cannot write into (the cases naming it are skipped under root) and
# @EMPTY@ an empty argument. An expected code ending in "+new" lets the case leave new files.
#
# Each case passes when (a) the exit code is the expected one, (b) the command did not die
# of a signal or run past the time limit, (c) its output matches the regex, (d) every file
# of the scratch folder is byte for byte what it was and (e) nothing new is left there (a
# refused command writes nothing, not even a .part). FILTER, a regex of case names, runs
# only those. The fixtures are made once per run in TMPDIR/fixtures: a small prepared REV,
# copies of it damaged one way each (with /usr/bin/python3 and h5py; without h5py the cases
# that need them are skipped, not failed), CSV packings, TOML files, gmsh files, curves of
# dem biaxial and checkpoints of short fem biaxial runs, whole and damaged.
set -u
if [ $# -lt 3 ]; then
  echo "usage: bad_inputs.sh FEMXDEM TMPDIR CASEFILE [FILTER]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
tmp=$2
casefile=$(cd "$(dirname "$3")" && pwd)/$(basename "$3")
filter=${4:-}
data=$here/data
py=/usr/bin/python3
case_timeout=${BAD_INPUTS_TIMEOUT:-60}
# Address-space limit of every case (KiB): a bad input that makes femxdem allocate without
# bound fails at once instead of taking the machine's memory. Dropped where the build
# cannot run under it (a Cuda build reserves a large address space).
mem_limit=${BAD_INPUTS_MEMORY_KIB:-4194304}

[ -x "$exe" ] || { echo "FAIL: $exe is not an executable"; exit 1; }
[ -f "$casefile" ] || { echo "FAIL: no case file $casefile"; exit 1; }
mkdir -p "$tmp" || exit 1
tmp=$(cd "$tmp" && pwd)
fx=$tmp/fixtures
mountpoint -q "$tmp/readonly" 2>/dev/null && umount "$tmp/readonly"
[ -d "$tmp/readonly" ] && chmod u+w "$tmp/readonly"
rm -rf "$fx" "$tmp/cases" "$tmp/readonly" "$tmp/fixtures.log"
mkdir -p "$fx" "$tmp/cases" "$tmp/readonly"
chmod 555 "$tmp/readonly"
# Root writes into any folder whatever its mode: where root may mount, @RO@ is a read-only
# file system instead, which refuses root too; else the @RO@ cases are skipped.
readonly_fs=0
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o ro,size=64k femxdem-ro "$tmp/readonly" 2>/dev/null; then
  readonly_fs=1
  trap 'umount "$tmp/readonly" 2>/dev/null' EXIT
fi

die() {
  echo "FAIL: fixture preparation: $*"
  [ -f "$tmp/fixtures.log" ] && tail -n 20 "$tmp/fixtures.log"
  exit 1
}
fexe() { # femxdem in the fixtures folder, its output in fixtures.log
  (cd "$fx" && OMP_NUM_THREADS=1 "$exe" "$@") >> "$tmp/fixtures.log" 2>&1
}

# --- fixtures without h5py -----------------------------------------------------------------
fexe rev prepare --particles 20 --seed 1 --threads 1 --out rev.h5 || die "rev prepare"
fexe rev prepare --particles 20 --seed 2 --threads 1 --out rev_seed2.h5 || die "rev prepare seed 2"
[ -f "$fx/rev.h5" ] || die "no rev.h5"
size=$(stat -c %s "$fx/rev.h5")
head -c $((size / 2)) "$fx/rev.h5" > "$fx/rev_truncated.h5"
head -c "$size" /dev/zero > "$fx/rev_zeros.h5"
: > "$fx/rev_empty.h5"
printf 'this is not a REV file\n' > "$fx/rev_text.h5"
mkdir -p "$fx/rev_dir.h5"

# Curves of pure-DEM biaxial tests (for dem mohr-coulomb), at I = 1e-4 to be quick.
fexe dem biaxial --rev rev.h5 --mode compression --strain 0.05 --point-every 1e-3 \
  --inertial 1e-4 --threads 1 --csv comp.csv --out comp_final.h5 || die "dem biaxial compression"
fexe dem biaxial --rev rev.h5 --mode extension --strain 0.05 --point-every 1e-3 \
  --inertial 1e-4 --threads 1 --csv ext.csv --out ext_final.h5 || die "dem biaxial extension"
rm -f "$fx/comp_final.h5" "$fx/ext_final.h5"
sed '5s/^\([^,]*\),/\1abc,/' "$fx/comp.csv" > "$fx/curve_abc.csv"         # "0.004abc"
sed '5s/^[^,]*,/nan,/' "$fx/comp.csv" > "$fx/curve_nan.csv"
sed '5s/,[^,]*$//' "$fx/comp.csv" > "$fx/curve_short_row.csv"                 # a column fewer
sed '5s/$/,7/' "$fx/comp.csv" > "$fx/curve_extra_column.csv"                  # a column more
head -n 1 "$fx/comp.csv" > "$fx/curve_header_only.csv"
: > "$fx/curve_empty.csv"
cp "$fx/comp.csv" "$fx/existing.csv" # a user's file that a refused command must keep

# CSV packings: the committed square lattice of 64 discs (cell 12,12), damaged.
cp "$data/square_lattice.csv" "$fx/packing.csv"
tail -n +2 "$data/square_lattice.csv" | sed '1s/0\.75,0\.3877/0.7S,0.3877/' > "$fx/typo_first_row.csv"
sed 's/$/,1/' "$data/square_lattice.csv" | sed '1s/,1$/,w/' > "$fx/four_columns.csv"
sed 's/^5\.25,0\.75,0\.5445$/5.25,0.75,0.5445abc/' "$data/square_lattice.csv" > "$fx/trailing_abc.csv"
sed 's/^5\.25,0\.75,0\.5445$/5.25,0.75,nan/' "$data/square_lattice.csv" > "$fx/nan_radius.csv"
sed 's/^5\.25,0\.75,0\.5445$/inf,0.75,0.5445/' "$data/square_lattice.csv" > "$fx/inf_x.csv"
sed 's/^5\.25,0\.75,0\.5445$/5.25,0.75/' "$data/square_lattice.csv" > "$fx/two_columns.csv"
head -n 1 "$data/square_lattice.csv" > "$fx/header_only.csv"
: > "$fx/empty.csv"
for f in typo_first_row four_columns trailing_abc nan_radius inf_x two_columns; do
  cmp -s "$fx/$f.csv" "$data/square_lattice.csv" && die "$f.csv is not damaged"
done

# TOML files.
printf '[rev.prepare]\nparticles = 20\nout = "unterminated.h5\nseed = 2\n' > "$fx/unterminated.toml"
printf '[rev.prepare]\nparticles = 20\nparticles = 30\nout = "dup.h5"\n' > "$fx/duplicate_key.toml"
printf '[rev.prepare]\nparticles = 20\nparticels = 30\nout = "misspelt.h5"\n' > "$fx/misspelt_key.toml"
printf '[rev.prepare]\nparticles = 20\nout = "a.h5"\n\n[dem.biaxial]\nrev = "rev.h5"\n' > "$fx/two_tables.toml"
printf 'particles = 20\nout = "none.h5"\n' > "$fx/no_table.toml"
printf '[rev.prepar]\nparticles = 20\nout = "x.h5"\n' > "$fx/unknown_table.toml"
printf '[rev.prepare]\nparticles = "many"\nout = "x.h5"\n' > "$fx/bad_value.toml"
printf '[rev.prepare]\nparticles = 20\nmesh = "2x4"\nout = "x.h5"\n' > "$fx/wrong_section_key.toml"
printf '[rev.prepare]\nparticles = 5\nout = "few.h5"\n' > "$fx/few_particles.toml"
printf '[rev.prepare]\nparticles = 20\nout = "x.h5"\nkappa = \n' > "$fx/no_value.toml"
printf '[rev.prepare\nparticles = 20\nout = "x.h5"\n' > "$fx/open_bracket.toml"
: > "$fx/empty.toml"

# gmsh files: garbage, empty, truncated, a triangle, binary, a Q8 without boundary groups, an
# element that names a node that does not exist.
printf '$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\nxyz\n' > "$fx/garbage.msh"
: > "$fx/empty.msh"
if [ -f "$here/../../meshes/biaxial_fd106.msh" ]; then
  m=$here/../../meshes/biaxial_fd106.msh
  head -c $(($(stat -c %s "$m") * 2 / 5)) "$m" > "$fx/truncated.msh"
else
  printf '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n1 0 0 0\n2 1 0 0\n' > "$fx/truncated.msh"
fi
msh22() { # FILE ELEMENT-LINE...: a gmsh 2.2 file of the Q8 nodes of a 1 x 2 rectangle
  local f=$1
  shift
  printf '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n8\n' > "$f"
  printf '%s\n' "1 0 0 0" "2 1 0 0" "3 1 2 0" "4 0 2 0" "5 0.5 0 0" "6 1 1 0" "7 0.5 2 0" \
    "8 0 1 0" '$EndNodes' '$Elements' "$#" "$@" '$EndElements' >> "$f"
}
msh22 "$fx/triangle.msh" "1 2 2 1 1 1 2 3"
printf '$MeshFormat\n2.2 1 8\n$EndMeshFormat\n' > "$fx/binary.msh"
msh22 "$fx/no_groups.msh" "1 16 2 1 1 1 2 3 4 5 6 7 8"
msh22 "$fx/bad_node.msh" "1 16 2 1 1 1 2 3 4 5 6 7 99"

# fem biaxial runs: killed (SIGKILL by the test hook) after the checkpoint of step 2, so
# that the folder holds a resumable checkpoint; an analytic one and coupled ones.
short=(fem biaxial --mesh 1x2 --steps 4 --strain 0.002 --threads 1 --test-kill-after-step 2)
fexe_killed() { (fexe "$@") 2> /dev/null; } # the shell's "Killed" notice is expected
fexe_killed "${short[@]}" --out ck_ana
[ -f "$fx/ck_ana/checkpoint/step_00002/state.h5" ] || die "no checkpoint of the analytic run"
fexe_killed "${short[@]}" --rev rev.h5 --out ck_cpl
[ -f "$fx/ck_cpl/checkpoint/step_00002/rank0.h5" ] || die "no checkpoint of the coupled run"
cp "$fx/rev.h5" "$fx/rev_gone.h5"
fexe_killed "${short[@]}" --rev rev_gone.h5 --out ck_rev_gone
rm -f "$fx/rev_gone.h5" # the run's REV file was deleted since
cp "$fx/rev.h5" "$fx/rev_changed.h5"
fexe_killed "${short[@]}" --rev rev_changed.h5 --out ck_rev_changed
cp "$fx/rev_seed2.h5" "$fx/rev_changed.h5" # and this one replaced by another REV
[ -d "$fx/ck_rev_gone/checkpoint" ] && [ -d "$fx/ck_rev_changed/checkpoint" ] || die "coupled runs"
fexe fem biaxial --mesh 1x2 --steps 2 --strain 0.001 --threads 1 --out ana_done || die "analytic run"
[ -f "$fx/ana_done/results.xdmf" ] || die "the analytic run wrote no results.xdmf"
ck=checkpoint/step_00002
copy_ck() { cp -a "$fx/$1" "$fx/$2"; }
copy_ck ck_ana ck_state_truncated
s=$(stat -c %s "$fx/ck_ana/$ck/state.h5")
head -c $((s / 2)) "$fx/ck_ana/$ck/state.h5" > "$fx/ck_state_truncated/$ck/state.h5"
copy_ck ck_ana ck_state_zeros && head -c "$s" /dev/zero > "$fx/ck_state_zeros/$ck/state.h5"
copy_ck ck_ana ck_state_missing && rm "$fx/ck_state_missing/$ck/state.h5"
copy_ck ck_ana ck_step_empty && rm -rf "$fx/ck_step_empty/$ck" && mkdir "$fx/ck_step_empty/$ck"
copy_ck ck_ana ck_curve_missing && rm "$fx/ck_curve_missing/$ck/curve.csv"
copy_ck ck_ana ck_results_truncated
s=$(stat -c %s "$fx/ck_ana/$ck/results.h5")
head -c $((s / 3)) "$fx/ck_ana/$ck/results.h5" > "$fx/ck_results_truncated/$ck/results.h5"
copy_ck ck_cpl ck_rank_missing && rm "$fx/ck_rank_missing/$ck/rank0.h5"
copy_ck ck_cpl ck_rank_truncated
s=$(stat -c %s "$fx/ck_cpl/$ck/rank0.h5")
head -c $((s / 2)) "$fx/ck_cpl/$ck/rank0.h5" > "$fx/ck_rank_truncated/$ck/rank0.h5"
mkdir -p "$fx/ck_none" && printf 'notes of a user\n' > "$fx/ck_none/notes.txt"
mkdir -p "$fx/user_checkpoint/checkpoint" && printf 'a file of the user\n' > "$fx/user_checkpoint/checkpoint/notes.txt"

# --- fixtures damaged with h5py ------------------------------------------------------------
# Each name is a file or folder of the fixtures that only h5py makes; without h5py the cases
# naming one are skipped.
h5py_fixtures=(rev_contact_oob.h5 rev_contact_negative.h5 rev_self_contact.h5
  rev_sigma0_array.h5 rev_mu_array.h5 rev_kn_string.h5 rev_prepared_array.h5
  rev_nan_radius.h5 rev_negative_radius.h5 rev_zero_radius.h5 rev_inf_x.h5
  rev_detH_negative.h5 rev_detH_zero.h5 rev_nan_H.h5 rev_overlap.h5 rev_no_fn.h5 rev_no_y.h5
  rev_no_H.h5 rev_no_sigma0.h5 rev_no_mu.h5 rev_r_int.h5 rev_i_float.h5 rev_cohesive_float.h5
  rev_H_shape.h5 rev_x_short.h5 rev_vx_short.h5 rev_fn_short.h5 rev_version99.h5
  rev_unprepared.h5 rev_no_particles.h5 rev_sigma0_negative.h5 rev_nan_fn.h5
  ck_options_missing ck_setting_missing ck_setting_garbage ck_u_short ck_u_nan ck_points_columns
  ck_stage_bad ck_rank_shape ck_rank_num_particles ck_rank_neighbour)
have_h5py=1
"$py" -c "import h5py, numpy" 2> /dev/null || have_h5py=0
if [ "$have_h5py" = 1 ]; then
  for d in ck_options_missing ck_setting_missing ck_setting_garbage ck_u_short ck_u_nan \
    ck_points_columns ck_stage_bad; do copy_ck ck_ana "$d"; done
  for d in ck_rank_shape ck_rank_num_particles ck_rank_neighbour; do copy_ck ck_cpl "$d"; done
  "$py" - "$fx" >> "$tmp/fixtures.log" 2>&1 <<'PY' || die "h5py fixtures"
import os, shutil, sys
import h5py, numpy as np

fx = sys.argv[1]
os.chdir(fx)

def rev(name, change):
    shutil.copy("rev.h5", name)
    with h5py.File(name, "r+") as f:
        change(f)

def replace(f, path, data):
    del f[path]
    f[path] = data

def setitem(path, index, value):
    def change(f):
        d = f[path][()]
        d[index] = value
        replace(f, path, d)
    return change

def attr(name, value):
    def change(f):
        del f.attrs[name]
        if value is not None:
            f.attrs[name] = value
    return change

n = 20
rev("rev_contact_oob.h5", setitem("contacts/j", 0, 999))
rev("rev_contact_negative.h5", setitem("contacts/i", 0, -1))
def self_contact(f):
    i = f["contacts/i"][()]
    j = f["contacts/j"][()]
    j[0] = i[0]
    replace(f, "contacts/j", j)
rev("rev_self_contact.h5", self_contact)
rev("rev_sigma0_array.h5", attr("sigma0", np.array([1.0, 1.0])))
rev("rev_mu_array.h5", attr("mu", np.array([0.5, 0.5, 0.5])))
rev("rev_kn_string.h5", attr("kn", "1000"))
rev("rev_prepared_array.h5", attr("prepared", np.array([1, 1], dtype=np.int64)))
rev("rev_sigma0_negative.h5", attr("sigma0", -1.0))
rev("rev_nan_radius.h5", setitem("particles/r", 3, np.nan))
def negative_radius(f):
    r = f["particles/r"][()]
    r[3] = -r[3]
    replace(f, "particles/r", r)
rev("rev_negative_radius.h5", negative_radius)
rev("rev_zero_radius.h5", setitem("particles/r", 3, 0.0))
rev("rev_inf_x.h5", setitem("particles/x", 2, np.inf))
rev("rev_nan_fn.h5", setitem("contacts/fn", 1, np.nan))
def det_negative(f):
    H = f["cell/H"][()]
    H[0, 0] = -H[0, 0]
    replace(f, "cell/H", H)
rev("rev_detH_negative.h5", det_negative)
def det_zero(f):
    H = f["cell/H"][()]
    H[1, :] = 0.0
    replace(f, "cell/H", H)
rev("rev_detH_zero.h5", det_zero)
rev("rev_nan_H.h5", setitem("cell/H", (0, 1), np.nan))
def overlap(f):
    # disc 1 moved onto disc 0: the two overlap by far more than any contact does
    for k in ("x", "y"):
        d = f["particles/" + k][()]
        d[1] = d[0] + 0.01
        replace(f, "particles/" + k, d)
rev("rev_overlap.h5", overlap)
rev("rev_no_fn.h5", lambda f: f.__delitem__("contacts/fn"))
rev("rev_no_y.h5", lambda f: f.__delitem__("particles/y"))
rev("rev_no_H.h5", lambda f: f.__delitem__("cell/H"))
rev("rev_no_sigma0.h5", attr("sigma0", None))
rev("rev_no_mu.h5", attr("mu", None))
rev("rev_r_int.h5", lambda f: replace(f, "particles/r", np.ones(n, dtype=np.int32)))
rev("rev_i_float.h5", lambda f: replace(f, "contacts/i", f["contacts/i"][()].astype(np.float64)))
rev("rev_cohesive_float.h5",
    lambda f: replace(f, "contacts/cohesive", f["contacts/cohesive"][()].astype(np.float64)))
rev("rev_H_shape.h5", lambda f: replace(f, "cell/H", f["cell/H"][()].reshape(4)[:3]))
rev("rev_x_short.h5", lambda f: replace(f, "particles/x", f["particles/x"][()][:-1]))
rev("rev_vx_short.h5", lambda f: replace(f, "particles/vx", f["particles/vx"][()][:5]))
rev("rev_fn_short.h5", lambda f: replace(f, "contacts/fn", f["contacts/fn"][()][:-1]))
rev("rev_version99.h5", attr("format_version", np.int64(99)))
rev("rev_unprepared.h5", attr("prepared", np.int64(0)))
def no_particles(f):
    for k in ("x", "y", "r", "vx", "vy", "omega"):
        replace(f, "particles/" + k, np.zeros(0))
    for k, t in (("i", np.int32), ("j", np.int32), ("fn", np.float64), ("ft", np.float64),
                 ("cohesive", np.uint8)):
        replace(f, "contacts/" + k, np.zeros(0, dtype=t))
rev("rev_no_particles.h5", no_particles)

ck = "checkpoint/step_00002"
def state(folder, change, name="state.h5"):
    with h5py.File(os.path.join(folder, ck, name), "r+") as f:
        change(f)
def del_options(f):
    del f["options"]
state("ck_options_missing", del_options)
state("ck_setting_missing", lambda f: f["options"].attrs.__delitem__("mesh"))
def garbage_setting(f):
    del f["options"].attrs["steps"]
    f["options"].attrs["steps"] = np.bytes_(b"four")
state("ck_setting_garbage", garbage_setting)
state("ck_u_short", lambda f: replace(f, "fem/solver/u", f["fem/solver/u"][()][:5]))
state("ck_u_nan", setitem("fem/solver/u", 3, np.nan))
state("ck_points_columns", lambda f: replace(f, "fem/points", f["fem/points"][()][:, :9]))
def bad_stage(f):
    del f["fem/solver"].attrs["stage"]
    f["fem/solver"].attrs["stage"] = np.int64(7)
state("ck_stage_bad", bad_stage)
b = "material/batch/"
state("ck_rank_shape", lambda f: replace(f, b + "sx", f[b + "sx"][()][:, :10]), "rank0.h5")
state("ck_rank_num_particles", setitem(b + "num_particles", 0, 100000), "rank0.h5")
state("ck_rank_neighbour", setitem(b + "nb_j", 0, 99999), "rank0.h5")
print("h5py fixtures written")
PY
  for f in "${h5py_fixtures[@]}"; do [ -e "$fx/$f" ] || die "h5py did not make $f"; done
else
  echo "note: $py has no h5py: the cases that need damaged HDF5 files are skipped"
fi

# The limit is kept only where a command that reads a REV runs under it.
if ! (ulimit -v "$mem_limit" && cd "$fx" && "$exe" rev info --rev rev.h5) > /dev/null 2>&1; then
  echo "note: femxdem does not run under an address-space limit of $mem_limit KiB; no limit"
  mem_limit=unlimited
fi
# Checksums of the fixtures: a case must find them as they were made.
(cd "$fx" && find . -type f -print0 | sort -z | xargs -0 sha256sum) > "$tmp/fixtures.sha256"

# --- the cases -----------------------------------------------------------------------------
fixture_files=() fixture_dirs=()
for f in "$fx"/*; do
  if [ -d "$f" ]; then fixture_dirs+=("$(basename "$f")"); else fixture_files+=("$f"); fi
done
snapshot() { # FOLDER PREFIX: PREFIX.tree (every entry and its type), PREFIX.sum (sha256)
  (cd "$1" && find . -mindepth 1 -printf '%y %p\n' | LC_ALL=C sort) > "$2.tree"
  (cd "$1" && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 -r sha256sum |
    awk '{ h = $1; sub(/^[^ ]+  /, ""); print $0 "\t" h }' | LC_ALL=C sort) > "$2.sum"
}
root=0
[ "$(id -u)" = 0 ] && root=1
later() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a > b) }'; } # A > B, decimals

# run_case N: case N of the table; writes cases/N.result (what to print), then cases/N.status
# (ok, fail or skip).
run_case() {
  local i=$1 name=${names[$1]} want=${wants[$1]} regex=${regexes[$1]} argtext=${argtexts[$1]}
  local w=$tmp/cases/$1 log=$tmp/cases/$1.log out=$tmp/cases/$1.result allow_new=0 skip="" f a
  [[ $want == *+new ]] && allow_new=1 && want=${want%+new}
  if [ "$have_h5py" = 0 ]; then
    for f in "${h5py_fixtures[@]}"; do
      [[ $argtext == *"@W@/$f"* ]] && skip="needs $f, made with h5py (not in $py)"
    done
  fi
  [[ $argtext == *@RO@* ]] && [ "$root" = 1 ] && [ "$readonly_fs" = 0 ] &&
    skip="runs as root, which may write into any folder, and cannot mount a read-only one"
  if [ -n "$skip" ]; then
    echo "skip $name: $skip" > "$out"
    echo skip > "$out.status"
    return
  fi
  # Every fixture file, and the fixture folders the arguments name (the checkpoint folders
  # are the bulk of the fixtures; a command only reaches the folders it is given).
  mkdir -p "$w" && cp -a "${fixture_files[@]}" "$w/"
  for f in "${fixture_dirs[@]}"; do
    [[ $argtext =~ @W@/$f(/|[[:space:]]|$) ]] && cp -a "$fx/$f" "$w/"
  done
  local words args=()
  read -r -a words <<< "$argtext"
  for a in "${words[@]}"; do
    a=${a//@DATA@/$data}
    a=${a//@W@/$w}
    a=${a//@RO@/$tmp/readonly}
    [ "$a" = "@EMPTY@" ] && a=""
    args+=("$a")
  done
  snapshot "$w" "$log.before"
  local t0 t1 rc secs
  t0=$(date +%s.%N)
  (cd "$w" && ulimit -v "$mem_limit" && export OMP_NUM_THREADS=1 &&
    exec timeout -k 5 "$case_timeout" "$exe" "${args[@]}") > "$log" 2>&1 < /dev/null
  rc=$?
  t1=$(date +%s.%N)
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
  snapshot "$w" "$log.after"
  local why=()
  if { [ "$rc" = 124 ] || [ "$rc" = 137 ]; } && ! later "$case_timeout" "$secs"; then
    why+=("timed out after $case_timeout s")
  elif [ "$rc" -ge 128 ]; then
    why+=("crashed (signal $((rc - 128)))")
  elif [ "$rc" = 126 ] || [ "$rc" = 127 ]; then
    why+=("femxdem could not be started (exit $rc)")
  elif [ "$rc" != "$want" ]; then
    why+=("exit $rc, expected $want")
  fi
  grep -Eiq -- "$regex" "$log" || why+=("output does not match /$regex/")
  local removed added changed
  # A .part that was there before is femxdem's own scratch of an interrupted write (a killed
  # run's results.h5.part): a resume may replace or remove it (docs/errors.md). Every other
  # file is the user's.
  removed=$(LC_ALL=C comm -23 "$log.before.tree" "$log.after.tree" | cut -c3- | grep -v '\.part$')
  added=$(LC_ALL=C comm -13 "$log.before.tree" "$log.after.tree" | cut -c3-)
  changed=$(LC_ALL=C join -t "$(printf '\t')" "$log.before.sum" "$log.after.sum" |
    awk -F '\t' '$2 != $3 { print $1 }' | grep -v '\.part$')
  [ -n "$removed" ] && why+=("removed: $(echo $removed)")
  [ -n "$changed" ] && why+=("changed: $(echo $changed)")
  if [ -n "$added" ] && [ "$allow_new" = 0 ]; then
    grep -q '\.part$' <<< "$added" && why+=("left a .part file")
    why+=("new: $(echo $added)")
  fi
  local slow=""
  later "$secs" 5 && slow=" (${secs} s)"
  if [ ${#why[@]} = 0 ]; then
    echo "ok   $name$slow" > "$out"
    echo ok > "$out.status"
    [ -n "${BAD_INPUTS_KEEP:-}" ] || rm -rf "$w" "$log" "$log".before.* "$log".after.*
  else
    local reason
    reason=$(printf '%s; ' "${why[@]}")
    {
      echo "FAIL $name: ${reason%; }$slow"
      echo "     femxdem ${argtext}"
      head -n 15 "$log" | sed 's/^/     | /'
    } > "$out"
    echo fail > "$out.status"
    [ -n "${BAD_INPUTS_KEEP:-}" ] || rm -rf "$w" "$log".before.* "$log".after.*
  fi
}

# The table: name | exit | regex | arguments. The regex is everything between the second
# separator and the last one, so it may hold " | " itself.
names=() wants=() regexes=() argtexts=() problems=() problem_lines=()
declare -A seen
line_no=0 n=0
while IFS= read -r line || [ -n "$line" ]; do
  line_no=$((line_no + 1))
  [[ $line =~ ^[[:space:]]*(#|$) ]] && continue
  [[ $line == *" |" ]] && line="$line " # no arguments, the trailing blank trimmed
  name=${line%% | *}
  rest=${line#* | }
  want=${rest%% | *}
  rest=${rest#* | }
  regex=${rest% | *}
  argtext=${rest##* | }
  name=$(sed 's/^[[:space:]]*//; s/[[:space:]]*$//' <<< "$name")
  want=$(tr -d '[:space:]' <<< "$want")
  if [ "$rest" = "$line" ] || [ "$regex" = "$rest" ] || ! [[ $want =~ ^[0-9]+(\+new)?$ ]]; then
    problems+=("line $line_no of $casefile is not 'name | exit | regex | arguments': $line")
    problem_lines+=("line $line_no of the table")
    continue
  fi
  if [ -n "${seen[$name]:-}" ]; then
    problems+=("line $line_no of $casefile: the name '$name' is that of line ${seen[$name]}")
    problem_lines+=("line $line_no of the table")
    continue
  fi
  seen[$name]=$line_no
  if [ -n "$filter" ] && ! grep -Eq -- "$filter" <<< "$name"; then continue; fi
  n=$((n + 1))
  names[$n]=$name wants[$n]=$want regexes[$n]=$regex argtexts[$n]=$argtext
done < "$casefile"

# Cases run BAD_INPUTS_JOBS at a time (default 4: a refused command mostly waits for MPI to
# start, with little CPU); they print in the order of the table.
jobs_max=${BAD_INPUTS_JOBS:-4}
exe_stamp=$(stat -c '%Y %s' "$exe")
passed=0 failed=0 skipped=0 printed=1
failures=()
flush() {
  while [ "$printed" -le "$n" ] && [ -f "$tmp/cases/$printed.result.status" ]; do
    cat "$tmp/cases/$printed.result"
    case $(cat "$tmp/cases/$printed.result.status") in
    ok) passed=$((passed + 1)) ;;
    skip) skipped=$((skipped + 1)) ;;
    *) failed=$((failed + 1)) failures+=("${names[$printed]}") ;;
    esac
    printed=$((printed + 1))
  done
}
running=0
for ((i = 1; i <= n; i++)); do
  while [ "$running" -ge "$jobs_max" ]; do
    wait -n
    running=$((running - 1))
    flush
  done
  run_case "$i" &
  running=$((running + 1))
done
wait
flush
for ((k = 0; k < ${#problems[@]}; k++)); do
  echo "FAIL ${problems[$k]}"
  failed=$((failed + 1)) failures+=("${problem_lines[$k]}")
done

# The fixtures themselves must not have changed (the cases work on copies).
(cd "$fx" && sha256sum --quiet -c "$tmp/fixtures.sha256") > /dev/null 2>&1 || {
  echo "FAIL: the fixtures in $fx changed during the run"
  failed=$((failed + 1)) failures+=("fixtures")
}
[ "$(stat -c '%Y %s' "$exe")" = "$exe_stamp" ] ||
  echo "note: $exe changed during the run; the results mix two builds"
echo "bad inputs: $((n + ${#problems[@]})) cases, $passed passed, $failed failed, $skipped skipped"
if [ "$failed" -gt 0 ]; then
  printf '  failed: %s\n' "${failures[@]}"
  exit 1
fi
[ "$n" -gt 0 ] || { echo "FAIL: no case ran"; exit 1; }
exit 0
