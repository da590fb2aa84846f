#!/usr/bin/env python3
"""The control volume around the initiation of a burst of kinetic energy
(thesis 4.3.1, Fig. 4.12-4.13) from a probe's series of states, or of the
k-th outburst of a coupled flow (thesis 5.1, Fig. 5.8 and 5.15).

  burst_box.py --half-width H FIRST.h5 SAVED.h5... LAST.h5 -o BOX.txt
  burst_box.py --half-width H --flow FLOW.h5 --burst K FIRST.h5 SAVED.h5... LAST.h5 -o BOX.txt

The initiation is the first state after FIRST whose mean kinetic energy per
particle is at least 10 times FIRST's (the burst has begun), or the state of
largest mean kinetic energy when none is.

With --flow (a seep coupled output; the states are its series in time
order), the outbursts come from FLOW's /history: with E* = /@burst_energy
and tail = /@burst_tail (seep --burst-energy, --burst-tail), an outburst
begins where the mean kinetic energy per particle rises above E* (the
onsets the report draws) and lasts while it is above E* or was within
tail; a rise within tail of the last sample above E* belongs to the same
outburst (seep's dense saving runs on through it: one block of states), a
later one starts the next. The run starting above E* is no outburst until
it has fallen below E* (the start of an under-stabilized sample, not the
flow's doing). Outburst K's initiation is then found as above with FIRST the
last state before its onset and the states saved during it (time after the
last history sample below E*, up to tail after its first sample back below
E*). Without an outburst K, or without a state saved in it, BOX.txt says
`none: why`. In that state, of the boxes of
half-width H r_mean (r_mean of all particles) centred on its 50 most
energetic particles, the one holding the most kinetic energy is kept (the
burst is local at its start, so it gathers there), then moved three times to
the energy-weighted centre of the particles it holds, and clipped to the
walls.
BOX.txt gets one line xmin,xmax,ymin,ymax,zmin,zmax (m), what `probe --box`
and `chains --box` take; with --flow a second line, `# ` and the outburst's
onset and initiation (run times from the flow's start).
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
    """The box (xmin, xmax, ..., zmax) around the initiation and the index of the initiation's state."""
    states = [energies(p) for p in paths]
    mean = np.array([np.mean(e) for _, e, _, _ in states])
    later = [k for k in range(1, len(states)) if mean[k] >= 10 * mean[0]]
    k = later[0] if later else int(np.argmax(mean[1:]) + 1 if len(states) > 1 else 0)
    return box_in(states[k], half_width), k


def outbursts(flow):
    """[(last sample below E* before the onset, first sample back below E*
    or the last)] run times of the outbursts of a coupled flow's /history
    (see the module's text), and the flow's tail (s)."""
    with h5py.File(flow, "r") as f:
        t = np.asarray(f["history/time"][()], float)
        e = np.asarray(f["history/kinetic_energy"][()], float) / len(f["particles/radius"])
        thr, tail = float(f.attrs["burst_energy"]), float(f.attrs.get("burst_tail", 0.0))
    above = e > thr
    out = []  # [index before the onset, index back below or None]
    for k in range(1, len(t)):
        if above[k] and not above[k - 1]:
            if out and t[k] - t[out[-1][1] - 1] <= tail:
                out[-1][1] = None  # within tail of its last sample above: the same outburst
            else:
                out.append([k - 1, None])
        elif above[k - 1] and not above[k] and out:
            out[-1][1] = k
    return [(t[a], t[len(t) - 1 if b is None else b]) for a, b in out], tail


def flow_burst_box(paths, half_width, flow, burst):
    """Outburst `burst` (1-based) of the flow: (box or None, note)."""
    bursts, tail = outbursts(flow)
    with h5py.File(flow, "r") as f:
        thr = float(f.attrs["burst_energy"])
        t0 = float(f["run"].attrs["seep_start_time"]) if "run" in f and "seep_start_time" in f["run"].attrs \
            else float(f["history/time"][0])
    if len(bursts) < burst:
        return None, f"none: the flow has {len(bursts)} outburst{'s' if len(bursts) != 1 else ''} (rises of the " \
                     f"mean kinetic energy per particle above {thr:g} J more than {tail:g} s after the last sample above)"
    below, back = bursts[burst - 1]  # last sample below E* before the onset, first one back below
    times = []
    for p in paths:
        with h5py.File(p, "r") as f:
            times.append(float(f.attrs["time"]))
    eps = 1e-9 * max(1.0, abs(back))
    ref = [k for k, t in enumerate(times) if t <= below + eps]
    during = [k for k, t in enumerate(times) if below + eps < t <= back + tail + eps]
    if not ref or not during:
        return None, f"none: no state saved during outburst {burst} (t = {below - t0:.6g}-{back - t0:.6g} s)"
    sel = [ref[-1]] + during
    box, k = burst_box([paths[i] for i in sel], half_width)
    return box, (f"# outburst {burst}: onset after t = {below - t0:.6g} s, initiation in {paths[sel[k]]} "
                 f"(t = {times[sel[k]] - t0:.6g} s)")


def box_in(state, half_width):
    """The box of half-width half_width r_mean about the most energetic spot of a state."""
    x, e, r, walls = state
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
    return [v for ax in range(3) for v in (lo[ax], hi[ax])]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("states", nargs="+")
    ap.add_argument("--half-width", type=float, required=True, help="half-width of the box, in r_mean")
    ap.add_argument("--flow", help="seep coupled output: the box of its outburst --burst")
    ap.add_argument("--burst", type=int, default=1, help="with --flow: which outburst (1, 2, ...)")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    if a.flow:
        box, note = flow_burst_box(a.states, a.half_width, a.flow, a.burst)
    else:
        box, k = burst_box(a.states, a.half_width)
        note = None
    with open(a.out + ".tmp", "w") as f:
        f.write((",".join(f"{v:.9g}" for v in box) if box is not None else note) + "\n")
        if box is not None and note:
            f.write(note + "\n")
    os.replace(a.out + ".tmp", a.out)
    if box is None:
        print(f"{a.out}: {note}")
    else:
        where = note[2:] if note else f"burst initiation in {a.states[k]}"
        print(f"{a.out}: {where}, box {', '.join(f'{v:.4g}' for v in box)} m")


if __name__ == "__main__":
    main()
