#!/usr/bin/python3
"""Summary of `make bench-probe`: per-probe wall/CPU time and steps, and totals.

  probe_bench.py DIR FUNB
"""
import glob
import os
import sys

import h5py


def main():
    d, funb = sys.argv[1], sys.argv[2]
    rows = []
    for t in glob.glob(os.path.join(d, "p*.time")):
        start, end, wall_cpu = open(t).read().split("\n")[:3]
        wall, cpu = map(float, wall_cpu.split())
        with h5py.File(t[:-5] + ".h5", "r") as h:
            rows.append((float(h.attrs["theta"]), float(start), float(end), wall, cpu,
                         int(h["run"].attrs["run_steps"]), int(h.attrs["converged"]),
                         float(h.attrs["w2_normalized"]), int(h.attrs["particle_count"])))
    rows.sort()
    print("# bench-probe: %d probes of 5 kPa at 142 kPa/s to F_unb < %s, %d spheres, 1 thread each" %
          (len(rows), funb, rows[0][8]))
    print("# theta_deg  wall_s  cpu_s  steps  converged  W2n")
    for r in rows:
        print("%10.1f %7.1f %6.1f %7d %10d %7.3f" % (r[0], r[3], r[4], r[5], r[6], r[7]))
    span = max(r[2] for r in rows) - min(r[1] for r in rows)
    print("# sum of probe wall times %.0f s, CPU %.0f s, steps %d; analysis wall time %.0f s" %
          (sum(r[3] for r in rows), sum(r[4] for r in rows), sum(r[5] for r in rows), span))
    print("# CPU per particle-step %.4f us" % (1e6 * sum(r[4] for r in rows) / sum(r[5] for r in rows) / rows[0][8]))


if __name__ == "__main__":
    main()
