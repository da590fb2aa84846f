"""Thesis chapter 4 (directional analyses, second-order work, micro-analysis,
elasto-plastic fit, rattlers) from the files of pipelines/chapter4.mk."""
import math
import os
from functools import cached_property

import h5py
import numpy as np

from common import (cone_text, envelope_rows, eta_of, find, fmt, last, polar_envelopes, psd_axes, strain_stress,
                    triaxial_axes, w2_zero)
from h5util import attr, cones_of, dataset, envelope, files, history, number, run_attr, sorted_by
from ledger import Context, Registry, reference
from thesis import VALUES


class Chapter4(Context):
    @cached_property
    def stable(self):
        return sorted_by(files(self.dir, "stable/eta*.h5"), "eta{}.h5")

    @cached_property
    def envs(self):
        """(eta, w2env file) of every state."""
        return [(number("eta{}.h5", p), p) for p in sorted_by(files(self.dir, "envelope/eta*.h5"), "eta{}.h5")]

    @cached_property
    def sweep(self):
        """(magnitude, w2env file) of the probe-size sweep."""
        return [(number("sweep_m{}.h5", p), p) for p in sorted_by(files(self.dir, "envelope/sweep_m*.h5"), "sweep_m{}.h5")]

    @cached_property
    def sweep_eta(self):
        p = self.path(".params", "CH4_SWEEP_ETA.param")
        return open(p).read().strip() if os.path.exists(p) else VALUES["micro_eta"]

    def need_envs(self):
        return self.need([p for _, p in self.envs], "envelope/eta*.h5 (probe, w2env)")


reg = Registry(4, Chapter4)


@reg.figure("Fig. 4.1")
def fig4_1(c, fig):
    """mass-passing particle size distribution of the loose sample

    Fraction of the solid mass in spheres of radius up to r against r / r_mean (radii uniform by number,
    r_max = {ch4_size_ratio} r_min in the thesis)."""
    sample = c.path("sample.h5")
    c.need([sample] if os.path.exists(sample) else [], "sample.h5 (gen-sample)")
    psd_axes(fig, [("loose sample", sample)])


@reg.figure("Fig. 4.2", size=(9, 3.6))
def fig4_2(c, fig):
    """drained triaxial test of the loose sample

    Stress ratio (left) and volumetric strain (right) against axial strain, sigma_0 = {confinement} (thesis:
    {ch4_particles} spheres, r_max = {ch4_size_ratio} r_min, e about {ch4_void_ratio}, {ch4_strain_rate} to
    {ch4_axial_strain}); diamonds: the stabilized states of the stability analysis."""
    tri = c.path("triaxial.h5")
    c.need([tri] if os.path.exists(tri) else [], "triaxial.h5 (gen-sample, triaxial)")
    triaxial_axes(fig, [("loose sample", tri)], c.stable)
    h, _ = history(tri)
    with h5py.File(c.path("sample.h5"), "r") as f:
        e0 = attr(f, "void_ratio")
    c.headline("void ratio of the sample (20 kPa)", fmt(e0, ".3f"), "about {ch4_void_ratio}")
    c.headline("peak stress ratio eta", fmt(float(np.max(h["eta"])), ".3f"))


@reg.table("Fig. 4.2", header=["eta", "eta reached", "void ratio", "F_unb", "delayed eps_v", "rattlers %", "chained %",
                               "I_p > 0.9 %"])
def stabilized_states(c):
    """Stabilized states (thesis: about {rattler_fraction} rattlers in the loose sample)"""
    rows = []
    for p in c.need(c.stable, "stable/eta*.h5 (stabilize)"):
        v = number("eta{}.h5", p)
        hs, a = history(p)
        with h5py.File(p, "r") as f:
            funb, dv = run_attr(f, "funb"), run_attr(f, "delayed_strain_v")
            sig = np.asarray(f.attrs["stress"]).reshape(3, 3)
        rat = last(hs, "rattler_fraction")
        ch = c.path("chains", os.path.basename(p))
        cf = sf = None
        if os.path.exists(ch):
            with h5py.File(ch, "r") as f:
                cf, sf = attr(f, "chained_fraction"), attr(f, "sliding_fraction_0_9")
                rat = attr(f, "rattler_fraction", rat)
        rows.append([f"{v:g}", fmt(eta_of(sig), ".3f"), fmt(a.get("void_ratio"), ".4f"), fmt(funb, ".1e"), fmt(dv, ".2e"),
                     fmt(100 * rat if rat is not None else None, ".1f"), fmt(100 * cf if cf is not None else None, ".1f"),
                     fmt(100 * sf if sf is not None else None, ".1f")])
    return rows


@reg.figure("Fig. 4.3", size=(6.4, 5))
def fig4_3(c, fig):
    """circular second-order work for every state

    Normalized second-order work W2/(|d sigma| |d eps|) of the stress probes of |d sigma| = {probe_magnitude} in
    Rendulic's plane (theta = 0 along sqrt(2) sigma_xx, 90 deg along sigma_zz), one curve per stress ratio; red
    dashed: W2 = 0. Thesis: the first instability cone appears at eta about {first_cone_eta}, near theta =
    {first_cone_range}."""
    c.need_envs()
    polar_envelopes(fig, [(f"eta = {v:g}", p) for v, p in c.envs])


