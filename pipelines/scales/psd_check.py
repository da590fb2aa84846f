#!/usr/bin/python3
"""The numbers of a mass-passing PSD table (gen-sample --psd) that thesis
5.2.1 states for its widely graded sample, and optionally of a sample drawn
from it.

  psd_check.py TABLE [--sample STATE.h5] [--check]

prints r_max / r_min, Cu = d60 / d20 (by mass), r_min / r_mean,
<r^3> / r_mean^3 (r_mean the number mean), the edge of a cube of N spheres at
void ratio e and the mass and number fractions of the fines (r < r_mean).
The table's moments are those of gen-sample's draw: mass spread uniformly in
r between rows, so a row interval [r0, r1] of mass dF holds a number of
spheres proportional to dF (r0^-2 - r1^-2) / (2 (r1 - r0)).
--check compares with the thesis (pipelines/report/thesis.py VALUES): range
10 (0.5 %), Cu 1.98 (0.005, its last digit), r_min / r_mean 0.48 (0.005),
<r^3> / r_mean^3 from the box of 5.2.4 (43.7 x 43.7 x 43.5 r_mean for 5,000
spheres at e = 0.55) within 0.02 (the rounding of e to 0.55 alone is 0.3 %
of it), and with --sample, the sample's <r^3> / r_mean^3 against the table's
within 4 standard errors of its size and its radii inside the table's range. Exit status 1 when a check fails."""
import argparse
import math
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "report"))
from thesis import VALUES  # noqa: E402


def number(text, k=0):
    """The k-th number of a thesis value ("5,000" -> 5000)."""
    return float(re.findall(r"[0-9][0-9,]*\.?[0-9]*(?:e-?[0-9]+)?", text)[k].replace(",", ""))


def read_table(path):
    rows = []
    for line in open(path):
        line = line.split("#", 1)[0].split()
        if line:
            rows.append((float(line[0]), float(line[1])))
    r, f = np.array(rows).T
    return r, (f - f[0]) / (f[-1] - f[0])


def table_numbers(r, f):
    """r_min, r_max, d20, d60 (radii), number mean, <r^3> of the table."""
    dF, r0, r1 = np.diff(f), r[:-1], r[1:]
    n = np.sum(dF * (r0 ** -2 - r1 ** -2) / (2 * (r1 - r0)))
    m1 = np.sum(dF * (1 / r0 - 1 / r1) / (r1 - r0))
    mean, r3 = m1 / n, 1 / n
    # fines: the same integrals over r < mean
    rr = np.clip(r, None, mean)
    nf = np.sum(dF * (r0 ** -2 - rr[1:] ** -2) / (2 * (r1 - r0)) * (rr[1:] > r0))
    return dict(rmin=r[0], rmax=r[-1], d20=np.interp(0.2, f, r), d60=np.interp(0.6, f, r), mean=mean, r3=r3,
                fines_mass=float(np.interp(mean, r, f)), fines_number=nf / n)


def sample_numbers(path):
    import h5py
    with h5py.File(path, "r") as h:
        r = np.sort(np.asarray(h["particles/radius"][()], float))
    m = np.cumsum(r ** 3) / np.sum(r ** 3)
    mean, r3 = r.mean(), np.mean(r ** 3)
    # standard errors of the ratios, to first order (delta method)
    n = len(r)
    se_q = math.sqrt(np.var(r ** 3 / mean ** 3 - 3 * r3 / mean ** 4 * (r - mean)) / n)
    return dict(rmin=r[0], rmax=r[-1], d20=np.interp(0.2, m, r), d60=np.interp(0.6, m, r), mean=mean, r3=r3,
                fines_mass=float(m[np.searchsorted(r, mean) - 1]), fines_number=float(np.mean(r < mean)),
                count=n, se_q=se_q)


def edge(v, count, e):
    """Cube edge / r_mean of `count` spheres at void ratio e."""
    return (count * 4 / 3 * math.pi * v["r3"] * (1 + e)) ** (1 / 3) / v["mean"]


def show(name, v, count, e):
    print(f"{name}: r_max/r_min {v['rmax'] / v['rmin']:.4g}, Cu = d60/d20 {v['d60'] / v['d20']:.4f} "
          f"(d20 {v['d20'] / v['rmin']:.3f}, d60 {v['d60'] / v['rmin']:.3f} r_min), r_min/r_mean "
          f"{v['rmin'] / v['mean']:.4f}, <r^3>/r_mean^3 {v['r3'] / v['mean'] ** 3:.4f}, edge at {count:g} spheres "
          f"and e = {e:g}: {edge(v, count, e):.2f} r_mean; fines r < r_mean: {100 * v['fines_mass']:.1f} % of the "
          f"mass, {100 * v['fines_number']:.1f} % of the spheres")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("table")
    ap.add_argument("--sample", help="a state file drawn from the table (gen-sample --psd TABLE)")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    count, e = number(VALUES["ch5_particles"]), number(VALUES["ch5_void_ratio"])
    lx, ly, lz = (number(VALUES["ch5_sample_edge"], k) for k in range(3))
    want = {"range": number(VALUES["ch5_size_ratio"]), "cu": number(VALUES["ch5_cu"]),
            "rmin": number(VALUES["sweep_radius"]), "q": lx * ly * lz / (count * 4 / 3 * math.pi * (1 + e))}
    t = table_numbers(*read_table(a.table))
    show("table", t, count, e)
    print(f"thesis: r_max/r_min {want['range']:g}, Cu {want['cu']:g}, r_min/r_mean {want['rmin']:g}, "
          f"<r^3>/r_mean^3 {want['q']:.4f} (box {lx:g} x {ly:g} x {lz:g} r_mean, cube root "
          f"{(lx * ly * lz) ** (1 / 3):.2f})")
    bad = []

    def close(what, got, ref, tol):
        if not abs(got - ref) <= tol:
            bad.append(f"{what} {got:.4g}, expected {ref:.4g} +- {tol:.2g}")

    if a.check:
        close("table r_max/r_min", t["rmax"] / t["rmin"], want["range"], 0.005 * want["range"])
        close("table Cu", t["d60"] / t["d20"], want["cu"], 0.005)
        close("table r_min/r_mean", t["rmin"] / t["mean"], want["rmin"], 0.005)
        close("table <r^3>/r_mean^3", t["r3"] / t["mean"] ** 3, want["q"], 0.02)
    if a.sample:
        s = sample_numbers(a.sample)
        show(f"sample ({s['count']} spheres)", s, count, e)
        if a.check:
            close("sample <r^3>/r_mean^3", s["r3"] / s["mean"] ** 3, t["r3"] / t["mean"] ** 3, 4 * s["se_q"])
            if s["rmax"] / s["rmin"] > t["rmax"] / t["rmin"] * (1 + 1e-9):
                bad.append(f"sample r_max/r_min {s['rmax'] / s['rmin']:.4g} beyond the table's")
    for b in bad:
        print("FAIL:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
