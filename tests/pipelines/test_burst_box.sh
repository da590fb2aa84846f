#!/usr/bin/env bash
# pipelines/burst_box.py on three hand-made states of 1,000 particles in a
# unit box (r_mean 0.01 m): state 1 has 5 times the initial kinetic energy
# (below the burst criterion of 10), state 2 a cluster of 30 fast particles
# around (0.8, 0.5, 0.5) and slow ones elsewhere. The box must come from
# state 2, be centred within 0.03 m (a cluster radius) of the cluster, hold
# all of it, and be clipped by the wall at x = 1 (half-width 25 r_mean).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(mktemp -d "${TMPDIR:-/tmp}/lab-burst.XXXXXX")
trap 'rm -rf "$out"' EXIT
PY=${PYTHON:-/usr/bin/python3}
$PY - "$out" <<'PYEOF'
import sys, h5py, numpy as np
out = sys.argv[1]
rng = np.random.default_rng(3)
n = 1000
x = rng.uniform(0.05, 0.95, (n, 3))
c = np.array([0.8, 0.5, 0.5])
cluster = np.arange(30)
x[cluster] = c + rng.uniform(-0.03, 0.03, (30, 3))
for k, (slow, fast) in enumerate(((1e-3, 1e-3), (np.sqrt(5) * 1e-3, np.sqrt(5) * 1e-3), (1e-3, 0.1))):
    v = np.full((n, 3), slow / np.sqrt(3))
    v[cluster] = fast / np.sqrt(3)
    with h5py.File(f"{out}/s{k}.h5", "w") as f:
        f["particles/position"], f["particles/radius"] = x, np.full(n, 0.01)
        f["particles/velocity"], f["particles/angular_velocity"] = v, np.zeros((n, 3))
        f["material/density"] = 2650.0
        f["walls/position"] = np.array([0.0, 1.0, 0.0, 1.0, 0.0, 1.0])
PYEOF
msg=$($PY pipelines/burst_box.py --half-width 25 "$out"/s0.h5 "$out"/s1.h5 "$out"/s2.h5 -o "$out/box.txt")
echo "$msg"
grep -q "initiation in $out/s2.h5" <<<"$msg" || { echo "FAIL: the burst is not found in state 2" >&2; exit 1; }
$PY - "$out/box.txt" <<'PYEOF' || { echo "FAIL: box" >&2; exit 1; }
import sys, numpy as np
b = np.array(open(sys.argv[1]).read().split(","), float)
lo, hi = b[0::2], b[1::2]
c = np.array([0.8, 0.5, 0.5])
assert hi[0] == 1.0, hi                                     # clipped by the wall x = 1
assert np.all(lo <= c - 0.03) and np.all(c[1:] + 0.03 <= hi[1:]), (lo, hi)   # holds the cluster
centre_yz = 0.5 * (lo[1:] + hi[1:])
assert np.all(np.abs(centre_yz - c[1:]) <= 0.03), centre_yz  # centred on it (y, z unclipped)
assert abs(lo[0] - (c[0] - 0.25)) <= 0.03, lo                # half-width 25 r_mean = 0.25 m
print("burst box ok:", b)
PYEOF
