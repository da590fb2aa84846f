#!/usr/bin/env bash
# make test-chapters: `make all-chapters outlook SCALE=ci`, then `make cones`, from scratch in a scratch
# OUT_ROOT (-j2, one thread per tool), then every report rendered in
# headless Chromium (Debian package chromium, installed when missing): the
# page must load every figure it shows (the report's own load check,
# #image-check, reads img.complete and naturalWidth), and each report must
# draw at least the figures of the tools in this tree (the triaxial tests).
# Chapter 5's directional transport analysis (Fig. 5.25): for every
# CH5_FLOW_ETAS the two sweep files exist with the datasets of
# data-schema/README.md ("Transport files"), CH5_SWEEP_DIRECTIONS directions
# 360 k / N at r = CH5_SWEEP_RADIUS r_mean, and the bounds are positive and
# ordered (all-particle network <= non-free network in every direction); the
# report draws the figure; changing CH5_SWEEP_DIRECTIONS reruns the two
# sweeps per eta and the report only. The loose flows' dense states (seep
# --burst-every): on the grid, present where the history is above the burst
# threshold, absent where it is below, all in the chains series. The
# reproduction ledger of each report
# (tests/pipelines/check_ledger.py): every figure and table function is
# drawn (none empty, not computed or failed), each thesis figure with one
# has its status. The cone search (`make cones SCALE=ci` after the
# chapters, timed apart): every state's search done with its edges
# bracketed within the tolerance, its report out/cones/ci/report.html with
# every function drawn and the "search vs fixed fan" table one filled row
# per CONES_ETAS state, its figure loaded in Chromium. The convergence ladders (`make convergence
# SCALE=ci`, timed apart, tests/pipelines/check_convergence.py): every rung with its files and wall
# time, its report with every function drawn, its figures loaded in Chromium. The 3D pictures: paraview and xvfb are installed when
# missing (pvbatch renders the pictures headless on an Xvfb of its own), and each
# chapter draws at least one. Prints the wall time of the chapters.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-chapters.XXXXXX")
[ "${KEEP_OUT:-0}" = 1 ] || trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# ParaView renders the reports' 3D pictures (pipelines/report/render.py)
SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
missing=$(for p in paraview xvfb; do dpkg-query -W -f='${Status}' $p 2>/dev/null | grep -q 'install ok installed' || echo $p; done)
if [ -n "$missing" ]; then
  echo "installing Debian packages:" $missing
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing
fi

start=$(date +%s)
make --no-print-directory all-chapters outlook SCALE=ci OUT_ROOT="$out" THREADS=1 -j"${JOBS:-2}" > "$out/log" 2>&1 \
  || { tail -40 "$out/log"; fail "make all-chapters outlook SCALE=ci failed"; }
echo "all-chapters outlook SCALE=ci: $(( $(date +%s) - start )) s wall (-j${JOBS:-2}, THREADS=1)"
grep -E 'report.html:' "$out/log" || true
${PYTHON:-/usr/bin/python3} tests/pipelines/check_ledger.py "$out"/chapter{3,4,5}/ci "$out"/outlook/ci \
  || fail "ledger: not every figure function drawn at SCALE=ci"

# the stability maps (pipelines/stabmap.mk, made by the chapter reports): the loose
# sample's bisected to STABMAP_TOLERANCE when a flip exists, the graded one up to eta = 0.9
${PYTHON:-/usr/bin/python3} - "$out"/chapter4/ci "$out"/chapter5/ci <<'PY' || fail "stability maps"
import glob, os, sys
import h5py
c4, c5 = sys.argv[1:]
maps = [os.path.join(c4, "stabmap", "loose", "map.h5"), os.path.join(c5, "stabmap", "graded", "map.h5")]
maps += sorted(glob.glob(os.path.join(c5, "stabmap", "after_*", "map.h5")))
assert len(maps) > 2, "no eroded sample's map"
for p in maps:
    with h5py.File(p, "r") as f:
        a = f.attrs
        assert a["schema"] == "granular-lab/stabmap", p
        if a["status"] == "bracketed":
            assert a["bracket_unstable"] - a["bracket_stable"] <= a["tolerance"] * (1 + 1e-9), p
        assert a["status"] != "open", f"{p}: the bisection stopped at its round limit"
        if a["sample"] == "graded":
            assert a["eta_max"] >= 0.9 - 1e-9, f"{p}: the graded map stops at {a['eta_max']}"
        print(f"stability map {a['sample']}: {a['status']}" + (f", eta_c {a['eta_c']:g}" if "eta_c" in a else "")
              + (f" in [{a['bracket_stable']:g}, {a['bracket_unstable']:g}]" if "bracket_stable" in a else "")
              + f", {a['point_count']} etas ({a['new_state_count']} new), {a['probe_count']} probes, "
              f"{a['prepare_seconds']:.0f} s new states, {a['search_seconds']:.0f} s searches")