@reg.table("Fig. 4.3", header=["eta", "min W2 normalized", "cone (W2 < 0)", "unstable", "E_h (Pa)", "E_v (Pa)", "nu"])
def directional_analyses(c):
    """Directional analyses"""
    c.need_envs()
    rows, first = envelope_rows(c.envs, lambda v: f"{v:g}")
    c.headline("first eta with a cone", fmt(first[0], "g") if first else "none", "{first_cone_eta}")
    c.headline("cone range at that eta", cone_text(first[1]) if first else "none", "about {first_cone_range}")
    return rows


@reg.figure("Fig. 4.7", size=(6.4, 5))
def fig4_7(c, fig):
    """probe-size sweep at eta = {micro_eta}

    Normalized second-order work for several stress increment magnitudes at one state (thesis: {sweep_magnitudes};
    the cone widens with the magnitude)."""
    c.need([p for _, p in c.sweep], "envelope/sweep_m*.h5 (probe, w2env)")
    curves = [(f"|d sigma| = {m / 1e3:g} kPa", p) for m, p in c.sweep]
    for p in [p for v, p in c.envs if v is not None and p.endswith(f"eta{c.sweep_eta}.h5")]:
        _, a = envelope(p)
        curves.append((f"|d sigma| = {(a.get('magnitude') or 5e3) / 1e3:g} kPa", p))
    polar_envelopes(fig, curves)


def sliding_fraction(path):
    with h5py.File(path, "r") as f:
        ip = dataset(f, "contacts/sliding_index")
    return float(np.mean(ip > 0.9)) if ip is not None and len(ip) else float("nan")


@reg.figure("Fig. 4.8", size=(9, 3.6))
def fig4_8(c, fig):
    """sliding index before and after a stable and an unstable probe

    Probability density of the sliding index I_p (eq. 4.6) of the contacts at eta = {micro_eta} before the probes
    and after the probes nearest to theta = 30.5 deg (stable) and 210.5 deg (unstable: thesis {micro_theta}),
    linear (left) and logarithmic (right) density. Thesis: the unstable probe leaves fewer contacts near sliding."""
    eta = c.sweep_eta
    before = c.path("stable", f"eta{eta}.h5")
    probes = {number("theta{}.h5", p): p for p in files(c.dir, f"probe/eta{eta}/theta*.h5")}
    c.need([before] if os.path.exists(before) and probes else [], f"stable/eta{eta}.h5 and its probes (probe)")
    curves = [("before", before)]
    for target in (30.5, 210.5):
        t = min(probes, key=lambda v: abs(((v - target + 180) % 360) - 180))
        curves.append((f"after theta = {t:g} deg", probes[t]))
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    bins = np.linspace(0, 1, 41)
    for label, p in curves:
        with h5py.File(p, "r") as f:
            ip = dataset(f, "contacts/sliding_index")
        if ip is None or not len(ip):
            continue
        dens, _ = np.histogram(np.clip(ip, 0, 1), bins=bins, density=True)
        mid = 0.5 * (bins[1:] + bins[:-1])
        a1.plot(mid, dens, label=label)
        a2.semilogy(mid, np.maximum(dens, 1e-3), label=label)
        c.headline(f"contacts with I_p > 0.9, {label}", fmt(100 * float(np.mean(ip > 0.9)), ".1f") + " %")
    for ax in (a1, a2):
        ax.set_xlabel("$I_p$"), ax.set_ylabel("pdf"), ax.legend(fontsize=7)
    fig.tight_layout()


def transient_thetas(c):
    p = c.path(".params", "CH4_TRANSIENT_THETAS.param")
    return [float(v) for v in open(p).read().split()] if os.path.exists(p) else [30.5, 210.5]


def probe_at(paths, theta):
    """The file of `paths` (probe/.../theta<t>.h5) whose direction is theta, or None."""
    for p in paths:
        t = number("theta{}.h5", p)
        if t is not None and abs(t - theta) < 1e-6:
            return p
    return None


def probe_history(path):
    """The probe's /history from the start of its ramp (stiffness stages dropped), with t = probe_time."""
    h, a = history(path)
    keep = h["probe_time"] >= 0
    return {k: v[keep] for k, v in h.items()}, a


def remaining(paths, base):
    """(magnitude kPa, N_f(I_p > 0.9) / N_i(I_p > 0.9)) of probe files, by magnitude (Fig. 4.9, 4.11)."""
    pts = []
    for p in paths:
        with h5py.File(p, "r") as f:
            mag = attr(f, "magnitude")
        pts.append((mag / 1e3, sliding_fraction(p) / base))
    return sorted(pts)


def threshold(pts):
    """The interval of consecutive magnitudes over which the remaining fraction drops most: |d sigma*| (4.2.4)."""
    if len(pts) < 2:
        return None
    drops = [(pts[k][1] - pts[k + 1][1], k) for k in range(len(pts) - 1)]
    d, k = max(drops)
    return (pts[k][0], pts[k + 1][0], d) if d > 0 else None


