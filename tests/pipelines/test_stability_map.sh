#!/usr/bin/env bash
# make stability-map (pipelines/stabmap.mk) of the loose sample on the tiny
# scale tests/pipelines/tiny.mk in a scratch OUT_ROOT. The tiny sample has no
# cone below its peak (0.41), so the verdict is W2n min < STABMAP_MARGIN =
# 0.65 (W2n min 0.69 at eta 0.2, 0.60 at 0.3): a flip in [0.2, 0.3] that the
# bisection narrows to STABMAP_TOLERANCE = 0.02.
#  1. chapter 4's cone searches first, then make stability-map: the bracket is
#     at most the tolerance wide, its ends are a stable and an unstable point
#     with no point between, every bisection point is the middle of the
#     bracket of the points before it (wider than the tolerance), one new
#     state per round; chapter 4's states, searches and probes are reused
#     (no file of theirs changes, no gen-sample, chapter triaxial or their
#     stabilize runs);
#  2. a new state equals, outside /provenance, the one of the chapter's
#     triaxial test run over its whole strain with that eta among its saves
#     (same_results.py on the stabilized states);
#  3. a second make runs no tool and changes no file (make -q and -n count
#     the parameter stamps, always remade, rewritten only on a change);
#  4. a run killed after its first round's state resumes: that state is not
#     remade, the map is the first run's;
#  5. STABMAP_TOLERANCE=0.01 remakes no state and adds rounds inside the
#     former bracket only (the bisection continues).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-stabmap.XXXXXX")
[ "${KEEP_OUT:-0}" = 1 ] || trap 'rm -rf "$out"' EXIT
PY=${PYTHON:-/usr/bin/python3}
ARGS=(SCALE=tiny SCALE_FILE=tests/pipelines/tiny.mk OUT_ROOT="$out" THREADS=1 STABMAP_SAMPLES=loose
      STABMAP_TOLERANCE=0.02 STABMAP_MARGIN=0.65)
M=(make --no-print-directory stability-map "${ARGS[@]}" -j2)
D="$out/chapter4/tiny"
S="$D/stabmap/loose"
fail() { echo "FAIL: $*" >&2; exit 1; }
snap() { (cd "$out" && find . \( -name '*.h5' -o -name '*.txt' -o -name '*.tsv' -o -name '*.seconds' \) \
          -not -path './*/.params/*' -printf '%p %T@\n' | sort); }
changed() { { diff <(echo "$1") <(echo "$2") || true; } | sed -n 's/^> \.\/\([^ ]*\) .*/\1/p' | sort; }
tools_run() { grep -Eo 'bin/(gen-sample|triaxial|stabilize|probe|w2env) ' "$1" | sort | uniq -c || true; }

# the map's bisection against its points (the test's own reading of /points)
check_map() {
  "$PY" - "$1" "$2" <<'PY'
import sys
import h5py
import numpy as np
path, tol = sys.argv[1], float(sys.argv[2])
with h5py.File(path, "r") as f:
    a = dict(f.attrs)
    assert a["schema"] == "granular-lab/stabmap" and a["status"] == "bracketed", (a["schema"], a["status"])
    p = {k: f["points"][k][()] for k in f["points"]}
    lo, hi = float(a["bracket_stable"]), float(a["bracket_unstable"])
    for k in ("eta", "cone_width", "w2n_min", "prepare_seconds", "search_seconds"):
        assert f["points"][k].attrs["unit"] in ("1", "deg", "s"), k
eta, rnd, uns = p["eta"], p["round"], p["unstable"].astype(bool)
assert 0 < hi - lo <= tol * (1 + 1e-9), f"bracket [{lo}, {hi}] wider than {tol}"
assert not uns[eta == lo][0] and uns[eta == hi][0], "bracket ends: not stable then unstable"
assert not np.any((eta > lo) & (eta < hi)), "a point inside the final bracket"
assert hi == eta[uns].min(), "eta_c is not the smallest unstable eta"
rounds = sorted(set(rnd[rnd > 0]))
assert rounds == list(range(1, len(rounds) + 1)) and len(rounds) >= 2, f"rounds {rounds}"
assert all((rnd == k).sum() == 1 for k in rounds), "not one new eta per round"
for k in rounds:
    before = rnd < k
    e = eta[rnd == k][0]
    be, bu = eta[before], uns[before]
    u = be[bu].min()
    s = be[~bu & (be < u)].max()
    assert u - s > tol and abs(e - 0.5 * (s + u)) < 1e-6, f"round {k}: eta {e} not the middle of [{s}, {u}]"
assert a["new_state_count"] == len(rounds) and a["round_count"] == len(rounds)
assert np.all(p["prepare_seconds"][p["reused"] == 0] > 0) and np.all(p["prepare_seconds"][p["reused"] == 1] == 0)
assert np.all(p["search_seconds"] > 0) and a["probe_count"] == p["probe_count"].sum()
print(f"{path}: [{lo:g}, {hi:g}] after {len(rounds)} rounds: " + ", ".join(f"{x:g}" for x in eta[rnd > 0]))
PY
}
points() { "$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1]); print([(round(e,6),int(u)) for e,u in zip(f['points/eta'][()],f['points/unstable'][()])])" "$1"; }

echo "1. chapter 4's searches, then make stability-map"
make --no-print-directory "${ARGS[@]}" -j2 "$D/cones/eta0.2.h5" "$D/cones/eta0.3.h5" > "$out/log0" 2>&1 \
  || { cat "$out/log0"; fail "chapter 4's cone searches failed"; }