PY

# every chapter shows at least one ParaView picture, drawn (a PNG that is
# not one colour, its figure in the ledger drawn)
${PYTHON:-/usr/bin/python3} - "$out"/chapter{3,4,5}/ci "$out"/outlook/ci <<'PY' || fail "ParaView pictures"
import json, os, sys
import matplotlib.image as mpimg
import numpy as np
for d in sys.argv[1:]:
    led = json.load(open(os.path.join(d, "ledger.json")))
    pics = [f for f in led["functions"] if os.path.exists(os.path.join(d, "figures", f["name"] + ".png"))]
    drawn = [f["name"] for f in pics if f["status"] == "drawn"
             and np.ptp(mpimg.imread(os.path.join(d, "figures", f["name"] + ".png"))[..., :3]) > 0]
    assert drawn, f"{d}: no ParaView picture drawn"
    print(f"chapter {led['chapter']}: ParaView pictures drawn: {', '.join(drawn)}")
PY

c5="$out/chapter5/ci"
# CH5_FLOW_ETAS of the ci scale (no command uses it alone, so it has no stamp)
flow_etas=$(make --no-print-directory -s SCALE=ci OUT_ROOT="$out" --eval 'print-%: ; @echo $($*)' print-CH5_FLOW_ETAS)
${PYTHON:-/usr/bin/python3} - "$c5" $flow_etas <<'PY' || fail "chapter 5: transport sweep files (Fig. 5.25)"
import os, sys
import h5py
import numpy as np
d = sys.argv[1]
par = lambda n: open(os.path.join(d, ".params", n + ".param")).read().split()
n, radius = int(par("CH5_SWEEP_DIRECTIONS")[0]), float(par("CH5_SWEEP_RADIUS")[0])
etas = sys.argv[2:]
assert etas, "no CH5_FLOW_ETAS"
s = lambda v: v.decode() if isinstance(v, bytes) else v
for e in etas:
    b = {}
    for net in ("all", "nonfree"):
        p = os.path.join(d, "sweep", f"eta{e}_{net}.h5")
        assert os.path.isfile(p), f"missing {p}"
        with h5py.File(p, "r") as f:
            assert s(f.attrs["schema"]) == "granular-lab/transport", p
            for k in ("mean/radius", "mean/radius_over_rmean", "mean/d_short", "sweep/theta", "sweep/d_true",
                      "sweep/d_short", "sweep/tortuosity", "sweep/percolation"):
                assert k in f, f"{p}: no /{k}"
            for k, u in (("sweep/theta", "deg"), ("sweep/d_true", "m"), ("sweep/d_short", "m"), ("sweep/tortuosity", "1")):
                assert s(f[k].attrs["unit"]) == u, f"{p}: /{k} unit {f[k].attrs['unit']}"
            assert np.allclose(f["mean/radius_over_rmean"][()], [radius]), f"{p}: radius"
            th = f["sweep/theta"][()]
            assert np.allclose(th, 360.0 * np.arange(n) / n), f"{p}: theta {th}"
            assert f["sweep/d_short"].shape == (n, 1), f"{p}: shape {f['sweep/d_short'].shape}"
            ds, dt = f["sweep/d_short"][()][:, 0], f["sweep/d_true"][()][:, 0]
            assert np.all(dt >= ds * (1 - 1e-12)), f"{p}: mean D_true < mean D_short"
            b[net] = ds / f.attrs["r_mean"]
    lo, up = b["all"], b["nonfree"]
    assert np.all(lo > 0), f"eta {e}: lower bound not positive: {lo}"
    assert np.all(lo <= up), f"eta {e}: lower bound above the upper bound: {lo} {up}"
    print(f"chapter 5: sweep eta = {e}, r = {radius:g} r_mean, {n} directions: mean D_short lower bound "
          f"{lo.min():.3f}-{lo.max():.3f}, upper {up.min():.3f}-{up.max():.3f} r_mean")
