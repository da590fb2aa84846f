"""Every .h5 under directory A equals the one at the same place under B: same
objects, same dataset bits, same attributes, except /provenance (paths, time),
the root attribute `source` (an input path) and seep's wall-clock timings
(/flow@time_*).

    same_results.py A B [--label-b NAME]     exit 0 when identical
"""
import argparse
import os
import sys

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("a_root")
ap.add_argument("b_root")
ap.add_argument("--label-b", default="the other run")
args = ap.parse_args()

PATH_ATTRS = {"source"}  # input paths recorded outside /provenance (chains, autocorr)


def items(f):
    out = {}

    def visit(name, obj):
        if name == "provenance" or name.startswith("provenance/"):
            return
        out[name] = obj
    f.visititems(visit)
    return out


def attrs(o):
    return {k: o.attrs[k] for k in o.attrs
            if not (o.name == "/" and k in PATH_ATTRS) and not (o.name == "/flow" and k.startswith("time_"))}


def same(x, y):
    if isinstance(x, (str, bytes)) or isinstance(y, (str, bytes)):
        return type(x) is type(y) and x == y
    x, y = np.asarray(x), np.asarray(y)
    if x.dtype == object or y.dtype == object:  # variable-length strings
        return x.shape == y.shape and x.tolist() == y.tolist()
    return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()


files = sorted(os.path.relpath(os.path.join(r, n), args.a_root)
               for r, _, ns in os.walk(args.a_root) for n in ns if n.endswith(".h5"))
bad = []
for rel in files:
    pb = os.path.join(args.b_root, rel)
    if not os.path.exists(pb):
        bad.append(f"{rel}: missing in {args.label_b}")
        continue
    with h5py.File(os.path.join(args.a_root, rel), "r") as fa, h5py.File(pb, "r") as fb:
        ia, ib = items(fa), items(fb)
        if set(ia) != set(ib):
            bad.append(f"{rel}: objects differ: {sorted(set(ia) ^ set(ib))}")
            continue
        for name in [""] + sorted(ia):
            oa, ob = (fa, fb) if name == "" else (ia[name], ib[name])
            if isinstance(oa, h5py.Dataset) and not same(oa[()], ob[()]):
                bad.append(f"{rel}: /{name} differs")
            aa, ab = attrs(oa), attrs(ob)
            if set(aa) != set(ab) or any(not same(aa[k], ab[k]) for k in aa):
                bad.append(f"{rel}: attributes of /{name} differ")
if not files:
    bad.append("no result files")
for b in bad:
    print("error:", b, file=sys.stderr)
print(f"{len(files)} result files compared: {'identical' if not bad else f'{len(bad)} differences'}")
sys.exit(1 if bad else 0)
