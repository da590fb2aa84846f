#!/usr/bin/python3
"""Plots directional analyses written by w2env (data-schema/w2env-v1.schema).

  plot_w2env.py A.h5 [B.h5 ...] -o OUT.svg [--labels a,b,...]

Left: the circular representation of the normalized second-order work of
thesis Fig. 4.3 (radius 1 + W2n, so W2 < 0 inside the red dashed W2 = 0
circle), one closed curve per file, with the fitted model (eq. 4.23) when the
file has one. Right: the incremental strain response envelope in
(sqrt(2) d eps_xx, d eps_zz) (Fig. 4.20). The format follows the extension
(.svg, .png, .pdf).
"""
import argparse
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def closed(a):
    return np.append(a, a[:1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", help="w2env output files")
    ap.add_argument("-o", "--out", required=True, help="figure file (.svg, .png or .pdf)")
    ap.add_argument("--labels", help="comma-separated legend labels, one per input")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    labels = args.labels.split(",") if args.labels else args.inputs
    if len(labels) != len(args.inputs):
        sys.exit("error: --labels: %d labels for %d inputs" % (len(labels), len(args.inputs)))

    fig = plt.figure(figsize=(11, 5))
    polar = fig.add_subplot(1, 2, 1, projection="polar")
    strain = fig.add_subplot(1, 2, 2)
    t = np.linspace(0, 2 * np.pi, 361)
    polar.plot(t, np.ones_like(t), "r--", lw=1, label="W2 = 0")
    for path, label in zip(args.inputs, labels):
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            sys.exit("error: %s: %s" % (path, e))
        with f:
            if f.attrs.get("schema") != "granular-lab/w2env":
                sys.exit("error: %s: not a w2env file" % path)
            th = np.radians(f["envelope/theta"][:])
            w2n = f["envelope/w2_normalized"][:]
            (line,) = polar.plot(closed(th), closed(1 + w2n), "o-", ms=3, label=label)
            e = f["envelope/strain_rendulic"][:]
            strain.plot(closed(e[:, 0]), closed(e[:, 1]), "o-", ms=3, color=line.get_color(), label=label)
            if "model" in f:
                mt = np.radians(f["model/theta"][:])
                polar.plot(closed(mt), closed(1 + f["model/w2_normalized"][:]), "-", lw=0.8,
                           color=line.get_color(), alpha=0.7)
                me = f["model/strain_rendulic"][:]
                strain.plot(closed(me[:, 0]), closed(me[:, 1]), "-", lw=0.8, color=line.get_color(), alpha=0.7)
    polar.set_rmax(2.1)
    polar.set_rticks([0.5, 1, 1.5, 2])
    polar.set_yticklabels(["-0.5", "0", "0.5", "1"])
    polar.set_title("normalized W2 (radius 1 + W2n)", fontsize=10)
    polar.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.15), fontsize=8)
    strain.axhline(0, color="0.7", lw=0.5)
    strain.axvline(0, color="0.7", lw=0.5)
    strain.set_xlabel(r"$\sqrt{2}\,d\varepsilon_{xx}$")
    strain.set_ylabel(r"$d\varepsilon_{zz}$")
    strain.set_title("incremental strain response (contraction > 0)", fontsize=10)
    strain.ticklabel_format(style="sci", scilimits=(-3, 3))
    strain.set_aspect("equal", adjustable="datalim")
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.out)


if __name__ == "__main__":
    main()
