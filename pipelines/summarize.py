#!/usr/bin/env python3
"""Short summary of state files: where they are, void ratio, stresses, peak eta, F_unb."""
import sys

import h5py
import numpy as np


def main(paths):
    for path in paths:
        with h5py.File(path, "r") as f:
            run = dict(f["run"].attrs) if "run" in f else {}
            tool = f["provenance"].attrs.get("tool", "?")
            if isinstance(tool, bytes):
                tool = tool.decode()
            sigma = np.diag(f.attrs["stress"]) / 1e3
            line = (f"{path} ({tool}): {int(f.attrs['particle_count'])} spheres, "
                    f"void ratio {f.attrs['void_ratio']:.4f}, "
                    f"stress ({sigma[0]:.1f}, {sigma[1]:.1f}, {sigma[2]:.1f}) kPa, "
                    f"F_unb {run.get('funb', float('nan')):.2e}")
            if tool == "triaxial" and "history/eta" in f and len(f["history/eta"]):
                line += f", peak eta {np.max(f['history/eta'][:]):.3f}"
            if "delayed_strain_v" in run:
                line += f", delayed volumetric strain {run['delayed_strain_v']:.2e}"
            if run.get("target_reached", 1.0) != 1.0:
                line += " [target not reached]"
            print(line)
    print("open the .xmf files beside them in ParaView to see the particles")


if __name__ == "__main__":
    main(sys.argv[1:])
