#!/usr/bin/env bash
# Incremental recomputation of chapter 3 on the tiny scale
# tests/pipelines/tiny3.mk in a scratch OUT_ROOT, ParaView off:
#  1. a first `make chapter3` builds everything and the report;
#  2. a second `make` runs no tool and touches no file;
#  3. the transport radii rerun the transports (linear and PFV maps) only;
#  4. the autocorrelation width reruns autocorr only;
#  5. a new network strain adds that state's pore networks, transports and
#     one-way flows, and reruns nothing else.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-incremental3.XXXXXX")
trap 'rm -rf "$out"' EXIT
M=(make --no-print-directory chapter3 SCALE=tiny3 SCALE_FILE=tests/pipelines/tiny3.mk OUT_ROOT="$out" THREADS=1 PVBATCH= -j2)
D="$out/chapter3/tiny3"
fail() { echo "FAIL: $*" >&2; exit 1; }
snap() { (cd "$D" && find . -name '*.h5' -o -name report.html | sort | while read -r f; do echo "$f $(stat -c %y "$f")"; done); }
changed() { { diff <(echo "$1") <(echo "$2") || true; } | sed -n 's/^> \.\/\([^ ]*\) .*/\1/p'; }
tools_run() { grep -Eo 'bin/(gen-sample|triaxial|chains|autocorr|porenet|transport|seep) ' "$1" | sort | uniq -c || true; }
only() {  # the files changed between snapshots $1 and $2 all match the regex $3 (besides the report)
  local rest
  rest=$(changed "$1" "$2" | grep -Ev "^($3|report.html$)" || true)
  [ -z "$rest" ] || fail "$4 changed more than expected: $rest"
}

echo "1. first build"
"${M[@]}" > "$out/log1" 2>&1 || { cat "$out/log1"; fail "first make chapter3 failed"; }
for f in chains/series_e0.8.h5 autocorr/e0.8_strain0.05_all.h5 porenet/e0.78_strain0.1.h5 transport/pfv_e0.8_strain0.1.h5 report.html; do
  [ -f "$D/$f" ] || fail "missing $D/$f after the first build"
done
s1=$(snap)

echo "2. nothing changed"
sleep 1.1
"${M[@]}" > "$out/log2" 2>&1 || { cat "$out/log2"; fail "second make failed"; }
[ -z "$(tools_run "$out/log2")" ] || { cat "$out/log2"; fail "a second make ran tools"; }
[ "$(snap)" = "$s1" ] || fail "a second make changed files: $(changed "$s1" "$(snap)")"

echo "3. CH3_TRANSPORT_RADII reruns the transports only"
"${M[@]}" CH3_TRANSPORT_RADII="0 0.3" > "$out/log3" 2>&1 || { cat "$out/log3"; fail "make with new radii failed"; }
s3=$(snap)
only "$s1" "$s3" 'transport/' CH3_TRANSPORT_RADII
n=$(changed "$s1" "$s3" | grep -c '^transport/' || true)
[ "$n" = 9 ] || fail "CH3_TRANSPORT_RADII reran $n transports, expected 9 (4 linear, 4 PFV-map, 1 of the gradient)"

echo "4. CH3_AUTOCORR_WIDTH reruns autocorr only"
"${M[@]}" CH3_TRANSPORT_RADII="0 0.3" CH3_AUTOCORR_WIDTH=0.12 > "$out/log4" 2>&1 || { cat "$out/log4"; fail "make with a new width failed"; }
s4=$(snap)
only "$s3" "$s4" 'autocorr/' CH3_AUTOCORR_WIDTH
[ "$(changed "$s3" "$s4" | grep -c '^autocorr/' || true)" = 18 ] || fail "CH3_AUTOCORR_WIDTH did not rerun the 18 autocorr runs"

echo "5. a new network strain adds its networks only"
"${M[@]}" CH3_TRANSPORT_RADII="0 0.3" CH3_AUTOCORR_WIDTH=0.12 CH3_NETWORK_STRAINS="0 0.05 0.1" > "$out/log5" 2>&1 \
  || { cat "$out/log5"; fail "make with a new network strain failed"; }
s5=$(snap)
[ -z "$(changed "$s4" "$s5" | grep -v 'report.html' | grep -v '_strain0.05\.h5$')" ] || fail "a new network strain changed: $(changed "$s4" "$s5")"
for k in e0.8 e0.78; do
  for f in porenet transport; do [ -f "$D/$f/${k}_strain0.05.h5" ] || fail "no $f/${k}_strain0.05.h5"; done
  [ -f "$D/transport/pfv_${k}_strain0.05.h5" ] || fail "no PFV-map transport of ${k}_strain0.05"
done
grep -Eq 'bin/(gen-sample|triaxial|chains|autocorr) ' "$out/log5" && fail "a new network strain reran the states, chains or autocorr"
echo "test_incremental_ch3: all checks passed"