@reg.figure("Fig. 4.4", size=(10, 4))
def fig4_4(c, fig):
    """strain and stress responses of a stable and an unstable probe

    Strain (left) and stress (right) increments against time since the start of the ramp for the probes of
    |d sigma| = {probe_magnitude} at eta = {micro_eta} along the transient directions (thesis {transient_thetas};
    dashed: the first, solid: the second), zz blue, xx red, yy green; inset: the first direction's strains. Thesis:
    the stable direction follows the ramp with strains {stable_strain}, the unstable one loses control and
    develops strains of {unstable_strain}."""
    e = c.sweep_eta
    ps = files(c.dir, f"probe/eta{e}/theta*.h5")
    runs = [(t, probe_at(ps, t)) for t in transient_thetas(c)]
    runs = [(t, p) for t, p in runs if p]
    c.need([p for _, p in runs], f"probe/eta{e}/theta<CH4_TRANSIENT_THETAS>.h5 (probe)")
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    inset = a1.inset_axes([0.12, 0.55, 0.35, 0.35]) if len(runs) > 1 else None
    colors = {"zz": "tab:blue", "xx": "tab:red", "yy": "tab:green"}
    for k, (t, p) in enumerate(runs):
        h, _ = probe_history(p)
        ls = "--" if k == 0 and len(runs) > 1 else "-"
        for comp, col in colors.items():
            a1.plot(h["probe_time"], h["dstrain_" + comp], ls, color=col, label=f"d eps_{comp}, {t:g} deg")
            a2.plot(h["probe_time"], h["dsigma_" + comp] / 1e3, ls, color=col, label=f"d sigma_{comp}, {t:g} deg")
            if k == 0 and inset is not None:
                inset.plot(h["probe_time"], h["dstrain_" + comp], ls, color=col)
        de = np.array([h["dstrain_" + comp][-1] for comp in colors])
        c.headline(f"largest |d eps_ii| at the end, theta = {t:g} deg", fmt(float(np.max(np.abs(de))), ".2e"),
                   "{stable_strain}" if k == 0 else "{unstable_strain}")
        c.headline(f"d eps_v at the end, theta = {t:g} deg", fmt(float(np.sum(de)), ".2e"))
    if inset is not None:
        inset.tick_params(labelsize=6)
    a1.set_xlabel("t (s)"), a1.set_ylabel(r"$d\varepsilon_{ii}$ (contraction > 0)")
    a2.set_xlabel("t (s)"), a2.set_ylabel(r"$d\sigma_{ii}$ (kPa)"), a2.legend(fontsize=6)
    fig.tight_layout()


@reg.figure("Fig. 4.5")
def fig4_5(c, fig):
    """external normalized second-order work of the two probes

    W2_ext / (|d sigma| |d eps|) of the measured increments against time (dashed: the first transient direction,
    solid: the second; red: W2 = 0). Thesis: along 210.5 deg it vanishes at t = {w2_vanishing_time}, goes through
    a minimum and settles at a negative value."""
    e = c.sweep_eta
    ps = files(c.dir, f"probe/eta{e}/theta*.h5")
    runs = [(t, probe_at(ps, t)) for t in transient_thetas(c)]
    runs = [(t, p) for t, p in runs if p]
    c.need([p for _, p in runs], f"probe/eta{e}/theta<CH4_TRANSIENT_THETAS>.h5 (probe)")
    ax = fig.add_subplot(1, 1, 1)
    for k, (t, p) in enumerate(runs):
        h, _ = probe_history(p)
        ok = np.isfinite(h["w2n_ext"]) & (h["probe_time"] > 0)
        ax.plot(h["probe_time"][ok], h["w2n_ext"][ok], "--" if k == 0 and len(runs) > 1 else "-",
                label=f"theta = {t:g} deg")
        neg = np.nonzero(h["w2n_ext"][ok] < 0)[0]
        c.headline(f"W2_ext first < 0, theta = {t:g} deg",
                   f"t = {h['probe_time'][ok][neg[0]]:.4f} s" if len(neg) else "never",
                   "{w2_vanishing_time}" if k else None)
    reference(ax.axhline(0, color="r", lw=1))
    ax.set_xlabel("t (s)"), ax.set_ylabel(r"$W_2^{ext} / (\|d\sigma\| \|d\varepsilon\|)$"), ax.legend(fontsize=7)


