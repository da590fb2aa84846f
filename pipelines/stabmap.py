#!/usr/bin/env python3
"""The stability map of a sample (pipelines/stabmap.mk): the verdict of the
cone search (pipelines/cones.mk, w2env --next-directions) at stress ratios
along the sample's triaxial path, and the bisection of the first flip from
stable (no cone) to unstable (a cone: W2n < 0 in some direction).

  stabmap.py stop-strain TRIAXIAL.h5 --eta V
      the axial strain of the first history row of the axial stage with
      eta >= V: a triaxial run from the same sample stopped there has passed
      the first crossing of V (the run is the same up to that step whatever
      its --axial-strain and --save-eta: pipelines/README.md, "Stability
      maps"); an error naming the peak when the test never reaches V
  stabmap.py next --tolerance T [--margin M] POINT... -o FILE
      writes the next stress ratio to visit (empty when the bracket is at
      most T wide or there is no flip); POINT is ROUND,REUSED,SEARCH.h5 with
      SEARCH.h5 the cone search's w2env file of the state named eta<v>
  stabmap.py collect --sample NAME --tolerance T [--margin M] [--round-limit] POINT... -o MAP.h5
      the map (data-schema/stabmap-v1.schema)
  stabmap.py plot MAP.h5 [MAP.h5 ...] -o MAP.svg
      cone width and W2n min against eta, eta_c and its bracket marked

The bracket: with the points sorted by eta, eta_c is the smallest unstable
eta above a stable one, the stable end the largest stable eta below it. The
next eta is the bracket's middle: the bracket halves each round, and the
etas visited do not depend on T (a smaller T continues the bisection of a
larger one with the states it made).
"""
import argparse
import math
import os
import re
import sys

import h5py
import numpy as np

SCHEMA, VERSION = "granular-lab/stabmap", 1


def eta_of_name(path):
    """The stress ratio in a state's name, .../eta<v>.h5."""
    m = re.fullmatch(r"eta([0-9.eE+-]+?)(_.*)?\.h5", os.path.basename(path))
    if not m:
        raise SystemExit(f"stabmap.py: {path}: not named eta<v>.h5")
    return float(m.group(1))


def fmt_eta(v):
    """As the tools name saved states (%g)."""
    return f"{v:g}"


def read_point(spec, margin=0.0):
    """ROUND,REUSED,SEARCH.h5 -> dict of the point (the cone search's verdict and its numbers)."""
    try:
        rnd, reused, path = spec.split(",", 2)
        rnd, reused = int(rnd), int(reused)
    except ValueError:
        raise SystemExit(f"stabmap.py: point '{spec}': not ROUND,REUSED,SEARCH.h5")
    with h5py.File(path, "r") as f:
        a = f.attrs
        if a.get("schema") not in ("granular-lab/w2env", b"granular-lab/w2env"):
            raise SystemExit(f"stabmap.py: {path}: not a w2env file")
        cones = []
        if "cones" in f and len(f["cones/start"]):
            g = f["cones"]
            lo = g["start_estimate"][()] if "start_estimate" in g else g["start"][()]
            hi = g["end_estimate"][()] if "end_estimate" in g else g["end"][()]
            cones = list(zip(lo.tolist(), hi.tolist()))
        p = dict(eta=eta_of_name(path), round=rnd, reused=reused, path=path,
                 stress_ratio=float(a["stress_ratio"]), unstable=int(a["unstable"]),
                 cone_count=int(a["cone_count"]), w2n_min=float(a["w2n_min"]),
                 theta_w2n_min=float(a["theta_w2n_min"]), probe_count=int(a["probe_count"]),
                 search_done=int(a.get("search_done", 1)), cones=cones)
    # W2n < 0 in some direction is a cone (the decision of "unstable"); a positive margin counts a state whose
    # W2n min is below it as unstable too (the map of nearness to instability)
    p["unstable"] = int(bool(p["unstable"] or p["cone_count"] > 0 or p["w2n_min"] < margin))
    p["cone_width"] = sum((hi - lo) % 360.0 for lo, hi in cones)
    p["search_seconds"] = search_seconds(path)
    p["prepare_seconds"] = 0.0 if reused else prepare_seconds(path)
    return p