PY
# the loose flows' states: every dense state on the grid k CH5_BURST_EVERY, one where the
# (coarse) history is above the threshold over the whole tail, none where it is below over
# the tail and a history interval (but for the CH5_LOOSE_SAVE_TIMES states, which may fall
# on the grid); the chains series covers them all
${PYTHON:-/usr/bin/python3} - "$c5" <<'PY' || fail "chapter 5: dense states of the loose flows (Fig. 5.9-5.16)"
import glob, os, sys
import h5py, numpy as np
d = sys.argv[1]
save_times = [float(v) for v in open(os.path.join(d, ".params", "CH5_LOOSE_SAVE_TIMES.param")).read().split()]
for flow in sorted(glob.glob(os.path.join(d, "loose", "flow_*.h5"))):
    dr = os.path.basename(flow)[5:-3]
    with h5py.File(flow) as f:
        every, tail, thr, dt = (float(f.attrs[k]) for k in ("burst_every", "burst_tail", "burst_energy", "timestep"))
        t0 = float(f["run"].attrs["seep_start_time"])
        t = f["history/time"][()] - t0
        e = f["history/kinetic_energy"][()] / len(f["particles/radius"])
    states = glob.glob(os.path.join(d, "loose", "states", f"flow_{dr}_t*.h5"))
    times = []
    for p in states:
        with h5py.File(p) as f:
            times.append(float(f.attrs["time"]) - t0)
    assert every > 0, f"{flow}: no dense saving"
    grid = np.arange(1, int(t[-1] / every + 1e-9) + 1) * every
    grid = grid[grid < t[-1] - 0.5 * dt]
    saved = [g for g in grid if any(abs(v - g) <= dt for v in times)]
    step = np.max(np.diff(t))
    for g in grid:
        win = (t >= g - tail) & (t <= g)
        if win.any() and (e[win] > thr).all():
            assert g in saved, f"{flow}: no state at t = {g:g} s inside the burst"
        sparse = any(abs(g - v) <= dt for v in save_times)  # a --save-times state may fall on the grid
        if not sparse and (e[(t >= g - tail - step) & (t <= g + step)] <= thr).all():
            assert g not in saved, f"{flow}: a state at t = {g:g} s outside the bursts"
    with h5py.File(os.path.join(d, "loose", f"chains_{dr}.h5")) as f:
        rows = len(f["series/time"])
    assert rows == len(states) + 2, f"chains_{dr}.h5: {rows} rows, {len(states)} states"
    print(f"chapter 5: loose flow along {dr}: {len(saved)} dense states of {len(grid)} grid times, "
          f"{len(states)} states in the chains series")
PY
grep -A1 "<figure id='fig5_25'>" "$c5/report.html" | grep -q "<img src='figures/fig5_25.svg'" \
  && [ -s "$c5/figures/fig5_25.svg" ] || fail "chapter 5: Fig. 5.25 not drawn"

# the cone search (pipelines/cones.mk) on chapter 4's states, its report against the fixed fan
start=$(date +%s)
make --no-print-directory cones SCALE=ci OUT_ROOT="$out" THREADS=1 -j"${JOBS:-2}" > "$out/log-cones" 2>&1 \
  || { tail -40 "$out/log-cones"; fail "make cones SCALE=ci failed"; }
echo "cones SCALE=ci: $(( $(date +%s) - start )) s wall (-j${JOBS:-2}, THREADS=1)"
grep -E 'report.html:' "$out/log-cones" || true
${PYTHON:-/usr/bin/python3} - "$out/cones/ci" "$out/chapter4/ci" <<'PY' || fail "cones: the search and its report"
import html, json, os, re, sys
import h5py
rep, c4 = sys.argv[1:]
etas = open(os.path.join(c4, ".params", "CONES_ETAS.param")).read().split()
assert etas, "no CONES_ETAS"
for e in etas:
    with h5py.File(os.path.join(c4, "cones", f"eta{e}.h5"), "r") as f:
        assert f.attrs["search_done"] == 1, f"eta {e}: the search stopped at the round limit"
        assert f.attrs["edges_resolved"] == 1, f"eta {e}: an edge not bracketed within the tolerance"
