#!/usr/bin/env python3
"""The control volume around the initiation of a burst of kinetic energy
(thesis 4.3.1, Fig. 4.12-4.13) from a probe's series of states.

  burst_box.py --half-width H FIRST.h5 SAVED.h5... LAST.h5 -o BOX.txt

The initiation is the first state after FIRST whose mean kinetic energy per
particle is at least 10 times FIRST's (the burst has begun), or the state of
largest mean kinetic energy when none is. In that state, of the boxes of
half-width H r_mean (r_mean of all particles) centred on its 50 most
energetic particles, the one holding the most kinetic energy is kept (the
burst is local at its start, so it gathers there), then moved three times to
the energy-weighted centre of the particles it holds, and clipped to the
walls.
BOX.txt gets one line xmin,xmax,ymin,ymax,zmin,zmax (m), what `probe --box`
and `chains --box` take.
"""
import argparse
import os

import h5py
import numpy as np


def energies(path):
    """Positions, per-particle kinetic energy (1/2 m v^2 + 1/2 (2/5 m r^2) w^2, J) and walls of a state."""
    with h5py.File(path, "r") as f:
        x, r = f["particles/position"][()], f["particles/radius"][()]
        v, w = f["particles/velocity"][()], f["particles/angular_velocity"][()]
        rho = float(f["material/density"][()])
        walls = f["walls/position"][()]
    m = rho * 4.0 / 3.0 * np.pi * r ** 3
    return x, 0.5 * m * np.sum(v * v, axis=1) + 0.2 * m * r * r * np.sum(w * w, axis=1), r, walls


def burst_box(paths, half_width):
    states = [energies(p) for p in paths]
    mean = np.array([np.mean(e) for _, e, _, _ in states])
    later = [k for k in range(1, len(states)) if mean[k] >= 10 * mean[0]]
    k = later[0] if later else int(np.argmax(mean[1:]) + 1 if len(states) > 1 else 0)
    x, e, r, walls = states[k]
    h = half_width * float(np.mean(r))
    best, box = -1.0, None
    for c in x[np.argsort(e)[::-1][:50]]:
        inside = np.all(np.abs(x - c) <= h, axis=1)
        if e[inside].sum() > best:
            best, box = e[inside].sum(), c
    for _ in range(3):  # re-centred on the energy it holds: a box about the burst, not at its edge
        inside = np.all(np.abs(x - box) <= h, axis=1)
        if e[inside].sum() > 0:
            box = np.average(x[inside], axis=0, weights=e[inside])
    lo = np.maximum(box - h, walls[0::2])
    hi = np.minimum(box + h, walls[1::2])
    return [v for ax in range(3) for v in (lo[ax], hi[ax])], k


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("states", nargs="+")
    ap.add_argument("--half-width", type=float, required=True, help="half-width of the box, in r_mean")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    box, k = burst_box(a.states, a.half_width)
    with open(a.out + ".tmp", "w") as f:
        f.write(",".join(f"{v:.9g}" for v in box) + "\n")
    os.replace(a.out + ".tmp", a.out)
    print(f"{a.out}: burst initiation in {a.states[k]}, box {', '.join(f'{v:.4g}' for v in box)} m")


if __name__ == "__main__":
    main()