@reg.figure("Fig. 4.6", size=(6.4, 5))
def fig4_6(c, fig):
    """transient normalized second-order work of every direction

    W2_ext / (|d sigma| |d eps|) during each probe of |d sigma| = {probe_magnitude} at eta = {micro_eta} (dotted),
    plotted at the direction of the measured stress increment in Rendulic's plane, from the first row with
    |d sigma| above 5 % of the magnitude (triangle) to the end (circle); red: directions where W2_ext vanishes on
    the way; dashed red: W2 = 0."""
    e = c.sweep_eta
    ps = [p for p in files(c.dir, f"probe/eta{e}/theta*.h5")]
    c.need(ps, f"probe/eta{e}/theta*.h5 (probe)")
    ax = fig.add_subplot(1, 1, 1, projection="polar")
    lo, vanished = 0.0, []
    for p in sorted(ps, key=lambda p: number("theta{}.h5", p)):
        h, a = probe_history(p)
        mag = a.get("magnitude") or 5e3
        ds = np.hypot(math.sqrt(2) * h["dsigma_xx"], h["dsigma_zz"])
        ok = (ds > 0.05 * mag) & np.isfinite(h["w2n_ext"])
        if not ok.any():
            continue
        ang = np.arctan2(h["dsigma_zz"][ok], math.sqrt(2) * 0.5 * (h["dsigma_xx"][ok] + h["dsigma_yy"][ok]))
        w = h["w2n_ext"][ok]
        col = "r" if (w < 0).any() else "k"
        if col == "r":
            vanished.append(number("theta{}.h5", p))
        ax.plot(ang, w, ":", color=col, lw=1)
        ax.plot(ang[:1], w[:1], "^", color=col, ms=4)
        ax.plot(ang[-1:], w[-1:], "o", color=col, ms=4)
        lo = min(lo, float(w.min()))
    w2_zero(ax)
    ax.set_rorigin(min(-1.0, lo - 0.2))
    c.headline("directions with a transient W2_ext < 0", ", ".join(f"{t:g}" for t in vanished) + " deg"
               if vanished else "none")


@reg.figure("Fig. 4.9")
def fig4_9(c, fig):
    """contacts close to sliding against the probe magnitude

    Remaining fraction N_f(I_p > 0.9) / N_i(I_p > 0.9) of contacts with sliding index above 0.9 (eq. 4.6) after the
    probes along the transient directions (dashed: the first, solid: the second) at eta = {micro_eta}, against
    |d sigma| (thesis: {sliding_magnitudes} magnitudes). Thesis: smooth decrease along 30.5 deg; along 210.5 deg a
    threshold |d sigma*| = {sliding_threshold}, above which the fraction falls to {sliding_plateau}.{ours}"""
    e = c.sweep_eta
    dirs = [f"probe/eta{e}"] + [f"probe/{os.path.basename(d)}" for d in files(c.dir, "probe/sweep_m*")]
    found = [(t, [p for p in (probe_at(files(c.dir, d + "/theta*.h5"), t) for d in dirs) if p])
             for t in transient_thetas(c)]
    stable = c.path("stable", f"eta{e}.h5")
    c.need([t for t, ps in found if ps and os.path.exists(stable)],
           f"stable/eta{e}.h5 and probe/eta{e}/, probe/sweep_m*/ at CH4_TRANSIENT_THETAS (probe)")
    base = sliding_fraction(stable)
    series = [(t, remaining(ps, base)) for t, ps in found]
    ax = fig.add_subplot(1, 1, 1)
    ours = ""
    for k, (t, pts) in enumerate(series):
        if not pts:
            continue
        ax.semilogx(*zip(*pts), "o--" if k == 0 and len(series) > 1 else "o-", label=f"theta = {t:g} deg")
        if k == len(series) - 1:
            th = threshold(pts)
            c.headline(f"threshold |d sigma*| at theta = {t:g} deg (largest drop of the fraction)",
                       f"{th[0]:g}-{th[1]:g} kPa (drop {th[2]:.2f})" if th else "no drop", "{sliding_threshold}")
            c.headline(f"remaining fraction at the largest magnitude, theta = {t:g} deg", fmt(100 * pts[-1][1], ".0f")
                       + " %", "{sliding_plateau}")
            ours = (f" Ours: the fraction drops most between {th[0]:g} and {th[1]:g} kPa ({len(pts)} magnitudes)."
                    if th else f" Ours: no drop over {len(pts)} magnitudes.")
    reference(ax.axhline(1, color="0.6", lw=0.8))
    ax.set_xlabel(r"$\|d\sigma\|$ (kPa)"), ax.set_ylabel(r"$N_f(I_p > 0.9) / N_i(I_p > 0.9)$"), ax.legend(fontsize=7)
    return {"ours": ours}


def stiffness_runs(c):
    """(r, stiffness/r<r>.h5) of the stiffening and softening experiments, by r."""
    return sorted((number("r{}.h5", p), p) for p in files(c.dir, "stiffness/r*.h5") if not p.endswith("_ramp.h5"))


def stage_jump(scale, ke):
    """(k_n^new / k_n, ratio) of the stiffness stage whose kinetic energy peak is largest against the energy at the
    end of the stage before it, or None with fewer than two stages."""
    edges = np.nonzero(np.diff(scale) != 0)[0] + 1
    bounds = list(zip(edges, list(edges[1:]) + [len(scale)]))
    jumps = [(float(scale[a]), float(np.max(ke[a:b]) / max(ke[a - 1], 1e-300))) for a, b in bounds]
    return max(jumps, key=lambda j: j[1]) if jumps else None


