"""Small readers for the pipeline's HDF5 files (state, chains, autocorr,
porenet, transport, seep, probe, w2env outputs; data-schema/README.md)."""
import glob
import os
import re

import h5py
import numpy as np


def attr(f, name, default=None):
    """A root attribute as a Python scalar/string/array, or default."""
    if name not in f.attrs:
        return default
    v = f.attrs[name]
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.shape == ():
        return v.item()
    if isinstance(v, np.ndarray) and v.size == 1:
        return v.reshape(-1)[0].item()
    return v


def run_attr(f, name, default=None):
    if "run" in f and name in f["run"].attrs:
        v = f["run"].attrs[name]
        return v.item() if isinstance(v, np.ndarray) and v.size == 1 else v
    return default


def dataset(f, path):
    """A dataset as a numpy array, or None when absent."""
    return f[path][()] if path in f else None


def history(path):
    """/history of a state file as a dict of arrays, plus its root attrs."""
    with h5py.File(path, "r") as f:
        h = {k: f["history"][k][()] for k in f["history"]} if "history" in f else {}
        return h, {k: attr(f, k) for k in f.attrs}


def number(pattern, path):
    """The number after `label` in a file name (eta0.45 -> 0.45)."""
    m = re.search(pattern.replace("{}", r"(-?[0-9.eE+-]+?)"), os.path.basename(path))
    return float(m.group(1)) if m else None


def files(directory, pattern):
    return sorted(glob.glob(os.path.join(directory, pattern)))


def sorted_by(paths, pattern):
    pairs = [(number(pattern, p), p) for p in paths]
    return [p for v, p in sorted((v, p) for v, p in pairs if v is not None)]


def void_ratio(path):
    with h5py.File(path, "r") as f:
        return attr(f, "void_ratio")


def envelope(path):
    """w2env output: theta (deg), w2, w2_normalized, and root attributes."""
    with h5py.File(path, "r") as f:
        e = {k: f["envelope"][k][()] for k in f["envelope"]} if "envelope" in f else {}
        a = {k: attr(f, k) for k in f.attrs}
        # w2env's interpolated cones (end < start wraps through 0)
        if "cones/start" in f:
            a["cones"] = list(zip(f["cones/start"][()].tolist(), f["cones/end"][()].tolist()))
        if "model/theta" in f:
            e["model_theta"], e["model_w2_normalized"] = f["model/theta"][()], f["model/w2_normalized"][()]
    return e, a


def cones_of(e, a):
    """Instability cones of an envelope: w2env's interpolated /cones when the
    file has them, else the ranges of negative probe directions."""
    return a["cones"] if "cones" in a else cone(e["theta"], e["w2_normalized"])


def cone(theta, w2n):
    """Direction ranges (deg) with W2 < 0 (thesis 4.2.2): list of (lo, hi)
    of consecutive negative directions in the sorted circular sequence."""
    theta = np.asarray(theta, float)
    w2n = np.asarray(w2n, float)
    order = np.argsort(theta)
    t, w = theta[order], w2n[order]
    neg = w < 0
    if not neg.any():
        return []
    if neg.all():
        return [(0.0, 360.0)]
    # start after a non-negative direction so ranges do not wrap in the middle
    start = int(np.argmin(neg)) + 1
    idx = [(start + k) % len(t) for k in range(len(t))]
    ranges, cur = [], None
    for i in idx:
        if neg[i]:
            cur = [t[i], t[i]] if cur is None else [cur[0], t[i]]
        elif cur is not None:
            ranges.append(tuple(cur))
            cur = None
    if cur is not None:
        ranges.append(tuple(cur))
    return ranges
