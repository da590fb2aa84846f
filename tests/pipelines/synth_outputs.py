#!/usr/bin/env python3
"""Builds, from the state files of a tiny chapter 4 run, files with the
output contracts of the tools that may not be in the tree yet (probe, w2env,
chains, autocorr, porenet, transport, seep, erode: their --help and issues
3-6), laid out as chapter{3,4,5}.mk and outlook.mk lay them out, so that every figure of
the reports is drawn in a test. The W2 envelopes have a known cone.

  synth_outputs.py TINY_CHAPTER4_DIR OUT_ROOT
"""
import os
import shutil
import sys

import h5py
import numpy as np

src, root = sys.argv[1:3]
rng = np.random.default_rng(7)
THETAS = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]


def cp(a, b):
    os.makedirs(os.path.dirname(b), exist_ok=True)
    shutil.copy(a, b)
    return b


def w2n_curve(eta):
    # negative for theta in [180, 270] only when eta >= 0.3: a known cone
    return [(-0.2 if (eta >= 0.3 and 180 <= t <= 270) else 0.5 + 0.1 * np.cos(np.radians(t))) for t in THETAS]


def envelope(path, eta, elastic=False):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    w = w2n_curve(eta)
    with h5py.File(path, "w") as f:
        g = f.create_group("envelope")
        g["theta"] = np.array(THETAS)
        g["w2"] = np.array(w) * 25.0
        g["w2_normalized"] = np.array(w)
        f.attrs["unstable"] = int(min(w) < 0)
        g["strain_rendulic"] = np.array([[1e-4 * np.cos(np.radians(t)), 1e-4 * np.sin(np.radians(t))] for t in THETAS])
        if elastic:
            f["model/theta"] = np.arange(0, 360, 0.5)
            f["model/w2_normalized"] = 0.5 * np.cos(np.radians(f["model/theta"][()] - 45))
            for k, v in dict(E_h=80e6, E_v=95e6, nu=0.2, phi_deg=40.0, dphi_deg=5.0, eps_p=1e-4).items():
                f.attrs[k] = v


def stability_map(path, sample, etas, unstable, tol=0.05):
    """A stability map (data-schema/stabmap-v1.schema) with the flip of w2n_curve: a cone from eta 0.3 on."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    etas, uns = np.array(etas, float), np.array(unstable, np.int64)
    flips = [k for k in range(1, len(etas)) if uns[k] and not uns[k - 1]]
    with h5py.File(path, "w") as f:
        a = f.attrs
        a["schema"], a["schema_version"], a["sample"] = "granular-lab/stabmap", np.int64(1), sample
        a["status"] = "bracketed" if flips else ("below" if uns[0] else "none")
        a["tolerance"], a["margin"], a["eta_max"] = tol, 0.0, etas.max()
        if flips:
            a["bracket_stable"], a["bracket_unstable"] = etas[flips[0] - 1], etas[flips[0]]
            a["eta_c"] = etas[flips[0]]
        elif uns[0]:
            a["eta_c"] = a["bracket_unstable"] = etas[0]
        a["round_count"] = np.int64(1 if len(etas) > 1 else 0)
        a["point_count"], a["new_state_count"], a["probe_count"] = np.int64(len(etas)), np.int64(1), np.int64(14 * len(etas))
        a["prepare_seconds"], a["search_seconds"] = 3.0, 20.0
        g = f.create_group("points")
        cols = dict(eta=etas, stress_ratio=etas + 0.002, round=np.int64(np.arange(len(etas)) == 1), reused=np.int64(np.arange(len(etas)) != 1),
                    unstable=uns, cone_count=uns, cone_width=90.0 * uns, w2n_min=np.where(uns, -0.2, 0.4),
                    theta_w2n_min=np.full(len(etas), 225.0), probe_count=np.full(len(etas), 14, np.int64),
                    search_done=np.ones(len(etas), np.int64), prepare_seconds=3.0 * (np.arange(len(etas)) == 1),
                    search_seconds=np.full(len(etas), 20.0 / len(etas)))
        for k, v in cols.items():
            g[k] = v
            g[k].attrs["unit"] = "deg" if k in ("cone_width", "theta_w2n_min") else "s" if k.endswith("seconds") else "1"
        c = f.create_group("cones")
        k = np.nonzero(uns)[0]
        c["point"], c["start"], c["end"] = k.astype(np.int64), np.full(len(k), 180.0), np.full(len(k), 270.0)


def model(path, eta, reference=None, phi=110.0, dphi=30.0, eps_p=1e-3):
    """w2env with a fitted model (--elastic --eps-p-factors) or a refit (--reference):
    the model of eq. 4.10 and 4.18 sampled at the probe directions and on the 0.5 deg grid."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    eh, ev, nu, s = 80e6, 95e6, 0.2, 5e3
    a, b, c = (1 - nu) / eh, np.sqrt(2) * nu / eh, 1 / ev

    def strains(theta):
        t = np.radians(theta)
        el = np.stack([s * (a * np.cos(t) - b * np.sin(t)), s * (-b * np.cos(t) + c * np.sin(t))], axis=1)
        g = np.maximum(0, np.cos(t - np.radians(phi + dphi)))
        pl = np.stack([g * np.cos(np.radians(phi)), g * np.sin(np.radians(phi))], axis=1)
        return el, pl

    def w2n(theta, el, pl, scale=1.0):
        t = np.radians(theta)
        tot = el + scale * eps_p * pl
        return (np.cos(t) * tot[:, 0] + np.sin(t) * tot[:, 1]) / np.hypot(tot[:, 0], tot[:, 1])

    th, grid = np.array(THETAS), np.arange(0, 360, 0.5)
    el, pl = strains(th)
    gel, gpl = strains(grid)
    with h5py.File(path, "w") as f:
        f["envelope/theta"], f["envelope/strain_rendulic"] = th, el + eps_p * pl
        f["envelope/w2_normalized"] = w2n(th, el, pl)
        f["split/elastic_strain_rendulic"], f["split/plastic_strain_rendulic"] = el, eps_p * pl
        f["model/theta"], f["model/w2_normalized"] = grid, w2n(grid, gel, gpl)
        f["model/strain_rendulic"] = gel + eps_p * gpl
        f["model/elastic_strain_rendulic"], f["model/plastic_strain_rendulic"] = gel, eps_p * gpl
        r = 10 ** np.linspace(-1, 1, 201)
        f["admissibility/ev_over_eh"] = r
        f["admissibility/nu_min"] = (-1 - np.sqrt(1 + 8 * r)) / (4 * r)
        f["admissibility/nu_max"] = (-1 + np.sqrt(1 + 8 * r)) / (4 * r)
        sc = np.array([1, 0.05, 0.02, 0.01])
        f["scan/eps_p_factor"], f["scan/cone_width"] = sc, np.array([40.0, 10.0, 0.0, 0.0])
        f["scan/w2_normalized"] = np.array([w2n(grid, gel, gpl, k) for k in sc])
        for k, v in dict(E_h=eh, E_v=ev, nu=nu, phi_deg=phi, dphi_deg=dphi, eps_p=eps_p, magnitude=s,
                         plastic_rms=1e-5, tilt_theta_deg=-52.0, material_friction_deg=8.0, plastic_range_start=45.0,
                         plastic_range_end=225.0, material_friction_printed_deg=25.0,
                         plastic_range_printed_start=62.0, plastic_range_printed_end=242.0,
                         plastic_fit_range_start=(phi + dphi - 90) % 360, plastic_fit_range_end=(phi + dphi + 90) % 360,
                         nu_admissible_min=-0.9, nu_admissible_max=0.47, elastically_admissible=1,
                         stress_ratio=eta).items():
            f.attrs[k] = v
        if reference is not None:
            f.attrs["elastic_from_reference"] = 1
            for k, v in reference.items():
                f.attrs["reference_" + k] = v
            f.attrs["eps_p_fixed_flow"] = 0.9 * eps_p
            f["model/w2_normalized_fixed_flow"] = w2n(grid, gel, gpl, 0.9)