@reg.figure("Fig. 4.10", size=(10, 3.8))
def fig4_10(c, fig):
    """stiffening and softening experiments

    k_n^new / k_n (dashed, right axis) and kinetic energy E_c of the sample (solid) against time while the contact
    stiffness is changed in stages, each followed by a re-stabilization, at eta = {micro_eta}: softening (a),
    stiffening (b). Thesis: the softened sample re-stabilizes after every stage; the stiffened one fails to adapt
    when k_n^new / k_n reaches {stiffening_failure} and collapses in a burst of kinetic energy."""
    runs = stiffness_runs(c)
    c.need([p for _, p in runs], "stiffness/r*.h5 (probe --stiffness-scale)")
    groups = [("(a) softening", [rp for rp in runs if rp[0] < 1]), ("(b) stiffening", [rp for rp in runs if rp[0] > 1])]
    groups = [g for g in groups if g[1]]
    for i, (title, rs) in enumerate(groups):
        ax = fig.add_subplot(1, len(groups), i + 1)
        ax2 = ax.twinx()
        for r, p in rs:
            h, _ = history(p)
            st = h["probe_time"] < 0
            t = h["time"][st] - h["time"][0]
            l, = ax.semilogy(t, np.maximum(h["kinetic_energy"][st], 1e-30), "-", label=f"E_c, r = {r:g}")
            ax2.plot(t, h["stiffness_scale"][st], "--", color=l.get_color())
            jump = stage_jump(h["stiffness_scale"][st], h["kinetic_energy"][st])
            if jump:
                c.headline(f"largest E_c jump of a stage towards r = {r:g} (peak over the previous stage's end)",
                           f"x {jump[1]:.3g} at k_n^new / k_n = {jump[0]:.3f}",
                           "the stiffening fails at {stiffening_failure}" if r > 1 else "no inertial transition")
        ax.set_title(title, fontsize=9), ax.set_xlabel("t (s)"), ax.set_ylabel("$E_c$ (J)")
        ax2.set_ylabel(r"$k_n^{new} / k_n$"), ax.legend(fontsize=7)
    fig.tight_layout()


@reg.figure("Fig. 4.11")
def fig4_11(c, fig):
    """contacts close to sliding for stiffened and softened samples

    Remaining fraction of contacts with I_p > 0.9 against |d sigma| along the unstable direction for the samples
    re-stabilized at r = k_n^new / k_n (r > 1 red, r = 1 black: Fig. 4.9's, r < 1 blue), each relative to its own
    state before the probe. Thesis: the threshold |d sigma*| depends on k_n."""
    runs = stiffness_runs(c)
    e = c.sweep_eta
    c.need([p for _, p in runs if os.path.exists(c.path("stable", f"eta{e}.h5"))],
           f"stable/eta{e}.h5, stiffness/r*.h5, stiffness/r*/m*.h5 (probe --stiffness-scale)")
    ax = fig.add_subplot(1, 1, 1)
    t_unstable = transient_thetas(c)[-1]
    base = sliding_fraction(c.path("stable", f"eta{e}.h5"))
    dirs = [f"probe/eta{e}"] + [f"probe/{os.path.basename(d)}" for d in files(c.dir, "probe/sweep_m*")]
    curves = [(1.0, remaining([p for p in (probe_at(files(c.dir, d + "/theta*.h5"), t_unstable) for d in dirs) if p],
                              base))]
    for r, p in runs:
        ramp = p[:-3] + "_ramp.h5"
        if os.path.exists(ramp):
            curves.append((r, remaining([p] + files(c.dir, f"stiffness/r{r:g}/m*.h5"), sliding_fraction(ramp))))
    for r, pts in sorted(curves):
        if pts:
            ax.semilogx(*zip(*pts), "o-", color="k" if r == 1 else ("tab:red" if r > 1 else "tab:blue"),
                        label=f"r = {r:g}")
            th = threshold(pts)
            c.headline(f"threshold |d sigma*|, r = {r:g}", f"{th[0]:g}-{th[1]:g} kPa" if th else "no drop")
    reference(ax.axhline(1, color="0.6", lw=0.8))
    ax.set_xlabel(r"$\|d\sigma\|$ (kPa)"), ax.set_ylabel(r"$N_f(I_p > 0.9) / N_i(I_p > 0.9)$"), ax.legend(fontsize=7)


def micro_runs(c):
    """(magnitude, micro/m<M>/probe.h5, micro/m<M>/chains.h5 or None) of the micro-analysed probes, by magnitude."""
    out = []
    for p in files(c.dir, "micro/m*/probe.h5"):
        m = float(os.path.basename(os.path.dirname(p))[1:])  # micro/m<M>/
        ch = os.path.join(os.path.dirname(p), "chains.h5")
        out.append((m, p, ch if os.path.exists(ch) else None))
    return sorted(out)


def mean_energies(path):
    """t, mean kinetic energy per particle of the sample and of the control box (J) of a probe history."""
    h, _ = probe_history(path)
    with h5py.File(path, "r") as f:
        n = len(f["particles/radius"])
    box = h["box_kinetic_energy"] / np.maximum(h["box_particles"], 1) if "box_kinetic_energy" in h else None
    return h, h["kinetic_energy"] / n, box


