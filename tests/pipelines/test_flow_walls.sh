#!/usr/bin/env bash
# The chapters' wall condition of the flow (FLOW_WALLS, pipelines/README.md
# "Flow walls"), checked on make's dry run of chapters 3 and 5 and the outlook
# (no tool runs):
#  1. at SCALE=ci and SCALE=thesis every seep command has --slip-walls, in
#     both chapters and the outlook;
#  2. FLOW_WALLS= (no-slip) reaches the same commands and removes it;
#  3. every seep target lists the FLOW_WALLS stamp among its prerequisites, so
#     a change reruns the flows (the stamps themselves: test_incremental.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-flow-walls.XXXXXX")
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# seep commands of the dry run, continuation lines joined
dry() {
  make --no-print-directory -n chapter3 chapter5 outlook OUT_ROOT="$out" "$@" 2>&1 | sed -e ':a' -e '/\\$/N; s/\\\n//; ta' \
    | grep -E '(^| )bin/seep ' || true
}

for scale in ci thesis; do
  echo "1. SCALE=$scale: every seep command has --slip-walls"
  cmds=$(dry SCALE=$scale)
  n=$(grep -c . <<<"$cmds" || true)
  grep -q "/chapter3/$scale/seep/" <<<"$cmds" && grep -q "/chapter5/$scale/" <<<"$cmds" && grep -q "/outlook/$scale/" <<<"$cmds" \
    || fail "SCALE=$scale: seep commands of both chapters expected, got: $cmds"
  without=$(grep -v -- ' --slip-walls ' <<<"$cmds" || true)
  [ -z "$without" ] || fail "SCALE=$scale: seep without --slip-walls: $without"
  echo "   $n seep commands"

  echo "2. SCALE=$scale FLOW_WALLS=: the same commands, no-slip"
  noslip=$(dry SCALE=$scale FLOW_WALLS=)
  [ "$(grep -c . <<<"$noslip" || true)" = "$n" ] || fail "FLOW_WALLS= changed the number of seep commands"
  if grep -q -- '--slip-walls' <<<"$noslip"; then fail "FLOW_WALLS= left --slip-walls: $noslip"; fi
done

echo "3. every seep target depends on the FLOW_WALLS stamp"
targets=$(dry SCALE=ci | sed -n 's/.* -o \([^ ]*\.h5\).*/\1/p')
[ -n "$targets" ] || fail "no seep targets in the dry run"
db=$(make --no-print-directory -pn chapter3 chapter5 outlook SCALE=ci OUT_ROOT="$out" 2>/dev/null || true)
for t in $targets; do
  line=$(grep -F -- "$t:" <<<"$db" | grep -v '^#' | head -1)
  grep -q -- "/.params/FLOW_WALLS.param" <<<"$line" || fail "$t does not depend on the FLOW_WALLS stamp: $line"
done
echo "test_flow_walls: passed ($(wc -w <<<"$targets") targets)"
