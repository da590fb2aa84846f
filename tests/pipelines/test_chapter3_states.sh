#!/usr/bin/env bash
# Chapter 3's two strain lists (pipelines/chapter3.mk), checked on make's dry
# run (no tool runs):
#  1. at SCALE=ci, demo and thesis triaxial saves every CH3_STRAINS state,
#     chains and the three autocorr phases run on each, porenet and transport
#     only at CH3_NETWORK_STRAINS;
#  2. one chains run per sample takes all its states in strain order (Fig. 3.8);
#  3. a network strain that is not a saved state, or a list that does not
#     start with the isotropic state, is refused with a one-line error;
#  4. a changed CH3_NETWORK_STRAINS adds or drops network targets only: the
#     states, chains and autocorr commands are the same.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-ch3-states.XXXXXX")
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# the dry run's commands, continuation lines joined
dry() { make --no-print-directory -n chapter3 OUT_ROOT="$out" PVBATCH= "$@" 2>&1 | sed -e ':a' -e '/\\$/N; s/\\\n//; ta'; }
count() { grep -cE "$1" <<<"$2" || true; }

for scale in ci demo thesis; do
  cmds=$(dry SCALE=$scale)
  strains=$(sed -n 's/.*bin\/triaxial .*--save-strain \([^ ]*\) .*/\1/p' <<<"$cmds" | head -1)
  [ -n "$strains" ] || fail "SCALE=$scale: no triaxial command with --save-strain"
  ns=$(tr ',' '\n' <<<"$strains" | grep -c .)
  samples=$(count 'bin/triaxial ' "$cmds")
  [ "$samples" = 3 ] || fail "SCALE=$scale: $samples triaxial tests, expected 3"
  echo "1. SCALE=$scale: $ns states per sample ($strains)"
  [ "$ns" -ge 5 ] || fail "SCALE=$scale: $ns states per sample, at least 5 expected for the curves"
  chains=$(count "bin/chains .*states/e[0-9.]+_strain[0-9.]+\.h5 -o [^ ]*/chains/e" "$cmds")
  [ "$chains" = $((3 * ns)) ] || fail "SCALE=$scale: $chains chains runs on single states, expected $((3 * ns))"
  ac=$(count 'bin/autocorr ' "$cmds")
  [ "$ac" = $((9 * ns)) ] || fail "SCALE=$scale: $ac autocorr runs, expected $((9 * ns))"
  nets=$(count "bin/porenet .*/states/e" "$cmds")
  tr_=$(count "bin/transport .*/porenet/e[0-9.]+_strain[0-9.]+\.h5 --theta" "$cmds")
  [ "$nets" = 12 ] && [ "$tr_" = 12 ] || fail "SCALE=$scale: $nets porenet and $tr_ linear-map transport runs, expected 12 (3 samples x 4 strains)"

  echo "2. SCALE=$scale: one chains series per sample over its $ns states in order"
  series=$(grep -E 'bin/chains .* -o [^ ]*/chains/series_e' <<<"$cmds" || true)
  [ "$(grep -c . <<<"$series")" = 3 ] || fail "SCALE=$scale: chains series: $series"
  while read -r line; do
    got=$(grep -oE '_strain[0-9.]+\.h5' <<<"$line" | sed 's/_strain\(.*\)\.h5/\1/' | paste -sd, -)
    [ "$got" = "$strains" ] || fail "SCALE=$scale: a series takes $got, expected $strains"
  done <<<"$series"
done

echo "3. bad network strains are refused"
msg=$(dry SCALE=ci CH3_NETWORK_STRAINS="0 0.3" || true)
grep -q 'CH3_NETWORK_STRAINS must be among CH3_STRAINS: 0.3' <<<"$msg" || fail "a network strain not saved: $msg"
msg=$(dry SCALE=ci CH3_NETWORK_STRAINS="0.05 0.1" || true)
grep -q 'must start with the first of CH3_STRAINS' <<<"$msg" || fail "no isotropic network: $msg"

echo "4. CH3_NETWORK_STRAINS changes the network targets only"
a=$(dry SCALE=ci | grep -E 'bin/(triaxial|chains|autocorr) ' | sort)
b=$(dry SCALE=ci CH3_NETWORK_STRAINS="0 0.2" | grep -E 'bin/(triaxial|chains|autocorr) ' | sort)
[ "$a" = "$b" ] || fail "CH3_NETWORK_STRAINS changed the states, chains or autocorr commands"
n=$(count "bin/porenet .*/states/e" "$(dry SCALE=ci CH3_NETWORK_STRAINS="0 0.2")")
[ "$n" = 6 ] || fail "CH3_NETWORK_STRAINS=\"0 0.2\": $n porenet runs, expected 6"
echo "test_chapter3_states: all checks passed"