def probe(state, path, theta, mag):
    cp(state, path)
    with h5py.File(path, "r+") as f:
        f.attrs["theta"], f.attrs["magnitude"] = theta, mag
        f.attrs["w2"], f.attrs["w2_normalized"], f.attrs["converged"] = 1.0, 0.5, 1
        ip = f["contacts/sliding_index"]
        ip[...] = np.clip(ip[()] * rng.uniform(0.5, 1.0, ip.shape), 0, 1)
        f.attrs["strain"] = np.asarray(f.attrs["strain"]) + 1e-4 * np.diag([np.cos(np.radians(theta)), np.cos(np.radians(theta)), np.sin(np.radians(theta))])


def chains(state, path, series=1, fraction=0.27):
    with h5py.File(state, "r") as s:
        n = len(s["particles/radius"])
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with h5py.File(path, "w") as f:
        f["particles/chained"] = (rng.uniform(size=n) < fraction).astype(np.uint8)
        f["particles/stress"] = np.zeros((n, 3, 3))
        f["chains/length"] = rng.integers(3, 9, size=12).astype(float)
        for k, v in dict(chained_fraction=fraction, chain_count=12, mean_chain_length=4.5, rattler_fraction=0.3,
                         sliding_fraction_0_9=0.05, particle_count=n).items():
            f.attrs[k] = v
        if series > 1:
            f["series/n_born"] = np.arange(series) * 3.0
            f["series/n_died"] = np.arange(series) * 2.0


