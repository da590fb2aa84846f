#!/usr/bin/env bash
# make convergence (pipelines/convergence.mk) on the tiny scale tests/pipelines/tiny.mk with a tiny ladder
# (chapter 4 only: N = 100 with draws 0 and 1, N = 150; a tolerance rung at N = 100) in a scratch OUT_ROOT:
#  1. a first make writes every rung's directory with chapter 4's files made by chapter 4's rules at the
#     rung's count and seed (the chapter's seed + draw) or tolerance, its time_ch4.tsv, and the report
#     (every function drawn; Table 1 a column per N and per tolerance, a row per number and series, the
#     values those of the rungs' files; Table 2 a row per rung with its wall time);
#  2. a second make runs no tool and changes no file;
#  3. a third draw at N = 100 (CONV_DRAWS) runs only the new rung's tools, changes no file of the other
#     rungs and redraws the report.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-convergence.XXXXXX")
[ "${KEEP_OUT:-0}" = 1 ] || trap 'rm -rf "$out"' EXIT
M=(make --no-print-directory convergence SCALE=tiny SCALE_FILE=tests/pipelines/tiny.mk OUT_ROOT="$out" THREADS=1 -j2
   CONV_COUNTS="100 150" CONV_DRAWN_COUNTS=100 CONV_FUNBS=2e-2 CONV_FUNB_COUNT=100 CONV_EXPERIMENTS=ch4
   CONV_CH4_ETAS="0.1 0.2" CONV_CH4_THETAS="0 180")
C="$out/convergence/tiny"
fail() { echo "FAIL: $*" >&2; exit 1; }
snap() { (cd "$out" && find . \( -name '*.h5' -o -name '*.tsv' -o -name report.html \) -printf '%p %T@\n' | sort); }
changed() { { diff <(echo "$1") <(echo "$2") || true; } | sed -n 's/^> \.\/\([^ ]*\) .*/\1/p' | sort; }
# the command line a tool recorded in its output (/provenance@command_line)
command_of() { /usr/bin/python3 -c 'import h5py, sys; print(h5py.File(sys.argv[1], "r")["provenance"].attrs["command_line"])' "$1"; }
tools_run() { grep -Eo 'bin/(gen-sample|triaxial|stabilize|probe|w2env|chains|porenet|seep|erode) ' "$1" | sort | uniq -c || true; }

echo "1. first make convergence"
"${M[@]}" CONV_DRAWS="0 1" > "$out/log1" 2>&1 || { cat "$out/log1"; fail "first make convergence failed"; }
for r in n150_s0:150:1: n100_s0:100:1: n100_s1:100:2: n100_s0_f2e-2:100:1:2e-2; do
  IFS=: read -r name n seed funb <<<"$r"
  d="$C/$name/chapter4/tiny"
  for f in sample.h5 triaxial.h5 stable/eta0.1.h5 stable/eta0.2.h5 probe/eta0.1/theta0.h5 probe/eta0.2/theta180.h5; do
    [ -f "$d/$f" ] || fail "$name: missing $d/$f"
  done
  [ "$(cat "$d/.params/CH4_COUNT.param")" = "$n" ] || fail "$name: CH4_COUNT $(cat "$d/.params/CH4_COUNT.param")"
  [ "$(cat "$d/.params/CH4_SEED.param")" = "$seed" ] || fail "$name: CH4_SEED $(cat "$d/.params/CH4_SEED.param")"
  want=${funb:-1e-2}  # tiny.mk's own tolerance
  [ "$(cat "$d/.params/CH4_PROBE_FUNB.param")" = "$want" ] || fail "$name: CH4_PROBE_FUNB"
  [ "$(cat "$d/.params/CH4_SAMPLE_FUNB.param")" = "$want" ] || fail "$name: CH4_SAMPLE_FUNB"
  [ "$(sed -n 2p "$C/$name/time_ch4.tsv" | cut -f3,4)" = "$(printf '8\t8')" ] || fail "$name: time_ch4.tsv $(cat "$C/$name/time_ch4.tsv")"
  command_of "$d/sample.h5" | grep -q -- "--count $n .*--seed $seed " || fail "$name: sample not made with its count and seed"