def series_time(ch, probe):
    """Times of a chains series since the start of the probe's ramp (from the probe's history)."""
    h, _ = history(probe)
    start = float(h["time"][0] - h["probe_time"][0])
    with h5py.File(ch, "r") as f:
        return f["series/time"][()] - start, f


MAG_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple")


@reg.figure("Fig. 4.13")
def fig4_13(c, fig):
    """kinetic energy during the micro-analysed probes

    Mean kinetic energy per particle of the whole sample (solid) and of the control volume around the burst's
    initiation (dashed) during the probes along theta = CH4_MICRO_THETA (thesis {micro_theta}) at eta = {micro_eta}
    for the magnitudes CH4_MICRO_MAGNITUDES (thesis {micro_magnitudes}); dash-dot: end of each ramp. Thesis: the
    kinetic energy rises first in the control volume, at t {burst_onset} for both magnitudes (E_c* = {burst_energy}
    marks the most energetic particles)."""
    runs = micro_runs(c)
    c.need([p for _, p, _ in runs], "micro/m*/probe.h5 (probe --box)")
    ax = fig.add_subplot(1, 1, 1)
    for (m, p, _), col in zip(runs, MAG_COLORS):
        h, whole, box = mean_energies(p)
        ax.semilogy(h["probe_time"], np.maximum(whole, 1e-30), "-", color=col, label=f"sample, {m / 1e3:g} kPa")
        if box is not None:
            ax.semilogy(h["probe_time"], np.maximum(box, 1e-30), "--", color=col, label=f"control volume, {m / 1e3:g} kPa")
            rise = np.nonzero(box > 10 * box[0])[0]
            c.headline(f"control-volume energy 10 x its start, {m / 1e3:g} kPa",
                       f"t = {h['probe_time'][rise[0]]:.4f} s" if len(rise) else "never", "{burst_onset}")
        with h5py.File(p, "r") as f:
            rate = attr(f, "rate")
        if rate:
            reference(ax.axvline(m / rate, color=col, ls="-.", lw=1))
    ax.set_xlabel("t (s) since the ramp started"), ax.set_ylabel("mean kinetic energy per particle (J)")
    ax.legend(fontsize=7)


@reg.figure("Fig. 4.15", size=(10, 3.8))
def fig4_15(c, fig):
    """lifespan and life expectancy of 3-particle groups

    Densities of the lifespan l_s (eq. 4.7, left) and life expectancy l_e (eq. 4.8, right) of the groups of three
    chained particles at several states of the largest micro-analysed probe (theta = CH4_MICRO_THETA, eta =
    {micro_eta}; thesis 5 kPa). Thesis: old groups with a long life ahead until the kinetic energy peaks, then young
    groups with a short one, then ageing groups again as the sample re-stabilizes."""
    runs = [r for r in micro_runs(c) if r[2]]
    c.need([r[2] for r in runs], "micro/m*/chains.h5 (probe, chains)")
    m, p, ch = runs[-1]
    t, _ = series_time(ch, p)
    with h5py.File(ch, "r") as f:
        ls, le = f["series/lifespan_pdf"][()], f["series/life_expectancy_pdf"][()]
    rows = np.unique(np.linspace(1, len(t) - 2, min(4, max(len(t) - 2, 1))).round().astype(int)) if len(t) > 2 \
        else np.arange(len(t))
    edges = np.linspace(0, 1, ls.shape[1] + 1)
    for i, (d, name) in enumerate(((ls, r"lifespan $\ell_s$"), (le, r"life expectancy $\ell_e$"))):
        ax = fig.add_subplot(1, 2, i + 1)
        for k in rows:
            if np.isfinite(d[k]).any():
                ax.stairs(np.nan_to_num(d[k]), edges, label=f"t = {t[k]:.4f} s")
        ax.set_xlabel(name), ax.set_ylabel("pdf"), ax.legend(fontsize=7)
    fig.tight_layout()
    return {}


