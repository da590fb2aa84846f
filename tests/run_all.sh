#!/usr/bin/env bash
# make test: the unit and tool tests (gtest binary), then each pipeline suite
# of TEST_SUITES (make targets: incremental recomputation and reports on a
# tiny scale, all chapters at SCALE=ci with the reports opened in headless
# Chromium, the Slurm run). A suite counts as one test. The last line is
# "N passed, M failed"; the exit code is non-zero if anything failed.
#   tests/run_all.sh TEST_BINARY "SUITES..."   (LAB_BIN and BUILD in the environment)
set -u
cd "$(dirname "$0")/.."
test_bin=$1
suites=${2-}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} "$test_bin" | tee "$log"
unit_rc=${PIPESTATUS[0]}
counts=$(tail -1 "$log" | sed -n 's/^\([0-9]*\) passed, \([0-9]*\) failed.*/\1 \2/p')
if [ -z "$counts" ]; then echo "the test binary did not report its counts"; counts="0 1"; fi
read -r passed failed <<< "$counts"
[ "$unit_rc" = 0 ] || [ "$failed" -gt 0 ] || failed=1
for s in $suites; do
  echo "== make $s"
  start=$(date +%s)
  if make --no-print-directory "$s" BUILD="${BUILD:-release}"; then
    passed=$((passed + 1)); echo "== make $s: passed ($(( $(date +%s) - start )) s)"
  else
    failed=$((failed + 1)); echo "== make $s: FAILED ($(( $(date +%s) - start )) s)"
  fi
done
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