done
[ -f "$C/report.html" ] || fail "no report"
/usr/bin/python3 - "$C" <<'PY' || fail "the convergence report"
import html, json, os, re, sys
import h5py
import numpy as np
d = sys.argv[1]
led = json.load(open(os.path.join(d, "ledger.json")))
assert led["chapter"] == "convergence", led["chapter"]
st = {f["name"]: f["status"] for f in led["functions"]}
# the chapter 4 numbers and the tolerance figure are drawn; ch3 and 5.1 are not in this ladder
for k in ("ch4_void_ratio", "ch4_peak_eta", "ch4_w2n", "ch4_delayed_strain_zz", "tolerance", "numbers", "rungs", "recorded"):
    assert st[k] == "drawn", (k, st[k])
for k in ("ch5_collapse_strain", "ch3_void_ratio"):
    assert st[k] == "not computed", (k, st[k])
page = open(os.path.join(d, "report.html")).read()
table = page.split("<h3 id='numbers'>")[1].split("</table>")[0]
cells = [[html.unescape(c) for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", r)] for r in re.findall(r"<tr>(.*?)</tr>", table)]
head, rows = cells[0], cells[1:]
# the tolerance ladder: its rung and n100_s0 at tiny.mk's own 1e-2
assert head[2:6] == ["N = 100", "N = 150", "F_unb 0.02", "F_unb 0.01"], head
by = {(r[0], r[1]): r for r in rows}
def value(rung, path, name):
    with h5py.File(os.path.join(d, rung, "chapter4", "tiny", path), "r") as f:
        return float(f.attrs[name]) if name in f.attrs else float(f["run"].attrs[name])
e = [value(r, "sample.h5", "void_ratio") for r in ("n100_s0", "n100_s1")]
r = by[("chapter 4: void ratio of the sample at 20 kPa", "sample")]
assert r[2] == f"{np.mean(e):.3g} ({min(e):.3g} to {max(e):.3g}, 2 draws)", (r[2], e)
assert r[3] == f"{value('n150_s0', 'sample.h5', 'void_ratio'):.3g}", r[3]
assert r[4] == f"{value('n100_s0_f2e-2', 'sample.h5', 'void_ratio'):.3g}", r[4]
assert r[5] == f"{value('n100_s0', 'sample.h5', 'void_ratio'):.3g}", r[5]
w = by[("chapter 4: normalized second-order work of the 5 kPa probe", "eta = 0.2, theta = 180 deg")]
assert w[3] == f"{value('n150_s0', 'probe/eta0.2/theta180.h5', 'w2_normalized'):.3g}", w[3]
# a verdict in every row: stops moving (or why not), converged at the scale's N (150)
assert all(x[-3] and x[-2] and x[-1] for x in rows), rows
rt = page.split("<h3 id='rungs'>")[1].split("</table>")[0]
names = re.findall(r"<tr><td>(n[0-9]+_s[0-9]+(?:_f[^<]*)?)</td>", rt)
assert sorted(names) == sorted(["n150_s0", "n100_s0", "n100_s1", "n100_s0_f2e-2"]), names
print(f"convergence report: {len(rows)} numbers x series, {len(names)} rungs")
PY
s1=$(snap)

echo "2. nothing changed"
sleep 1.1
"${M[@]}" CONV_DRAWS="0 1" > "$out/log2" 2>&1 || { cat "$out/log2"; fail "second make convergence failed"; }
[ -z "$(tools_run "$out/log2")" ] || { cat "$out/log2"; fail "a second make convergence ran tools"; }
grep -q 'report.py' "$out/log2" && fail "a second make convergence redrew the report"
[ "$(snap)" = "$s1" ] || fail "a second make convergence changed files: $(changed "$s1" "$(snap)")"

echo "3. a third draw at N = 100 runs that rung only"
"${M[@]}" CONV_DRAWS="0 1 2" > "$out/log3" 2>&1 || { cat "$out/log3"; fail "make convergence CONV_DRAWS='0 1 2' failed"; }
s3=$(snap)
other=$(changed "$s1" "$s3" | grep -Ev '^convergence/tiny/(n100_s2/|report.html$)' || true)
[ -z "$other" ] || fail "a new draw changed other rungs' files: $other"
changed "$s1" "$s3" | grep -qx 'convergence/tiny/report.html' || fail "report not redrawn"
[ -f "$C/n100_s2/chapter4/tiny/probe/eta0.2/theta180.h5" ] || fail "no rung n100_s2"
command_of "$C/n100_s2/chapter4/tiny/sample.h5" | grep -q -- "--count 100 .*--seed 3 " || fail "the new draw's sample has not seed 3"
[ "$(grep -c 'bin/gen-sample ' "$out/log3")" = 1 ] || fail "more than the new rung's gen-sample ran"
echo "test_convergence: passed"
