#!/usr/bin/env bash
# A checkpoint continues only the run that wrote it, in make: on the tiny
# scale tests/pipelines/tiny.mk with the thesis scale's checkpoint flags,
#  1. triaxial is killed (SIGKILL) right after its first checkpoint;
#  2. an upstream parameter changes (the sample's F_unb) and make runs again:
#     gen-sample reruns, triaxial finds the old checkpoint, says so and starts
#     anew, and the stabilized states and a probe are made;
#  3. its results equal those of a clean run with the new parameter, file by
#     file outside /provenance;
#  4. the probe killed and rerun with nothing changed resumes its checkpoint
#     (no "starting anew") and still gives the clean run's results;
#  5. no .xmf is left without its .h5 anywhere in the tree.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-resume.XXXXXX")
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
M=(make --no-print-directory SCALE=tiny SCALE_FILE=tests/pipelines/tiny.mk THREADS=1 -j2
   'DYN_FLAGS=--checkpoint-every 100 --resume')
D=$out/run/chapter4/tiny
KILL=$PWD/tests/pipelines/kill_at_checkpoint.sh
probe=probe/eta0.3/theta90.h5
targets() { echo "$1/stable/eta0.2.h5 $1/stable/eta0.3.h5 $1/$probe"; }

echo "1. triaxial killed after its first checkpoint"
"${M[@]}" OUT_ROOT="$out/run" "$D/sample.h5" > "$out/log1" 2>&1 || { cat "$out/log1"; fail "the sample failed"; }
if "${M[@]}" OUT_ROOT="$out/run" "$D/triaxial.h5" RUN="$KILL" > "$out/log1b" 2>&1; then
  cat "$out/log1b"; fail "make succeeded although triaxial was killed"
fi
grep -q 'kill_at_checkpoint: killed' "$out/log1b" || { cat "$out/log1b"; fail "triaxial was not killed at a checkpoint"; }
[ -f "$D/triaxial.ckpt.h5" ] || fail "no checkpoint left by the killed run"

echo "2. the sample's F_unb changes; make reruns gen-sample and starts triaxial anew"
"${M[@]}" OUT_ROOT="$out/run" $(targets "$D") CH4_SAMPLE_FUNB=2e-2 QUIET= > "$out/log2" 2>&1 || { cat "$out/log2"; fail "make after the change failed"; }
grep -q 'bin/gen-sample ' "$out/log2" || fail "gen-sample did not rerun"
grep -q 'triaxial.ckpt.h5: written by another command or from input files that have changed' "$out/log2" \
  || { cat "$out/log2"; fail "triaxial did not start anew on the changed sample"; }
[ ! -f "$D/triaxial.ckpt.h5" ] || fail "the finished run left its checkpoint"

echo "3. the same results as a clean run"
C=$out/clean/chapter4/tiny
"${M[@]}" OUT_ROOT="$out/clean" $(targets "$C") CH4_SAMPLE_FUNB=2e-2 > "$out/log3" 2>&1 || { cat "$out/log3"; fail "the clean run failed"; }
/usr/bin/python3 tests/pipelines/same_results.py "$C" "$D" --label-b "the resumed run" \
  || fail "the run resumed after the change differs from the clean run"

echo "4. the probe killed and rerun unchanged: its checkpoint is resumed"
rm -f "$D/$probe" "$D/${probe%.h5}.xmf"
if "${M[@]}" OUT_ROOT="$out/run" "$D/$probe" CH4_SAMPLE_FUNB=2e-2 RUN="$KILL" > "$out/log4" 2>&1; then
  cat "$out/log4"; fail "make succeeded although the probe was killed"
fi
grep -q 'kill_at_checkpoint: killed' "$out/log4" || { cat "$out/log4"; fail "the probe was not killed at a checkpoint"; }
"${M[@]}" OUT_ROOT="$out/run" $(targets "$D") CH4_SAMPLE_FUNB=2e-2 QUIET= > "$out/log4b" 2>&1 || { cat "$out/log4b"; fail "make after the kill failed"; }
grep -q 'bin/probe ' "$out/log4b" || fail "the probe did not rerun"
grep -q 'starting anew' "$out/log4b" && { cat "$out/log4b"; fail "an unchanged step did not resume its checkpoint"; }
/usr/bin/python3 tests/pipelines/same_results.py "$C" "$D" --label-b "the resumed run" \
  || fail "the resumed run differs from the clean run"

echo "5. every .xmf has its .h5"
orphans=$(find "$out" -name '*.xmf' | while read -r x; do [ -f "${x%.xmf}.h5" ] || echo "$x"; done)
[ -z "$orphans" ] || fail ".xmf without its .h5: $orphans"
echo "test_resume: passed"