s0=$(snap); sleep 1.1
"${M[@]}" > "$out/log1" 2>&1 || { cat "$out/log1"; fail "make stability-map failed"; }
check_map "$S/map.h5" 0.02 || fail "the bisection"
[ -s "$S/map.svg" ] || fail "no map.svg"
c=$(changed "$s0" "$(snap)" | { grep -v '^chapter4/tiny/stabmap/loose/' || true; } | tr '\n' ' ')
[ -z "$c" ] || fail "stability-map changed chapter 4's files: $c"
grep -Eq 'bin/gen-sample|bin/triaxial .*-o [^ ]*/chapter4/tiny/triaxial.h5' "$out/log1" && fail "the sample or the chapter's triaxial test reran"
[ "$(grep -c 'bin/stabilize' "$out/log1")" = "$(ls "$S"/stable/eta*.h5 | wc -l)" ] || fail "stabilize ran on other states than the new ones"
[ "$(grep -c 'bin/triaxial' "$out/log1")" = "$(ls "$S"/stable/eta*.h5 | wc -l)" ] || fail "not one triaxial run per new state"
cp "$S/map.h5" "$out/map_ref.h5"

echo "2. a new state is the one the chapter's test saves with that eta in its list"
e=$("$PY" -c "import h5py,sys; f=h5py.File(sys.argv[1]); r=f['points/round'][()]; print('%g' % f['points/eta'][()][r == 1][0])" "$S/map.h5")
mkdir -p "$out/full/stable" "$out/full/states" "$out/new"
bin/triaxial --quiet --threads 1 "$D/sample.h5" --confining 100e3 --strain-rate 0.2 --axial-strain 0.02 --funb 1e-2 \
  --save-eta "0.2,$e,0.3" --save-prefix "$out/full/states/triaxial" -o "$out/full/triaxial.h5" > /dev/null
bin/stabilize --quiet --threads 1 "$out/full/states/triaxial_eta$e.h5" --funb 1e-2 -o "$out/full/stable/eta$e.h5" > /dev/null
cp "$S/stable/eta$e.h5" "$out/new/eta$e.h5"; cp "$out/full/stable/eta$e.h5" "$out/full/eta$e.h5"
rm -rf "$out/full/states" "$out/full/stable" "$out/full/triaxial.h5" "$out/full"/*.xmf
"$PY" tests/pipelines/same_results.py "$out/new" "$out/full" --label-b "the full test" || fail "eta $e: the states differ"
rm -rf "$out/new" "$out/full"

echo "3. a second make"
s1=$(snap); sleep 1.1
"${M[@]}" > "$out/log2" 2>&1 || { cat "$out/log2"; fail "second make stability-map failed"; }
[ -z "$(tools_run "$out/log2")" ] || { cat "$out/log2"; fail "a second make stability-map ran tools"; }
[ "$(snap)" = "$s1" ] || fail "a second make changed files: $(changed "$s1" "$(snap)")"

echo "4. a run killed after its first round resumes"
rm -rf "$S"
setsid "${M[@]}" > "$out/log3" 2>&1 &
pid=$!
for _ in $(seq 600); do [ -n "$(ls "$S"/stable/eta*.h5 2>/dev/null)" ] && break; sleep 0.1; done
first=$(ls "$S"/stable/eta*.h5 2>/dev/null | head -1)
[ -n "$first" ] || { kill -TERM -- -"$pid" 2>/dev/null || true; fail "no first round within 60 s"; }
kill -TERM -- -"$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true
[ ! -f "$S/map.h5" ] || fail "the map was finished before the kill (nothing interrupted)"
t1=$(find "$first" -printf '%T@'); sleep 1.1
"${M[@]}" > "$out/log4" 2>&1 || { cat "$out/log4"; fail "the resumed make stability-map failed"; }
[ "$(find "$first" -printf '%T@')" = "$t1" ] || fail "the resumed run remade $first"
[ "$(points "$S/map.h5")" = "$(points "$out/map_ref.h5")" ] || fail "the resumed map differs: $(points "$S/map.h5")"

echo "5. STABMAP_TOLERANCE=0.01 adds rounds only"
s5=$(snap); sleep 1.1
make --no-print-directory stability-map "${ARGS[@]}" STABMAP_TOLERANCE=0.01 -j2 > "$out/log5" 2>&1 \
  || { cat "$out/log5"; fail "make stability-map STABMAP_TOLERANCE=0.01 failed"; }
check_map "$S/map.h5" 0.01 || fail "the bisection to 0.01"
old=$(cut -d' ' -f1 <<<"$s5" | sed 's|^\./||')
re=$(changed "$s5" "$(snap)" | grep '/stable/\|/states/' | while read -r f; do grep -qx "$f" <<<"$old" && echo "$f"; done || true)
[ -z "$re" ] || fail "a smaller tolerance remade states: $re"
"$PY" - "$out/map_ref.h5" "$S/map.h5" <<'PY' || fail "the new rounds fall outside the former bracket"
import sys, h5py
with h5py.File(sys.argv[1]) as a, h5py.File(sys.argv[2]) as b:
    lo, hi = a.attrs["bracket_stable"], a.attrs["bracket_unstable"]
    new = set(b["points/eta"][()]) - set(a["points/eta"][()])
    assert all(lo < e < hi for e in new), (lo, hi, new)
PY
echo "test_stability_map: passed"
