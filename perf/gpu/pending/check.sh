#!/usr/bin/env bash
# Device machine, one call (perf/gpu/pending/README.md): unpack the pack that stage_pack.sh
# made with the patched build as the new binary and main's as BASELINE, run the Cuda DEM
# and coupling tests on the patched binary, time it against main (4096 sheared 400-disc
# REVs, fp64 and fp32, two rounds), scan the skin, then profile it with ncu and join the
# samples to source lines. The most important output comes first, so a call cut short
# still says whether the patch is correct and faster.
#   device tool, carry [".gpu"]: bash perf/gpu/pending/check.sh
set -u
mkdir -p .carry && tar xJf .gpu/pack.tar.xz -C .carry
ROUNDS=2 SCAN_BLOCKS="" NCU=0 bash perf/gpu/kernel_profile.sh
SKINS="${SKINS:-0.08 0.1 0.15 0.2 0.3}" ROUNDS=1 bash perf/gpu/skin_scan.sh
CHECK=0 ROUNDS=0 SCAN_BLOCKS="" NCU=1 bash perf/gpu/kernel_profile.sh && bash perf/gpu/sass_lines.sh
