#!/usr/bin/env bash
# expect_failure.sh REGEX COMMAND...: passes when COMMAND exits non-zero AND its output
# matches REGEX (a clear error, not a crash or a silent success).
set -u
regex=$1; shift
out=$("$@" 2>&1); rc=$?
if [ "$rc" -eq 0 ]; then echo "expected failure, got exit 0; output:"; echo "$out"; exit 1; fi
if [ "$rc" -ge 128 ]; then echo "crashed with signal $((rc - 128)); output:"; echo "$out"; exit 1; fi
if ! grep -Eq -- "$regex" <<<"$out"; then echo "message does not match /$regex/:"; echo "$out"; exit 1; fi
echo "ok: exit $rc, message matches /$regex/"