@reg.figure("Fig. 4.17", size=(10, 7))
def fig4_17(c, fig):
    """stress errors, kinetic energy and bending rate during the unstable probe

    Absolute error between the measured and imposed stress increments (top), mean kinetic energy per particle
    (bottom left) and mean bending rate of the 3-particle groups (bottom right; chains between saved states) of the
    whole sample (solid) and of the control volume (dashed), for the largest micro-analysed probe (thesis 5 kPa).
    Thesis: loss of controllability, local burst and local bending start together at t {controllability_loss}."""
    runs = micro_runs(c)
    c.need([p for _, p, _ in runs], "micro/m*/probe.h5 (probe --box)")
    m, p, ch = runs[-1]
    h, whole, box = mean_energies(p)
    top = fig.add_subplot(2, 1, 1)
    for comp, col in (("zz", "tab:blue"), ("xx", "tab:red"), ("yy", "tab:green")):
        top.semilogy(h["probe_time"], np.maximum(np.abs(h["dsigma_" + comp] - h["imposed_dsigma_" + comp]), 1e-3),
                     color=col, label=f"|d sigma_{comp} - imposed|")
    err = np.max([np.abs(h["dsigma_" + k] - h["imposed_dsigma_" + k]) for k in ("xx", "yy", "zz")], axis=0)
    lost = np.nonzero(err > 0.05 * m)[0]
    c.headline(f"stress error above 5 % of |d sigma| = {m / 1e3:g} kPa",
               f"t = {h['probe_time'][lost[0]]:.4f} s" if len(lost) else "never", "{controllability_loss}")
    top.set_xlabel("t (s)"), top.set_ylabel("absolute error (Pa)"), top.legend(fontsize=7)
    bl = fig.add_subplot(2, 2, 3)
    bl.semilogy(h["probe_time"], np.maximum(whole, 1e-30), "k-", label="sample")
    if box is not None:
        bl.semilogy(h["probe_time"], np.maximum(box, 1e-30), "k--", label="control volume")
    bl.set_xlabel("t (s)"), bl.set_ylabel("mean kinetic energy per particle (J)"), bl.legend(fontsize=7)
    br = fig.add_subplot(2, 2, 4)
    if ch:
        t, _ = series_time(ch, p)
        with h5py.File(ch, "r") as f:
            br.plot(t[1:], f["series/mean_bending_rate"][1:], "k.-", label="sample")
            if "series/box_mean_bending_rate" in f:
                br.plot(t[1:], f["series/box_mean_bending_rate"][1:], "k.--", label="control volume")
        br.legend(fontsize=7)
    br.set_xlabel("t (s)"), br.set_ylabel(r"mean $\dot\beta$ (rad/s)")
    fig.tight_layout()


@reg.figure("Fig. 4.19")
def fig4_19(c, fig):
    """mean coordination of the chained particles

    Mean coordination number of the chained particles over the saved states of the micro-analysed probes
    (magnitudes CH4_MICRO_MAGNITUDES, thesis {micro_magnitudes}; solid) and the mean kinetic energy per particle
    (dashed, right axis). Thesis: it drops as soon as the load starts, before the kinetic energy rises, and faster
    once the local burst appears."""
    runs = [r for r in micro_runs(c) if r[2]]
    c.need([r[2] for r in runs], "micro/m*/chains.h5 (probe, chains)")
    ax = fig.add_subplot(1, 1, 1)
    ax2 = ax.twinx()
    for (m, p, ch), col in zip(runs, MAG_COLORS):
        t, _ = series_time(ch, p)
        with h5py.File(ch, "r") as f:
            z = f["series/mean_coordination_chained"][()]
        ax.plot(t, z, "o-", color=col, label=f"{m / 1e3:g} kPa")
        h, whole, _ = mean_energies(p)
        ax2.semilogy(h["probe_time"], np.maximum(whole, 1e-30), "--", color=col, lw=0.8)
        c.headline(f"mean Z of chained particles, start -> end, {m / 1e3:g} kPa", f"{z[0]:.2f} -> {z[-1]:.2f}")
    ax.set_xlabel("t (s) since the ramp started"), ax.set_ylabel(r"$\bar Z_{Fch}$"), ax.legend(fontsize=7)
    ax2.set_ylabel("mean kinetic energy per particle (J)")


@reg.figure("Fig. 4.14", "Fig. 4.18")
def fig4_18(c, fig):
    """force chain renewal during the probe

    N_born and N_died against the first state and the contact populations N_cc, N_nc, N_nn over the saved states
    of the micro-analysed probe. Thesis: an unstable probe renews a large part of the chains."""
    mchains = c.path("micro", "chains.h5")
    c.need([mchains] if os.path.exists(mchains) else [], "micro/chains.h5 (probe, chains)")
    with h5py.File(mchains, "r") as f:
        keys = [find(f, w) for w in ("born", "died", "n_cc", "n_nc", "n_nn")]
        ax = fig.add_subplot(1, 1, 1)
        for k in keys:
            if k is not None:
                ax.plot(f[k][()], "o-", label=k)
    ax.set_xlabel("state index (initial, saved states, final)"), ax.set_ylabel("count"), ax.legend(fontsize=7)