def _seconds(path):
    try:
        return float(open(path).read().split()[0])
    except (OSError, ValueError, IndexError):
        return math.nan


def search_seconds(search):
    """Sum of the rounds' probe and w2env seconds (cones.mk's <search>/rounds.tsv)."""
    tsv = os.path.join(search[:-3], "rounds.tsv")
    if not os.path.exists(tsv):
        return math.nan
    rows = [r.split("\t") for r in open(tsv).read().splitlines()[1:] if r.strip()]
    return sum(float(r[3]) + float(r[4]) for r in rows)


def prepare_seconds(search):
    """A new state's preparation: D/states/triaxial_eta<v>.seconds (the triaxial run) and D/stable/eta<v>.seconds
    (stabilize) beside the search D/cones/eta<v>.h5 (stabmap.mk writes them)."""
    d, name = os.path.dirname(os.path.dirname(search)), os.path.basename(search)[:-3]
    return _seconds(os.path.join(d, "states", f"triaxial_{name}.seconds")) + \
        _seconds(os.path.join(d, "stable", f"{name}.seconds"))


def bracket(points):
    """(status, stable, unstable): the first flip of the verdict along eta (see the module's docstring)."""
    pts = sorted(points, key=lambda p: p["eta"])
    for k, p in enumerate(pts):
        if p["unstable"]:
            if k == 0:
                return "below", None, p["eta"]
            return "bracketed", pts[k - 1]["eta"], p["eta"]
    return "none", None, None


def next_eta(points, tol):
    """The next eta to visit, or None: the middle of the bracket (to the 6 digits of the saved states' names)."""
    status, lo, hi = bracket(points)
    if status != "bracketed" or hi - lo <= tol * (1 + 1e-9):
        return None
    v = float(f"{0.5 * (lo + hi):.6g}")
    if not lo < v < hi:
        raise SystemExit(f"stabmap.py: the bracket [{lo:g}, {hi:g}] is narrower than the names' 6 digits")
    return v


def cmd_stop_strain(args):
    with h5py.File(args.triaxial, "r") as f:
        h = f["history"]
        t, eps, eta = h["time"][()], h["strain_zz"][()], h["eta"][()]
        t0 = f["run"].attrs["axial_start_time"] if "run" in f and "axial_start_time" in f["run"].attrs else t[0]
    axial = t >= t0
    hit = np.nonzero(axial & (eta >= args.eta))[0]
    if not len(hit):
        raise SystemExit(f"error: {args.triaxial}: eta never reaches {args.eta:g} (peak {np.max(eta[axial]):.4f})")
    print(repr(float(eps[hit[0]])))


def cmd_next(args):
    v = next_eta([read_point(s, args.margin) for s in args.points], args.tolerance)
    tmp = args.output + ".tmp"
    with open(tmp, "w") as fh:
        if v is not None:
            fh.write(fmt_eta(v) + "\n")
    os.replace(tmp, args.output)


