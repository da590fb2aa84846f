"""Reads a granular-lab state file for the benchmark scripts (YADE, LAMMPS)."""
import math
import sys

import h5py
import numpy as np


def load_packing(path):
    """Particles, walls, material, time step and contact shear forces of a state file.

    dt is the file's time step, or the critical estimate of eq. 2.26 when the
    file has none (0)."""
    with h5py.File(path, "r") as f:
        p = {name: f["particles/" + name][...] for name in ("radius", "position", "velocity", "angular_velocity")}
        p["walls"] = f["walls/position"][...]
        p["wall_force"] = f["walls/force"][...]
        p["material"] = {k: float(f["material"][k][()]) for k in f["material"].keys()}
        p["dt"] = float(f.attrs["timestep"])
        p["contact_pair"] = f["contacts/pair"][...] if "contacts/pair" in f else np.zeros((0, 2), dtype=np.int64)
        p["contact_shear_force"] = f["contacts/shear_force"][...] if "contacts/shear_force" in f else np.zeros((0, 3))
    if p["dt"] <= 0:
        m = p["material"]
        p["dt"] = m.get("timestep_safety", 0.6) * float(p["radius"].min()) * math.sqrt(m["density"] / m["young_modulus"])
    return p


def yade_materials(O, FrictMat, mat):
    """YADE materials for our contact law: spheres with the packing's modulus,
    stiffness ratio (YADE's `poisson` is k_t/k_n), friction and density, and
    frictionless walls. Returns (sphere_material_id, wall_material_id)."""
    common = dict(young=mat["young_modulus"], poisson=mat["stiffness_ratio"], density=mat["density"])
    spheres = O.materials.append(FrictMat(frictionAngle=math.radians(mat["friction_angle"]), label="spheres", **common))
    walls = O.materials.append(FrictMat(frictionAngle=0.0, label="walls", **common))
    return spheres, walls


def yade_boxed_packing(O, utils, Vector3, FrictMat, pk, mat):
    """The packing's spheres (with their velocities) and six planar walls in
    YADE's scene, materials from yade_materials. Returns the wall body ids,
    in our wall order (x min, x max, y min, ..., z max)."""
    sphere_mat, wall_mat = yade_materials(O, FrictMat, mat)
    radius, pos, vel, angvel = pk["radius"], pk["position"], pk["velocity"], pk["angular_velocity"]
    O.bodies.append([utils.sphere(tuple(map(float, pos[p])), float(radius[p]), material=sphere_mat)
                     for p in range(len(radius))])
    for p in range(len(radius)):
        O.bodies[p].state.vel = Vector3(*map(float, vel[p]))
        O.bodies[p].state.angVel = Vector3(*map(float, angvel[p]))
    wall_ids = []
    for w in range(6):
        pt = [0.0, 0.0, 0.0]
        pt[w // 2] = float(pk["walls"][w])
        wall_ids.append(O.bodies.append(utils.wall(tuple(pt), w // 2, sense=0, material=wall_mat)))
    return wall_ids


def yade_shear_history(utils, Vector3, pk):
    """Creates the state's contacts in YADE with their shear forces (after
    O.engines is set); returns how many were imported."""
    imported = 0
    for (i, j), fs in zip(pk["contact_pair"], pk["contact_shear_force"]):
        try:
            inter = utils.createInteraction(int(i), int(j))
        except Exception:
            continue
        # Our shear force acts on pair[0] = i; YADE applies -shearForce to id1.
        inter.phys.shearForce = Vector3(*map(float, -fs if inter.id1 == int(i) else fs))
        imported += 1
    return imported


def report(lines, out=""):
    """Prints a benchmark's result lines and writes them to `out` when given."""
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    sys.stdout.flush()
    if out:
        with open(out, "w") as f:
            f.write(text)