@reg.figure("Fig. 4.20")
def fig4_20(c, fig):
    """incremental strain response envelopes

    Strain increments in the axisymmetric plane for the probes of each state (circle of stress probes in
    Rendulic's plane). Thesis: the envelope elongates in the unstable directions as eta grows."""
    c.need([p for _, p in c.envs], "probe/eta*/ (probe)")
    ax = fig.add_subplot(1, 1, 1)
    for v, env in c.envs:
        e, _a = envelope(env)
        if "strain_rendulic" in e:  # w2env's (sqrt(2) d eps_xx, d eps_zz), ascending theta
            pts = [tuple(p) for p in e["strain_rendulic"]]
            pts.append(pts[0])
            ax.plot(*zip(*pts), ".-", label=f"eta = {v:g}")
            continue
        ps = files(c.dir, f"probe/eta{v:g}/theta*.h5")
        e0, _s = strain_stress(c.path("stable", f"eta{v:g}.h5"))
        pts = []
        for p in sorted(ps, key=lambda p: number("theta{}.h5", p)):
            e1, _s = strain_stress(p)
            de = e1 - e0
            pts.append((math.sqrt(2) * de[0, 0], de[2, 2]))
        if pts:
            pts.append(pts[0])
            ax.plot(*zip(*pts), ".-", label=f"eta = {v:g}")
    ax.set_xlabel(r"$\sqrt{2}\, d\varepsilon_{xx}$"), ax.set_ylabel(r"$d\varepsilon_{zz}$"), ax.legend(fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")


FIT = (("E_h", 1e6, "fit_E_h"), ("E_v", 1e6, "fit_E_v"), ("nu", 1, "fit_nu"), ("phi_deg", 1, "fit_phi"),
       ("dphi_deg", 1, "fit_dphi"), ("eps_p", 1, "fit_eps_p"))


@reg.table("Table 4.1", header=["eta", "E_h (MPa)", "E_v (MPa)", "nu", "phi (deg)", "dphi (deg)", "eps_p"])
def table4_1(c):
    """Elasto-plastic fit (eq. 4.10-4.11, 4.18) from the elastic probes"""
    c.need_envs()
    fit = [(v, a) for v, p in c.envs for a in [envelope(p)[1]] if a.get("E_h") is not None]
    rows = [[f"{v:g}"] + [fmt(a[k] / u if a.get(k) is not None else None) for k, u, _ in FIT] for v, a in fit]
    if fit:  # the state nearest the thesis's
        v, a = min(fit, key=lambda va: abs(va[0] - float(VALUES["fit_eta"])))
        c.headline(f"E_h, E_v (MPa), nu, phi, dphi (deg), eps_p at eta = {v:g}",
                   ", ".join(fmt(a[k] / u if a.get(k) is not None else None) for k, u, _ in FIT),
                   ", ".join("{" + t + "}" for _, _, t in FIT) + " at eta = {fit_eta}")
    return rows


@reg.figure("Fig. 4.24")
def fig4_24(c, fig):
    """analytical and numerical second-order work

    Normalized W2 of the fitted non-associated elasto-plastic model (eq. 4.23-4.24, from the elastic probes and the
    fit of E_h, E_v, nu, phi, dphi, eps_p) against the probes' values. Thesis: the model reproduces the cone."""
    model = [(v, p) for v, p in c.envs if "model_theta" in envelope(p)[0]]
    c.need([p for _, p in model], "envelope/eta*.h5 with elastic probes (probe --friction 90, w2env --elastic)")
    ax = fig.add_subplot(1, 1, 1)
    for v, p in model:
        e, _ = envelope(p)
        l, = ax.plot(e["model_theta"], e["model_w2_normalized"], "-", label=f"eq. 4.23, eta = {v:g}")
        ax.plot(e["theta"], e["w2_normalized"], "o", color=l.get_color(), label=f"probes, eta = {v:g}")
    reference(ax.axhline(0, color="r", ls="--", lw=1))
    ax.set_xlabel(r"$\theta$ (deg)"), ax.set_ylabel("normalized $W_2$"), ax.legend(fontsize=7)


RATTLER_KINDS = {"eta": "initial", "norattlers_eta": "rattlers removed", "addrattlers_eta": "rattlers added"}


@reg.figure("Fig. 4.31", "Fig. 4.33", size=(10, 4.5))
def fig4_31(c, fig):
    """rattlers removed and added

    Normalized second-order work of the initial microstructure, without rattlers, and with free particles added in
    the pores larger than r_th = r_min/2. Thesis: the cone is {cone_without_rattlers} without rattlers and
    {cone_with_added_rattlers} with added ones."""
    rat = {}
    for kind in RATTLER_KINDS:
        for p in files(c.dir, f"envelope/{kind}*.h5"):
            v = number(f"{kind}{{}}.h5", p)
            if v is not None and os.path.basename(p).startswith(kind):
                rat.setdefault(v, {})[kind] = p
    rat = {v: k for v, k in rat.items() if len(k) > 1}
    c.need(list(rat), "envelope/norattlers_eta*.h5, addrattlers_eta*.h5 (erode, probe, w2env)")
    n = len(rat)
    for i, (v, k) in enumerate(sorted(rat.items())):
        sub = fig.add_subplot(1, n, i + 1, projection="polar")
        for kind, label in RATTLER_KINDS.items():
            if kind in k:
                e, _ = envelope(k[kind])
                t, w = np.asarray(e["theta"]), np.asarray(e["w2_normalized"])
                o = np.argsort(t)
                sub.plot(np.radians(np.append(t[o], t[o][0])), np.append(w[o], w[o][0]), ".-", label=label)
        ring = np.linspace(0, 2 * np.pi, 200)
        reference(*sub.plot(ring, np.zeros_like(ring), "r--", lw=1))
        sub.set_rorigin(-1.0)
        sub.set_title(f"eta = {v:g}", fontsize=10)
    sub.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=8)
    for v, k in sorted(rat.items()):
        for kind in ("norattlers_eta", "addrattlers_eta"):
            if kind in k:
                e, a = envelope(k[kind])
                c.headline(f"cone at eta = {v:g}, {kind.split('_')[0]}", cone_text(cones_of(e, a)),
                           "{cone_without_rattlers}" if kind.startswith("no") else "{cone_with_added_rattlers}")