def cmd_collect(args):
    pts = sorted((read_point(s, args.margin) for s in args.points), key=lambda p: p["eta"])
    if not pts:
        raise SystemExit("stabmap.py collect: no point")
    etas = [p["eta"] for p in pts]
    if len(set(etas)) != len(etas):
        raise SystemExit(f"stabmap.py collect: an eta twice: {etas}")
    status, lo, hi = bracket(pts)
    if status == "bracketed" and (args.round_limit or hi - lo > args.tolerance * (1 + 1e-9)):
        status = "open"
    tmp = args.output + ".tmp"
    with h5py.File(tmp, "w") as f:
        a = f.attrs
        a["schema"], a["schema_version"] = SCHEMA, np.int64(VERSION)
        a["sample"], a["status"] = args.sample, status
        a["tolerance"], a["tolerance_unit"] = args.tolerance, "1"
        a["margin"], a["margin_unit"] = args.margin, "1"
        if hi is not None:
            a["eta_c"], a["eta_c_unit"] = hi, "1"
            a["bracket_unstable"], a["bracket_unstable_unit"] = hi, "1"
        if lo is not None:
            a["bracket_stable"], a["bracket_stable_unit"] = lo, "1"
        a["eta_max"], a["eta_max_unit"] = max(etas), "1"
        a["round_count"] = np.int64(max(p["round"] for p in pts))
        a["point_count"] = np.int64(len(pts))
        a["new_state_count"] = np.int64(sum(1 - p["reused"] for p in pts))
        a["probe_count"] = np.int64(sum(p["probe_count"] for p in pts))
        a["prepare_seconds"], a["prepare_seconds_unit"] = float(np.nansum([p["prepare_seconds"] for p in pts])), "s"
        a["search_seconds"], a["search_seconds_unit"] = float(np.nansum([p["search_seconds"] for p in pts])), "s"
        g = f.create_group("points")
        cols = (("eta", "1", float, "stress ratio at which the triaxial test saved the state (its name)"),
                ("stress_ratio", "1", float, "eta = q/p of the stabilized state probed"),
                ("round", "1", int, "0: the map's starting list; k: bisection round k"),
                ("reused", "1", int, "1: the chapter's stabilized state, 0: prepared by the map"),
                ("unstable", "1", int, "1: the cone search found a cone"),
                ("cone_count", "1", int, "cones found"),
                ("cone_width", "deg", float, "total width of the cones"),
                ("w2n_min", "1", float, "smallest normalized second-order work"),
                ("theta_w2n_min", "deg", float, "its direction in Rendulic's plane"),
                ("probe_count", "1", int, "probes of the cone search"),
                ("search_done", "1", int, "1: the search ended with nothing left to probe"),
                ("prepare_seconds", "s", float, "wall time of the triaxial run and stabilize (0: reused)"),
                ("search_seconds", "s", float, "wall time of the cone search's rounds"))
        for name, unit, kind, desc in cols:
            d = g.create_dataset(name, data=np.array([p[name] for p in pts], dtype=np.float64 if kind is float
                                                     else np.int64))
            d.attrs["unit"], d.attrs["description"] = unit, desc
        c = f.create_group("cones")
        rows = [(k, lo_, hi_) for k, p in enumerate(pts) for lo_, hi_ in p["cones"]]
        for k, (name, unit, desc) in enumerate((("point", "1", "row of /points"), ("start", "deg", "start edge"),
                                                ("end", "deg", "end edge"))):
            d = c.create_dataset(name, data=np.array([r[k] for r in rows], dtype=np.int64 if k == 0 else np.float64))
            d.attrs["unit"], d.attrs["description"] = unit, desc
    os.replace(tmp, args.output)
    print(f"{args.output}: {args.sample}: {status}" + (f", eta_c = {hi:g}" if hi is not None else "")
          + (f" in [{lo:g}, {hi:g}]" if lo is not None else "") + f", {len(pts)} etas, "
          f"{sum(p['probe_count'] for p in pts)} probes")


def cmd_plot(args):
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "report"))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from common import stability_map_axes
    fig = plt.figure(figsize=(9, 3.6))
    stability_map_axes(fig, [(os.path.basename(os.path.dirname(p)), p) for p in args.maps])
    tmp = args.output + ".tmp.svg"
    fig.savefig(tmp)
    os.replace(tmp, args.output)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("stop-strain")
    s.add_argument("triaxial")
    s.add_argument("--eta", type=float, required=True)
    s = sub.add_parser("next")
    s.add_argument("--tolerance", type=float, required=True)
    s.add_argument("--margin", type=float, default=0.0)
    s.add_argument("points", nargs="+")
    s.add_argument("-o", "--output", required=True)
    s = sub.add_parser("collect")
    s.add_argument("--sample", required=True)
    s.add_argument("--tolerance", type=float, required=True)
    s.add_argument("--margin", type=float, default=0.0)
    s.add_argument("--round-limit", action="store_true", help="the bisection stopped at its round limit")
    s.add_argument("points", nargs="+")
    s.add_argument("-o", "--output", required=True)
    s = sub.add_parser("plot")
    s.add_argument("maps", nargs="+")
    s.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    if getattr(args, "tolerance", 1.0) <= 0:
        ap.error("--tolerance must be positive")
    {"stop-strain": cmd_stop_strain, "next": cmd_next, "collect": cmd_collect, "plot": cmd_plot}[args.cmd](args)


if __name__ == "__main__":
    main()