def probe_history(path, theta, mag, unstable=False, stages=(), box=False, t0=1.0):
    """Replaces /history of a probe file with probe's columns (data-schema/README.md, "Probe files"): stiffness
    stages (probe_time -1) at the scales `stages`, then a 0.035 s ramp and a hold; an unstable probe loses
    control (the zz stress lags, the strains grow to 1 %, W2_ext < 0) and has a kinetic energy burst."""
    t_ramp = mag / 142e3
    t = np.linspace(0, 0.06, 61)
    f_imp = np.minimum(t / t_ramp, 1.0)
    inc = np.array([np.cos(np.radians(theta)) / np.sqrt(2), np.cos(np.radians(theta)) / np.sqrt(2),
                    np.sin(np.radians(theta))]) * mag
    imposed = f_imp[:, None] * inc[None, :]
    lag = (0.3 * np.sin(np.pi * np.clip((t - 0.01) / 0.03, 0, 1)))[:, None] if unstable else 0.0
    ds = imposed * (1 - lag)
    de = (ds / 80e6) + ((np.array([-0.5, -0.5, 1.0]) * 1e-2 * np.clip((t - 0.012) / 0.03, 0, 1)[:, None])
                        if unstable else 0.0)
    w2 = np.sum(ds * de, axis=1)
    norm = np.linalg.norm(ds, axis=1) * np.linalg.norm(de, axis=1)
    w2n = np.where(norm > 0, w2 / np.where(norm > 0, norm, 1), 0.0)
    ke = 1e-7 * (1 + (1e3 * np.exp(-((t - 0.03) / 0.01) ** 2) if unstable else 0.0 * t))
    n_st = 4 * len(stages)
    cols = {"time": np.concatenate([t0 - 0.01 * n_st + 0.01 * np.arange(n_st), t0 + t]),
            "probe_time": np.concatenate([-np.ones(n_st), t]),
            "stiffness_scale": np.concatenate([np.repeat(stages, 4), np.full(len(t), stages[-1] if stages else 1.0)])}
    pad = lambda v: np.concatenate([np.zeros(n_st), v])
    cols["step"] = np.arange(len(cols["time"])) * 100.0
    for k, comp in enumerate(("xx", "yy", "zz")):
        cols["imposed_dsigma_" + comp], cols["dsigma_" + comp] = pad(imposed[:, k]), pad(ds[:, k])
        cols["dstrain_" + comp] = pad(de[:, k])
    cols["w2_ext"], cols["w2n_ext"] = pad(w2), pad(w2n)
    cols["kinetic_energy"] = np.concatenate([1e-7 * (1 + 50 * (np.arange(n_st) % 4 == 0) * (np.repeat(stages, 4) > 1.02)),
                                             ke]) if n_st else ke
    cols["funb"], cols["coordination"] = np.full(len(cols["time"]), 1e-3), np.full(len(cols["time"]), 4.0)
    with h5py.File(path, "r+") as f:
        n = len(f["particles/radius"])
        if box:
            cols["box_particles"] = np.full(len(cols["time"]), 40.0)
            cols["box_kinetic_energy"] = cols["kinetic_energy"] * 40 / n * np.where(cols["probe_time"] < 0.02, 5.0, 1.0)
        f.attrs["rate"] = 142e3
        if "history" in f:
            del f["history"]
        for k, v in cols.items():
            f["history/" + k] = v


def micro_chains(path, times, fraction=0.27):
    """A chains series over the states of a micro-analysed probe (lifespan, bending, coordination, the
    chained populations of Fig. 4.14 and the contacts of Fig. 4.18, whole sample and control box)."""
    k = len(times)
    with h5py.File(path, "w") as f:
        f["series/time"] = np.asarray(times)
        after = np.linspace(0, 1, k)
        f["series/n_chained"] = np.round(60 - 4 * after)
        f["series/n_born"], f["series/n_died"] = np.round(30 * after), np.round(34 * after)
        f["series/n_cc"], f["series/n_nc"], f["series/n_nn"] = 50 - 5 * after, 200 - 40 * after, 400 + 20 * after
        f["series/box_n_cc"], f["series/box_n_nc"], f["series/box_n_nn"] = np.full(k, 5.0), 20 - 8 * after, 30 + after
        f["series/lifespan_pdf"] = np.vstack([np.full(10, np.nan)] + [np.linspace(0.2, 1.8, 10)[::(-1) ** i]
                                                                    for i in range(1, k)])
        f["series/life_expectancy_pdf"] = np.vstack([np.linspace(1.8, 0.2, 10)] * k)
        f["series/mean_bending_rate"] = np.concatenate([[0.0], rng.uniform(0.1, 1.0, k - 1)])
        f["series/box_mean_bending_rate"] = np.concatenate([[0.0], rng.uniform(0.5, 2.0, k - 1)])
        f["series/mean_coordination_chained"] = np.linspace(5.5, 4.8, k)
        f.attrs["chained_fraction"] = fraction


