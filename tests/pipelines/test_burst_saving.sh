#!/usr/bin/env bash
# Chapter 5's dense saving around the bursts (CH5_BURST_EVERY, CH5_BURST_TAIL,
# CH5_BURST_ENERGY; pipelines/README.md), checked on make's dry run (no tool
# runs):
#  1. at SCALE=ci, demo and thesis both loose-sample flows run seep with
#     --burst-every and --burst-tail at the scale's values, without
#     --burst-energy (empty: seep's default, E_c*);
#  2. CH5_BURST_ENERGY=2e-8 reaches them, CH5_BURST_EVERY=0 removes the dense
#     saving (and its tail) from them;
#  3. each loose flow depends on the three stamps, so a change reruns it (the
#     stamps themselves: test_incremental.sh).
# What seep saves with these flags: tests/test_flow.cpp (Seep.Burst*).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-burst.XXXXXX")
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# the loose-sample seep commands of the dry run, continuation lines joined
dry() {
  make --no-print-directory -n chapter5 OUT_ROOT="$out" "$@" 2>&1 | sed -e ':a' -e '/\\$/N; s/\\\n//; ta' \
    | grep -E '(^| )bin/seep .* -o [^ ]*/loose/flow_[^ ]*\.h5' || true
}

for scale in ci demo thesis; do
  every=$(make --no-print-directory -s SCALE=$scale OUT_ROOT="$out" --eval 'print-%: ; @echo $($*)' print-CH5_BURST_EVERY)
  tail=$(make --no-print-directory -s SCALE=$scale OUT_ROOT="$out" --eval 'print-%: ; @echo $($*)' print-CH5_BURST_TAIL)
  echo "1. SCALE=$scale: the loose flows save every $every s inside the bursts, tail $tail s"
  [ -n "$every" ] && [ "$every" != 0 ] && [ -n "$tail" ] || fail "SCALE=$scale: no dense saving ($every, $tail)"
  cmds=$(dry SCALE=$scale)
  [ "$(grep -c . <<<"$cmds" || true)" = 2 ] || fail "SCALE=$scale: two loose flows expected, got: $cmds"
  bad=$(grep -v -- " --burst-every $every --burst-tail $tail " <<<"$cmds" || true)
  [ -z "$bad" ] || fail "SCALE=$scale: loose flow without --burst-every $every --burst-tail $tail: $bad"
  if grep -q -- '--burst-energy' <<<"$cmds"; then fail "SCALE=$scale: --burst-energy given: $cmds"; fi
done

echo "2. CH5_BURST_ENERGY=2e-8 reaches the loose flows, CH5_BURST_EVERY=0 removes the dense saving"
[ "$(dry SCALE=ci CH5_BURST_ENERGY=2e-8 | grep -c -- ' --burst-energy 2e-8 ' || true)" = 2 ] || fail "CH5_BURST_ENERGY"
off=$(dry SCALE=ci CH5_BURST_EVERY=0)
[ "$(grep -c . <<<"$off" || true)" = 2 ] || fail "CH5_BURST_EVERY=0 changed the loose flows: $off"
if grep -q -- '--burst-' <<<"$off"; then fail "CH5_BURST_EVERY=0 left a --burst- flag: $off"; fi

echo "3. each loose flow depends on the stamps of the three parameters"
db=$(make --no-print-directory -pn chapter5 SCALE=ci OUT_ROOT="$out" 2>/dev/null || true)
for t in $(dry SCALE=ci | sed -n 's/.* -o \([^ ]*\.h5\).*/\1/p'); do
  line=$(grep -F -- "$t:" <<<"$db" | grep -v '^#' | head -1)
  for p in CH5_BURST_EVERY CH5_BURST_TAIL CH5_BURST_ENERGY; do
    grep -q -- "/.params/$p.param" <<<"$line" || fail "$t does not depend on the $p stamp: $line"
  done
done
echo "test_burst_saving: passed"