led = json.load(open(os.path.join(rep, "ledger.json")))
bad = [(f["name"], f["status"], f["detail"]) for f in led["functions"] if f["status"] != "drawn"]
assert not bad, f"not drawn: {bad}"
assert all(i["status"] == "drawn" for i in led["items"]), led["items"]
page = open(os.path.join(rep, "report.html")).read()
t = page.split("<h3 id='search_vs_fan'>")[1].split("</table>")[0]
rows = [[html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", r)] for r in re.findall(r"<tr>(.*?)</tr>", t)][1:]
assert [r[0] for r in rows] == etas, f"search vs fixed fan: rows {[r[0] for r in rows]}, states {etas}"
for r in rows:
    assert all(r) and re.fullmatch(r"\d+ / \d+", r[4]), f"search vs fixed fan: an empty cell or no probe counts: {r}"
    print(f"cones: eta {r[0]}: search {r[1]}; fixed fan {r[3]}; probes (search / fan) {r[4]}; same cones: {r[7]}")
PY

# the convergence ladders (pipelines/convergence.mk) at ci, timed apart: every rung of the ladder with its
# files and wall time, the report with every function drawn and a row per number in Table 1
start=$(date +%s)
make --no-print-directory convergence SCALE=ci OUT_ROOT="$out" THREADS=1 -j"${JOBS:-2}" > "$out/log-convergence" 2>&1 \
  || { tail -40 "$out/log-convergence"; fail "make convergence SCALE=ci failed"; }
echo "convergence SCALE=ci: $(( $(date +%s) - start )) s wall (-j${JOBS:-2}, THREADS=1)"
${PYTHON:-/usr/bin/python3} tests/pipelines/check_convergence.py "$out/convergence/ci" \
  $(make --no-print-directory -s SCALE=ci OUT_ROOT="$out" --eval 'print-%: ; @echo $($*)' print-CONV_RUNGS) \
  || fail "convergence: the ladder and its report"

if ! command -v chromium >/dev/null; then
  echo "installing Debian package chromium"
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium
fi
for ch in 3 4 5 outlook cones convergence; do
  rep="$out/chapter$ch/ci/report.html"
  [ "$ch" = outlook ] && rep="$out/outlook/ci/report.html"
  [ "$ch" = cones ] && rep="$out/cones/ci/report.html"
  [ "$ch" = convergence ] && rep="$out/convergence/ci/report.html"
  [ -f "$rep" ] || fail "no $rep"
  nimg=$(grep -o "<img " "$rep" | wc -l)
  [ "$nimg" -ge 1 ] || fail "chapter $ch: no figure in the report"
  dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
        --user-data-dir="$out/chromium" --allow-file-access-from-files --virtual-time-budget=10000 \
        --dump-dom "file://$rep" 2>/dev/null) || fail "chapter $ch: chromium failed"
  line=$(grep -o "<p id=\"image-check\"[^>]*>[^<]*" <<<"$dom" || true)
  loaded=$(sed -n 's/.*data-loaded="\([0-9]*\)".*/\1/p' <<<"$line")
  failed=$(sed -n 's/.*data-failed="\([0-9]*\)".*/\1/p' <<<"$line")
  [ -n "$loaded" ] || fail "chapter $ch: the page's load check did not run: $line"
  [ "$failed" = 0 ] && [ "$loaded" = "$nimg" ] || fail "chapter $ch: ${line#*>}"
  echo "chapter $ch: ${line#*>}"
done
# a changed sweep parameter reruns the sweeps and the report, nothing else
snap() { (cd "$c5" && find . \( -name '*.h5' -o -name report.html \) -printf '%p %T@\n' | sort); }
s1=$(snap); sleep 1.1
start=$(date +%s)
make --no-print-directory chapter5 SCALE=ci OUT_ROOT="$out" THREADS=1 CH5_SWEEP_DIRECTIONS=4 > "$out/log-sweep" 2>&1 \
  || { cat "$out/log-sweep"; fail "make chapter5 CH5_SWEEP_DIRECTIONS=4 failed"; }
c=$({ diff <(echo "$s1") <(snap) || true; } | sed -n 's/^> \.\/\([^ ]*\) .*/\1/p' | sort | tr '\n' ' ')
want=$({ for e in $flow_etas; do echo "sweep/eta${e}_all.h5"; echo "sweep/eta${e}_nonfree.h5"; done
         echo report.html; } | sort | tr '\n' ' ')
[ "$c" = "$want" ] || fail "CH5_SWEEP_DIRECTIONS=4 changed '$c', expected '$want'"
echo "chapter 5: CH5_SWEEP_DIRECTIONS=4 reran only $c($(( $(date +%s) - start )) s)"
echo "test-chapters: passed"
