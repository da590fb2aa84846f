#!/usr/bin/env bash
# Incremental recomputation of the chapter pipelines (issue 7), on the tiny
# scale tests/pipelines/tiny.mk in a scratch OUT_ROOT:
#  1. a first `make chapter4` builds the sample, the triaxial test, the states
#     and the report;
#  2. a second `make` with nothing changed runs no tool and touches no file;
#  3. changing the stabilization tolerance reruns stabilize and what follows
#     (chains, probes, envelopes, report) but not gen-sample or triaxial;
#  4. changing the strain rate reruns triaxial and stabilize, not gen-sample;
#  5. the RUN prefix reaches every heavy command, and changing it alone
#     reruns nothing;
#  6. changing the probe magnitude reruns
#     the probes and envelopes, not triaxial or stabilize.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-pipelines.XXXXXX")
trap 'rm -rf "$out"' EXIT
M=(make --no-print-directory chapter4 SCALE=tiny SCALE_FILE=tests/pipelines/tiny.mk OUT_ROOT="$out" THREADS=1 -j2)
D="$out/chapter4/tiny"
fail() { echo "FAIL: $*" >&2; exit 1; }
# snapshot of the modification times of every result file
snap() { (cd "$D" && find . -name '*.h5' -o -name report.html | sort | while read -r f; do echo "$f $(stat -c %y "$f")"; done); }
changed() { { diff <(echo "$1") <(echo "$2") || true; } | sed -n 's/^> \.\/\([^ ]*\) .*/\1/p'; }
tools_run() { grep -Eo 'bin/(gen-sample|triaxial|stabilize|probe|w2env|chains|erode) ' "$1" | sort | uniq -c || true; }

echo "1. first build"
"${M[@]}" > "$out/log1" 2>&1 || { cat "$out/log1"; fail "first make chapter4 failed"; }
for f in sample.h5 triaxial.h5 states/triaxial_eta0.2.h5 states/triaxial_eta0.3.h5 stable/eta0.2.h5 stable/eta0.3.h5 report.html figures/fig4_2.svg; do
  [ -f "$D/$f" ] || fail "missing $D/$f after the first build"
done
grep -q 'bin/gen-sample ' "$out/log1" || fail "gen-sample did not run"
s1=$(snap)

echo "2. nothing changed"
sleep 1.1  # mtimes have a resolution of the file system; make compares them
"${M[@]}" > "$out/log2" 2>&1 || { cat "$out/log2"; fail "second make failed"; }
[ -z "$(tools_run "$out/log2")" ] || { cat "$out/log2"; fail "a second make ran tools"; }
grep -q 'report.py' "$out/log2" && fail "a second make redrew the report"
[ "$(snap)" = "$s1" ] || fail "a second make changed files: $(changed "$s1" "$(snap)")"

echo "3. CH4_STABILIZE_FUNB reaches stabilize and what follows, not gen-sample or triaxial"
"${M[@]}" CH4_STABILIZE_FUNB=2e-2 > "$out/log3" 2>&1 || { cat "$out/log3"; fail "make with a new tolerance failed"; }
s3=$(snap)
c=$(changed "$s1" "$s3" | sort | tr '\n' ' ')
# the stabilized states, then (with probe/w2env) their probes and envelopes, then the report
rest=$(changed "$s1" "$s3" | grep -Ev '^(stable/|chains/|probe/|envelope/|report.html$)' || true)
[ -z "$rest" ] || fail "CH4_STABILIZE_FUNB changed more than stabilize and what follows: $rest"
[ "$(changed "$s1" "$s3" | grep -c '^stable/')" = 2 ] && grep -q ' report.html ' <<<" $c" || fail "CH4_STABILIZE_FUNB changed: '$c'"
grep -q -- '--funb 2e-2' "$out/log3" || fail "the new tolerance did not reach the command"
# back to the scale file's value: the stamp changes again, stabilize reruns
"${M[@]}" > "$out/log3b" 2>&1
t=$(tools_run "$out/log3b" | awk '{print $2}' | tr '\n' ' ')
grep -q 'bin/stabilize' <<<"$t" || { cat "$out/log3b"; fail "restoring the tolerance did not rerun stabilize"; }
grep -Eq 'bin/(gen-sample|triaxial)' <<<"$t" && fail "restoring the tolerance ran $t"

echo "4. CH4_STRAIN_RATE reaches triaxial and what follows, not gen-sample"
s4a=$(snap)
"${M[@]}" CH4_STRAIN_RATE=0.25 > "$out/log4" 2>&1 || { cat "$out/log4"; fail "make with a new strain rate failed"; }
c=$(changed "$s4a" "$(snap)" | grep -Ev '^(chains/|probe/|envelope/)' | sort | tr '\n' ' ')
[ "$c" = "report.html stable/eta0.2.h5 stable/eta0.3.h5 states/triaxial_eta0.2.h5 states/triaxial_eta0.3.h5 triaxial.h5 " ] \
  || fail "CH4_STRAIN_RATE changed: '$c'"
grep -q 'bin/gen-sample ' "$out/log4" && fail "CH4_STRAIN_RATE reran gen-sample"

echo "5. RUN prefix"
s5=$(snap)
"${M[@]}" CH4_STRAIN_RATE=0.25 RUN='env LAB_VIA_RUN=1' > "$out/log5" 2>&1 || fail "make with RUN failed"
[ "$(snap)" = "$s5" ] || fail "changing RUN alone reran targets"
"${M[@]}" CH4_STRAIN_RATE=0.25 CH4_STABILIZE_FUNB=3e-2 RUN='env LAB_VIA_RUN=1' > "$out/log5b" 2>&1 || { cat "$out/log5b"; fail "make with RUN failed"; }
n=$(grep -c '^env LAB_VIA_RUN=1 bin/stabilize ' "$out/log5b" || true)
[ "$n" = 2 ] || { cat "$out/log5b"; fail "RUN did not prefix the two stabilize commands ($n)"; }
n=$(grep -c '^env LAB_VIA_RUN=1 bin/probe ' "$out/log5b" || true)
[ "$n" = 8 ] || fail "RUN did not prefix the 8 probe commands ($n)"

echo "6. CH4_PROBE_MAGNITUDE reaches probes and envelopes only"
[ -f "$D/envelope/eta0.3.h5" ] || fail "no envelope"
s6=$(snap)
"${M[@]}" CH4_STRAIN_RATE=0.25 CH4_STABILIZE_FUNB=3e-2 CH4_PROBE_MAGNITUDE=2e3 > "$out/log6" 2>&1 || { cat "$out/log6"; fail "make with a new magnitude failed"; }
c=$(changed "$s6" "$(snap)" | grep -Ev '^(probe/|envelope/|report.html)' || true)
[ -z "$c" ] || fail "CH4_PROBE_MAGNITUDE changed more than probes and envelopes: $c"
[ "$(changed "$s6" "$(snap)" | grep -c '^probe/')" = 8 ] || fail "CH4_PROBE_MAGNITUDE did not rerun the 8 probes"
echo "test_incremental: all checks passed"