def loose_series(flow, path, states=12):
    """The chains series of a loose-sample flow over its states saved densely
    inside a burst (seep --burst-every): a burst of the flow's kinetic energy
    halfway, with chains dying, groups disappearing and grains detaching after
    it (Fig. 5.9, 5.12, 5.14-5.16)."""
    with h5py.File(flow, "r+") as f:
        t = f["history/time"][()]
        n = len(f["particles/radius"])
        ke = np.full(len(t), 1e-10) * n
        ke[len(t) // 2:len(t) // 2 + 5] = 1e-7 * n  # one burst
        f["history/kinetic_energy"][...] = ke
        f.attrs["burst_energy"], f.attrs["burst_every"], f.attrs["burst_tail"] = 1e-8, 1e-3, 1e-2
    time = np.linspace(t[0], t[-1], states)
    after = (np.arange(states) >= states // 2).astype(float)
    with h5py.File(path, "r+") as f:
        g = f.require_group("series")
        for k in ("n_born", "n_died"):
            del g[k]
        g["time"] = time
        g["n_chained"] = np.full(states, 60)
        g["n_born"], g["n_died"] = np.cumsum(after) * 4, np.cumsum(after) * 3
        g["sliding_fraction_0_9"] = 0.08 - 0.02 * after
        g["n_cc"], g["n_nc"], g["n_nn"] = 60 + 5 * after, 160 - 30 * after, 450 + 10 * after
        g["disappeared"] = (np.diff(np.append(0, after)) * 12).astype(np.int64)
        frac = np.zeros((states, 3))
        frac[: states // 2] = (0.2, 0.5, 0.3)
        g["future_cause_fraction"] = frac
        det = np.full(n, np.nan)
        det[rng.choice(n, 5, replace=False)] = time[states // 2 + 1]
        g["detachment_time"] = det


def loose_boxes(chains_path, d, second):
    """The control volumes of a loose-sample flow (pipelines/burst_box.py
    --flow: loose/box_<d>_<k>.txt) and their chains --box series
    (loose/box_<d>_<k>.h5, the flow's chains series with /series/box_*);
    without `second`, the flow has no second outburst (Fig. 5.15)."""
    loose = os.path.dirname(chains_path)
    for k in (1, 2):
        txt = os.path.join(loose, f"box_{d}_{k}.txt")
        if k == 2 and not second:
            open(txt, "w").write("none: the flow has 1 outburst (rises of the mean kinetic energy per particle above "
                                 "1e-08 J more than 0.01 s after the last sample above)\n")
            continue
        lo = np.array([0.01, 0.0, 0.02]) + 0.005 * k
        open(txt, "w").write(",".join(f"{v:.9g}" for a in range(3) for v in (lo[a], lo[a] + 0.006)) + "\n"
                             f"# outburst {k}: onset after t = {0.2 * k:g} s, initiation in "
                             f"loose/states/flow_{d}_t{0.2 * k:g}.h5 (t = {0.2 * k + 0.001:g} s)\n")
        h5 = cp(chains_path, os.path.join(loose, f"box_{d}_{k}.h5"))
        with h5py.File(h5, "r+") as f:
            g = f["series"]
            after = (np.arange(len(g["time"])) >= len(g["time"]) // 2).astype(np.int64)
            # counts of their own (not a fraction of the sample's): the figure must read these
            g["box_n_cc"] = 3 * k + after
            g["box_n_nc"] = 20 + 7 * k - 6 * after
            g["box_n_nn"] = 11 * k + 2 * after
            g["box_chained_fraction"] = np.full(len(after), 0.2)
            g["box_mean_kinetic_energy"] = 1e-9 * (1 + 50 * after)


def main():
    st = {e: os.path.join(src, "stable", f"eta{e}.h5") for e in ("0.2", "0.3")}
    # ---- chapter 4 (the tiny scale's two states)
    d4 = os.path.join(root, "chapter4", "synth")
    for f in ("sample.h5", "triaxial.h5", "stable/eta0.2.h5", "stable/eta0.3.h5"):
        cp(os.path.join(src, f), os.path.join(d4, f))
    stability_map(os.path.join(d4, "stabmap", "loose", "map.h5"), "loose", [0.2, 0.25, 0.3], [0, 0, 1])
    stability_map(os.path.join(d4, "stabmap", "dense", "map.h5"), "dense", [0.2, 0.3, 0.35], [0, 1, 1])
    os.makedirs(os.path.join(d4, ".params"), exist_ok=True)
    open(os.path.join(d4, ".params", "CH4_SWEEP_ETA.param"), "w").write("0.3\n")
    for e, s in st.items():
        chains(s, os.path.join(d4, "chains", f"eta{e}.h5"))
        for t in THETAS:
            probe(s, os.path.join(d4, "probe", f"eta{e}", f"theta{t:g}.h5"), t, 5e3)
        envelope(os.path.join(d4, "envelope", f"eta{e}.h5"), float(e), elastic=(e == "0.3"))
        for kind in ("norattlers", "addrattlers"):
            envelope(os.path.join(d4, "envelope", f"{kind}_eta{e}.h5"), float(e) + (0.1 if kind == "norattlers" else -0.2))
    # the fitted model at eta = 0.3 and its refits (Fig. 4.21-4.26, 4.34-4.35, Table 4.2); 0.3 is the
    # dynamic regime here (Fig. 4.3 right)
    model(os.path.join(d4, "model", "eta0.3.h5"), 0.3)
    ref = dict(phi_deg=110.0, dphi_deg=30.0, eps_p=1e-3)
    model(os.path.join(d4, "model", "norattlers_eta0.3.h5"), 0.3, ref, phi=100.0, dphi=40.0, eps_p=5e-3)
    model(os.path.join(d4, "model", "addrattlers_eta0.3.h5"), 0.3, ref, phi=113.0, dphi=27.0, eps_p=2e-4)
    open(os.path.join(d4, ".params", "CH4_DYNAMIC_ETAS.param"), "w").write("0.3\n")
    for m in ("1e3", "10e3"):
        for t in THETAS:
            probe(st["0.3"], os.path.join(d4, "probe", f"sweep_m{m}", f"theta{t:g}.h5"), t, float(m))
        envelope(os.path.join(d4, "envelope", f"sweep_m{m}.h5"), 0.3)
    # transients, probe sizes, stiffness and micro-analysis at the sweep state (Fig. 4.4-4.6, 4.9-4.11,
    # 4.13, 4.15, 4.17, 4.19); 10 % of the contacts near sliding before the probes
    with h5py.File(os.path.join(d4, "stable", "eta0.3.h5"), "r+") as f:
        ip = f["contacts/sliding_index"]
        ip[...] = np.where(np.arange(len(ip)) % 10 == 0, 0.95, np.minimum(ip[()], 0.85))
    open(os.path.join(d4, ".params", "CH4_TRANSIENT_THETAS.param"), "w").write("30.5 210.5\n")
    for t in THETAS + [30.5, 210.5]:
        p = os.path.join(d4, "probe", "eta0.3", f"theta{t:g}.h5")
        if not os.path.exists(p):
            probe(st["0.3"], p, t, 5e3)
        probe_history(p, t, 5e3, unstable=(180 <= t <= 270))
    # the fraction near sliding: along 210.5 deg it falls between 1 and 5 kPa
    near = lambda t, m: (0.9 if t < 180 else 1.1) if m < 2e3 else (0.7 if t < 180 else 0.3)
    for m in ("1e3", "5e3", "10e3"):
        for t in (30.5, 210.5):
            p = os.path.join(d4, "probe", "eta0.3" if m == "5e3" else f"sweep_m{m}", f"theta{t:g}.h5")
            if m != "5e3":
                probe(st["0.3"], p, t, float(m))
            with h5py.File(p, "r+") as f:
                ip = f["contacts/sliding_index"]
                ip[...] = np.where(np.arange(len(ip)) % 100 < 10 * near(t, float(m)), 0.95, 0.5)
    for r in (0.95, 1.05):
        ramp = cp(st["0.3"], os.path.join(d4, "stiffness", f"r{r:g}_ramp.h5"))
        stages = list(np.linspace(1, r, 6)[1:])
        for m, p in ((5e3, os.path.join(d4, "stiffness", f"r{r:g}.h5")),
                     (1e3, os.path.join(d4, "stiffness", f"r{r:g}", "m1e3.h5"))):
            probe(ramp, p, 210.5, m)
            probe_history(p, 210.5, m, unstable=True, stages=stages if m == 5e3 else ())
            with h5py.File(p, "r+") as f:
                ip = f["contacts/sliding_index"]
                ip[...] = np.where(np.arange(len(ip)) % 100 < 10 * (0.4 if m > 2e3 or r < 1 else 1.0), 0.95, 0.5)
    for m in ("1e3", "5e3"):
        p = cp(os.path.join(src, "stable", "eta0.3.h5"), os.path.join(d4, "micro", f"m{m}", "probe.h5"))
        probe_history(p, 210.5, float(m), unstable=True, box=True)
        micro_chains(os.path.join(d4, "micro", f"m{m}", "chains.h5"), 1.0 + np.linspace(0, 0.06, 7))
    cp(os.path.join(src, "stable", "eta0.3.h5"), os.path.join(d4, "micro", "probe.h5"))
    chains(st["0.3"], os.path.join(d4, "micro", "chains.h5"), series=4)

    # ---- chapter 3: two "samples" from the tiny states
    d3 = os.path.join(root, "chapter3", "synth")
    # Fig. 3.4: the thresholds' sensitivity, with the thesis's trends
    for flag, values in (("stress-ratio", (0.5, 1, 2)), ("theta-max", (30, 45, 60)), ("min-length", (2, 3, 4))):
        for k, v in enumerate(values):
            trend = {"stress-ratio": 0.3 - 0.05 * k, "theta-max": 0.2 + 0.05 * k, "min-length": 0.35 - 0.05 * k}[flag]
            chains(st["0.2"], os.path.join(d3, "sensitivity", f"{flag}_{v:g}.h5"), fraction=trend)
    for e in ("0.8", "0.7"):
        cp(os.path.join(src, "sample.h5"), os.path.join(d3, f"sample_e{e}.h5"))
        cp(os.path.join(src, "triaxial.h5"), os.path.join(d3, f"triaxial_e{e}.h5"))
        for s, stf in (("0", st["0.2"]), ("0.05", st["0.3"])):
            key = f"e{e}_strain{s}"
            cp(stf, os.path.join(d3, "states", key + ".h5"))
            chains(stf, os.path.join(d3, "chains", key + ".h5"))
            with h5py.File(stf, "r") as f:
                rm = float(np.mean(f["particles/radius"][()]))
            for ph in ("chained", "free", "all"):
                p = os.path.join(d3, "autocorr", f"{key}_{ph}.h5")
                os.makedirs(os.path.dirname(p), exist_ok=True)
                with h5py.File(p, "w") as f:
                    h = np.linspace(0, 10 * rm, 30)
                    for ax, L in zip("xyz", (3, 3, 4)):
                        f[f"axis_{ax}/h"] = h
                        f[f"axis_{ax}/c_normalized"] = np.exp(-h / (L * rm)) + rng.normal(0, 0.01, h.size)
                        f[f"axis_{ax}/c_fit"] = np.exp(-h / (L * rm))
                        f[f"axis_{ax}"].attrs["initial_slope"] = -0.3 * 0.7 / (0.8 * L * rm)
                        f.attrs[f"L_{ax}"] = L * rm / 2.93
                        f.attrs[f"Lp_{ax}"] = L * rm
                    f.attrs["volume_fraction"] = 0.3
                    # walls at 0 and 20 r_mean, layering near them (Fig. 3.9)
                    x = np.linspace(0, 20 * rm, 200)
                    f["porosity_2d/x"] = x
                    f["porosity_2d/phi_x"] = 0.4 + 0.6 * np.exp(-np.minimum(x, 20 * rm - x) / rm) * np.abs(np.cos(np.pi * x / (2 * rm)))
                    f.attrs["core"], f.attrs["core_box"] = 0.8, np.array([2, 18, 2, 18, 2, 18]) * rm
            p = os.path.join(d3, "porenet", key + ".h5")
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with h5py.File(p, "w") as f:
                f["pores/radius"] = rng.gamma(4, 0.1 * rm, 500)
                f["pores/center"] = rng.uniform(size=(500, 3))
                f["pores/vertices"] = rng.integers(0, 100, size=(500, 4))
                f["constrictions/radius"] = rng.gamma(5, 0.05 * rm, 900)
                f["constrictions/pair"] = rng.integers(0, 500, size=(900, 2))
                f["pdf/bin_edges"] = np.linspace(0, 2, 21)
                f["pdf/grain"], f["pdf/non_chained_grain"] = rng.uniform(0, 1, 20), rng.uniform(0, 1, 20)
            p = os.path.join(d3, "transport", key + ".h5")
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with h5py.File(p, "w") as f:
                r = np.linspace(0.05, 0.5, 6) * rm
                f["mean/radius"], f["mean/d_true"] = r, 40 * rm * np.exp(-r / (0.1 * rm))
                f["mean/d_short"], f["mean/tortuosity"] = 30 * rm * np.exp(-r / (0.1 * rm)), 1.2 + r / rm
        # Fig. 3.8: the lifespans of the chains series over the sample's states, growing with the radius
        with h5py.File(st["0.2"], "r") as f:
            r = f["particles/radius"][()]
        p = os.path.join(d3, "chains", f"series_e{e}.h5")
        with h5py.File(p, "w") as f:
            f["series/strain"] = np.array([[0, 0, 0], [0.002, 0.002, -0.05]])
            f["series/radius_edges"] = np.linspace(r.min(), r.max(), 11)
            f["series/mean_lifespan_strain"] = np.linspace(0.005, 0.04, 10)
    for i in ("1", "2"):
        p = os.path.join(d3, "seep", f"oneway_I{i}.h5")
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with h5py.File(p, "w") as f:
            c = rng.uniform(size=(800, 3)) * 0.05
            f["flow/pore_center"], f["flow/pore_pressure"] = c, float(i) * 1000 * 9.81 * 0.05 * (1 - c[:, 0] / 0.05)
            f.attrs["permeability"], f.attrs["flux_in"], f.attrs["flux_out"] = 1e-9, 1e-6, 1e-6
            if i == "1":  # seep's slab profile (the other file has only the pore values)
                x = np.linspace(0.0025, 0.0475, 10)
                f["flow/profile/position"], f["flow/profile/linear"] = x, 490.5 * (1 - x / 0.05)
                f["flow/profile/mean"], f["flow/profile/stddev"] = 490.5 * (1 - x / 0.05) + 5, np.full(10, 3.0)
                f.attrs["upstream_pressure"] = 490.5
        p = cp(os.path.join(src, "stable", "eta0.2.h5"), os.path.join(d3, "seep", f"coupled_I{i}.h5"))
        with h5py.File(p, "r+") as f:
            n = len(f["history/time"])
            f["history/transportable"] = np.linspace(50, 10, n)
            f["history/clogged"] = np.linspace(5, 20, n)
            m = len(f["particles/radius"])
            f["tracking/radius"], f["tracking/d_short"] = f["particles/radius"][()], rng.uniform(0, 0.01, m)
            f["tracking/d_true"] = 1.3 * f["tracking/d_short"][()]
        t = cp(os.path.join(d3, "transport", "e0.7_strain0.h5"), os.path.join(d3, "transport", f"pfv_I{i}.h5"))
    # transport on the PFV map of every state (Fig. 3.17), longer paths than
    # on the linear map; the dense isotropic one with 60 drawn paths (Fig.
    # 3.16): walks along +x from start pores in the box, r = 0
    for e in ("0.8", "0.7"):
        for s in ("0", "0.05"):
            key = f"e{e}_strain{s}"
            p = cp(os.path.join(d3, "transport", key + ".h5"), os.path.join(d3, "transport", f"pfv_{key}.h5"))
            with h5py.File(p, "r+") as f:
                f["mean/d_true"][...] = 1.2 * f["mean/d_true"][()]
                r = f["mean/radius"][()]
                f["mean/percolation"] = (r < 0.2 * r.max()).astype(float)
                if key != "e0.7_strain0":
                    continue
                rm = float(r[1] / 0.14)
                box = 10 * rm
                starts = rng.uniform(0, box, size=(60, 3))
                off, pos = [0], []
                for x0 in starts:
                    x = [x0]
                    while x[-1][0] < box:
                        x.append(x[-1] + np.array([rm, 0, 0]) + rng.normal(0, 0.3 * rm, 3) * [0, 1, 1])
                    pos += x
                    off.append(len(pos))
                g = f.create_group("path_lines")
                g.attrs["radius"], g.attrs["radius_index"] = 0.0, 0
                g["start"], g["offset"], g["position"] = np.arange(60), np.array(off), np.array(pos)
                P = 60
                f["paths/d_true"] = np.tile(np.linspace(5, 10, P) * rm, (len(r), 1))
                f["paths/percolated"] = np.ones((len(r), P), dtype=np.int32)

    # ---- chapter 5
    d5 = os.path.join(root, "chapter5", "synth")
    for dr in ("z", "x"):
        p = cp(os.path.join(src, "triaxial.h5"), os.path.join(d5, "loose", f"flow_{dr}.h5"))
        with h5py.File(p, "r+") as f:
            f["history/core_pore_pressure"] = np.linspace(500, 250, len(f["history/time"]))
            # seep's histogram of the fluid force components: Gaussians, the
            # mean along the flow axis (Fig. 5.5)
            edges = np.linspace(-2e-3, 4e-3, 41)
            mid = 0.5 * (edges[1:] + edges[:-1])
            mean = np.array([1e-3 if dr == "x" else 0.0, 0.0, 1e-3 if dr == "z" else 0.0])
            dens = np.exp(-0.5 * ((mid[:, None] - mean[None, :]) / 5e-4) ** 2) / (5e-4 * np.sqrt(2 * np.pi))
            f["flow/force_statistics/edges"], f["flow/force_statistics/density"] = edges, dens
            f["flow/force_statistics/mean"], f["flow/force_statistics/stddev"] = mean, np.full(3, 5e-4)
            # seep's slab profiles at the saves (Fig. 5.11): a bump above the
            # linear profile that grows with time
            xi = (np.arange(10) + 0.5) / 10
            p0 = 150.0
            f.attrs["upstream_pressure"] = p0
            f["flow/profile/linear"] = p0 * (1 - xi)
            f["flow/profile/position"] = 0.05 * xi
            f["flow/profile/mean"], f["flow/profile/stddev"] = p0 * (1 - xi), np.full(10, 2.0)
            t = np.array([0.25, 0.5])
            f["flow/profile_series/time"] = t
            f["flow/profile_series/position"] = np.tile(0.05 * xi, (2, 1))
            f["flow/profile_series/mean"] = p0 * (1 - xi)[None, :] + 20 * t[:, None] * np.sin(np.pi * xi)[None, :]
            f["flow/profile_series/stddev"] = np.full((2, 10), 3.0)
        chains(st["0.3"], os.path.join(d5, "loose", f"chains_{dr}.h5"), series=3)
        loose_series(p, os.path.join(d5, "loose", f"chains_{dr}.h5"))
        loose_boxes(os.path.join(d5, "loose", f"chains_{dr}.h5"), dr, second=dr == "x")
    g = os.path.join(d5, "graded")
    cp(os.path.join(src, "sample.h5"), os.path.join(g, "sample.h5"))
    cp(os.path.join(src, "triaxial.h5"), os.path.join(g, "triaxial.h5"))
    for e in ("0", "0.3"):
        cp(st["0.3"], os.path.join(g, "stable", f"eta{e}.h5"))
        envelope(os.path.join(d5, "envelope", f"eta{e}.h5"), float(e))
    key = "eta0.3_I1_z"
    p = cp(os.path.join(src, "triaxial.h5"), os.path.join(g, "flow", key + ".h5"))
    with h5py.File(p, "r+") as f:
        f["history/eroded_mass"] = np.linspace(0, 2e-6, len(f["history/time"]))
        m = len(f["particles/radius"])
        f["tracking/radius"], f["tracking/d_short"] = f["particles/radius"][()], rng.uniform(0, 0.01, m)
        # every tenth particle extracted (Fig. 5.22), p0 of the run (Table 5.1)
        f["tracking/extracted"] = (np.arange(m) % 10 == 0).astype(np.int32)
        f.attrs["upstream_pressure"] = 1000 * 9.81 * 0.05
    # Fig. 5.22: the run above is the travel-distance study's (eta, I), with the
    # transport model on the three networks along its direction
    os.makedirs(os.path.join(d5, ".params"), exist_ok=True)
    for k, v in (("CH5_TRAVEL_ETA", "0.3"), ("CH5_TRAVEL_GRADIENT", "1")):
        open(os.path.join(d5, ".params", k + ".param"), "w").write(v + "\n")
    for name, scale in (("pfv_z", 1.5), ("linear_z_all", 1.0), ("linear_z_nonfree", 3.0)):
        p = os.path.join(d5, "travel", name + ".h5")
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with h5py.File(p, "w") as f:
            rm = 4.5e-3
            r = np.linspace(0, 0.95, 20) * rm
            f.attrs["r_mean"] = rm
            f["mean/radius"], f["mean/d_short"] = r, scale * rm * np.exp(-r / (0.2 * rm))
            f["mean/d_true"] = 1.2 * f["mean/d_short"][()]
    # transport --sweep on the two networks of the flow state (Fig. 5.25)
    # max/min of the bounds: 1.05 / 0.95 and 1.1 / 0.9 (the report's headline anisotropy)
    for net, scale, amp in (("all", 0.6, 0.05), ("nonfree", 1.1, 0.1)):
        p = os.path.join(d5, "sweep", f"eta0.3_{net}.h5")
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with h5py.File(p, "w") as f:
            rm = 4.5e-3
            th = np.arange(8) * 45.0
            f.attrs["r_mean"] = rm
            f["mean/radius_over_rmean"], f["mean/radius"] = np.array([0.48]), np.array([0.48 * rm])
            f["sweep/theta"] = th
            f["sweep/d_short"] = (scale * rm * (1 + amp * np.cos(np.radians(2 * th))))[:, None]
            f["sweep/d_true"] = 1.1 * f["sweep/d_short"][()]
    cp(st["0.3"], os.path.join(g, "after", key + ".h5"))
    envelope(os.path.join(d5, "envelope", f"after_{key}.h5"), 0.5)
    stability_map(os.path.join(d5, "stabmap", "graded", "map.h5"), "graded", [0, 0.25, 0.3], [0, 0, 1])
    stability_map(os.path.join(d5, "stabmap", f"after_{key}", "map.h5"), f"after_{key}", [0.3], [1])

    # ---- outlook (sec. 6.2.1): the state before, one during and the end of a
    # flow that took the smallest tenth of the particles, then the envelope
    do = os.path.join(root, "outlook", "synth")
    cp(st["0.3"], os.path.join(do, "stable.h5"))
    with h5py.File(os.path.join(do, "stable.h5"), "r") as f:
        t0 = float(f.attrs["time"])  # the flow starts from the stable state: seep's /run@seep_start_time
    for name, kept, dt in (("states/flow_t0.001.h5", 0.95, 0.001), ("flow.h5", 0.9, 0.002)):
        p = cp(st["0.3"], os.path.join(do, name))
        with h5py.File(p, "r+") as f:
            r = np.sort(f["particles/radius"][()])
            del f["particles/radius"]
            f["particles/radius"] = r[len(r) - int(kept * len(r)):]
            f.attrs["time"] = t0 + dt
            f.require_group("run").attrs["seep_start_time"] = t0
            if name == "flow.h5":
                f["history/eroded_mass"] = np.linspace(0, 2e-6, len(f["history/time"]))
    cp(st["0.3"], os.path.join(do, "after.h5"))
    envelope(os.path.join(do, "envelope", "after.h5"), 0.3)



# The ParaView pictures (pipelines/report/render.py) and the files their
# figure functions look for; a picture is a PNG that is not one colour.
PICTURES = {3: ("fig3_1", "fig3_5", "fig3_13", "fig3_16", "fig3_19"), 4: ("fig4_12", "fig4_30", "fig4_32"),
            5: ("fig5_4", "fig5_8", "fig5_13", "fig5_17", "fig5_23")}


def picture(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    os.makedirs(os.path.dirname(path), exist_ok=True)
    y, x = np.mgrid[0:60, 0:80]
    mpimg.imsave(path, np.sin(x / 7.0) * np.cos(y / 5.0), cmap="viridis")


def pictures():
    st = {e: os.path.join(src, "stable", f"eta{e}.h5") for e in ("0.2", "0.3")}
    d3, d4, d5 = (os.path.join(root, f"chapter{k}", "synth") for k in (3, 4, 5))
    chains(st["0.2"], os.path.join(d3, "chains", "coupled_I1.h5"))
    # erode's outputs at eta = 0.3, the rattlers (Z_c = 0) of the chains file the removed ones
    with h5py.File(os.path.join(d4, "chains", "eta0.3.h5"), "r+") as f:
        z = rng.integers(1, 9, size=int(f.attrs["particle_count"]))
        z[:5] = 0
        f["particles/coordination"] = z
    for kind, key, v in (("norattlers", "removed", 5), ("addrattlers", "added", 40)):
        p = cp(st["0.3"], os.path.join(d4, kind, "eta0.3.h5"))
        with h5py.File(p, "r+") as f:
            f.attrs["removed"], f.attrs["added"] = (v, 0) if key == "removed" else (0, v)
    for net in ("all", "nonfree"):
        p = os.path.join(d5, "porenet", f"eta0.3_{net}.h5")
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with h5py.File(p, "w") as f:
            f["constrictions/radius"] = rng.gamma(5, 1e-4, 90)
    for ch, names in PICTURES.items():
        for n in names:
            picture(os.path.join(root, f"chapter{ch}", "synth", "pictures", n + ".png"))
    picture(os.path.join(root, "outlook", "synth", "pictures", "fig6_1.png"))


# porenet's /grading (data-schema/README.md, "The /grading group"): the
# criteria (Kezdi D15c/d85f, Kenney-Lau min H/F, Li-Fannin min index) of every
# state the reports tabulate, known values with mixed verdicts; chapter 4's
# addrattlers network has none (a porenet before the group): `not computed`.
# The values by file, relative to OUT_ROOT (tests/pipelines/check_grading.py
# reads them back from the reports).
GRADINGS = {
    "chapter3/synth/porenet/e0.8_strain0.h5": (2.5, 1.4, 1.2),
    "chapter3/synth/porenet/e0.8_strain0.05.h5": (9.9, 9.9, 9.9),  # not the first state: not shown
    "chapter3/synth/porenet/e0.7_strain0.h5": (5.1, 0.6, 0.8),
    "chapter3/synth/porenet/e0.7_strain0.05.h5": (9.9, 9.9, 9.9),
    "chapter4/synth/grading/sample.h5": (3.0, 1.1, 1.05),
    "chapter4/synth/grading/norattlers/eta0.3.h5": (3.2, 0.9, 0.95),
    "chapter4/synth/grading/addrattlers/eta0.3.h5": None,
    "chapter5/synth/porenet/eta0.3_all.h5": (1.8, 2.0, 1.6),
    "chapter5/synth/grading/graded/flow/eta0.3_I1_z.h5": (4.5, 0.7, 0.5),
    "outlook/synth/grading/stable.h5": (6.0, 0.3, 0.2),
    "outlook/synth/grading/states/flow_t0.001.h5": (5.5, 0.4, 0.3),
    "outlook/synth/grading/flow.h5": (3.5, 1.2, 1.1),
}


def grading(path, values):
    """A porenet output's /grading with the three criteria's values (None: a file without the group)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with h5py.File(path, "a") as f:
        f.attrs["schema"] = "granular-lab/porenet"
        if values is None:
            return
        kz, kl, lf = values
        g = f.require_group("grading")
        g["diameter"], g["passing"] = np.array([1e-3, 2e-3, 4e-3]), np.array([0.1, 0.4, 1.0])
        word = lambda unstable: "unstable" if unstable else "stable"
        a = dict(d10=1e-3, d60=3e-3, cu=3.0, kezdi_ratio=kz, kezdi_threshold=4.0, kezdi_verdict=word(kz > 4),
                 kenney_lau_min_h_over_f=kl, kenney_lau_threshold=1.0, kenney_lau_widely_graded=0,
                 kenney_lau_f_max=0.3, kenney_lau_verdict=word(kl < 1), li_fannin_min_index=lf,
                 li_fannin_threshold=1.0, li_fannin_f_cap=0.15, li_fannin_verdict=word(lf < 1),
                 verdict=word(kz > 4 or kl < 1 or lf < 1))
        for k, v in a.items():
            g.attrs[k] = v


def gradings():
    # chapter 5.1's loose sample is chapter 4's at the scale's CH5_LOOSE_ETA
    open(os.path.join(root, "chapter5", "synth", ".params", "CH5_LOOSE_ETA.param"), "w").write("0.3\n")
    for rel, values in GRADINGS.items():
        grading(os.path.join(root, rel), values)


main()
pictures()
gradings()
