"""Thesis chapter 4 (directional analyses, second-order work, micro-analysis,
elasto-plastic fit, rattlers) from the files of pipelines/chapter4.mk."""
import math
import os
from functools import cached_property

import h5py
import numpy as np

from common import (GRADING_HEADER, STABILITY_MAP_COST_HEADER, cite, stability_map_axes, stability_map_cost_row,
                    stability_map_text, cone_text, envelope_rows, eta_of, fmt, grading_rows, last, polar_envelopes,
                    psd_axes, strain_stress, triaxial_axes)
from common import stability_map as stability_map_of, w2_zero
from h5util import attr, cone, cones_of, dataset, envelope, files, history, number, run_attr, sorted_by
from ledger import Context, NotComputed, Registry, Verdict, angle, holds, reference, text, unknown, versus, worst
from thesis import VALUES, number as thesis_number, numbers as thesis_numbers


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

    @cached_property
    def dynamic_etas(self):
        """CH4_DYNAMIC_ETAS of the run (None when the stamp is absent)."""
        p = self.path(".params", "CH4_DYNAMIC_ETAS.param")
        return [float(v) for v in open(p).read().split()] if os.path.exists(p) else None

    def is_dynamic(self, eta):
        """A state of the dynamic regime of the triaxial test (Fig. 4.3 right):
        one of CH4_DYNAMIC_ETAS, else above the thesis's quasi-static limit."""
        if self.dynamic_etas is None:
            return eta > float(VALUES["quasi_static_eta"])
        return any(abs(eta - d) < 1e-9 for d in self.dynamic_etas)

    @cached_property
    def models(self):
        """(eta, w2env file) of the fitted models (model/eta*.h5)."""
        return [(number("eta{}.h5", p), p) for p in sorted_by(files(self.dir, "model/eta*.h5"), "eta{}.h5")]

    def fit_model(self):
        """(eta, model file) of the fitted state nearest the thesis's (Table 4.1)."""
        self.need([p for _, p in self.models], "model/eta*.h5 (probe --friction 90, w2env --elastic --eps-p-factors)")
        return min(self.models, key=lambda vp: abs(vp[0] - float(VALUES["fit_eta"])))

    def refits(self):
        """{kind: refit file} at the fitted state of fit_model (model/<kind>_eta<v>.h5)."""
        v, _ = self.fit_model()
        out = {k: self.path("model", f"{k}_eta{v:g}.h5") for k in ("norattlers", "addrattlers")}
        out = {k: p for k, p in out.items() if os.path.exists(p)}
        self.need(list(out.values()), f"model/norattlers_eta{v:g}.h5, model/addrattlers_eta{v:g}.h5 (erode, probe, "
                  "w2env --reference)")
        return v, out


reg = Registry(4, Chapter4)


@reg.figure("Fig. 4.1")
def fig4_1(c, fig):
    """mass-passing particle size distribution of the loose sample

    Fraction of the solid mass in spheres of radius up to r against r / r_mean (radii uniform by number,
    r_max = {ch4_size_ratio} r_min in the thesis)."""
    sample = c.path("sample.h5")
    c.need([sample] if os.path.exists(sample) else [], "sample.h5 (gen-sample)")
    psd_axes(fig, [("loose sample", sample)])


@reg.table("Fig. 4.1", header=GRADING_HEADER)
def internal_stability(c):
    """Internal stability of the grading: the sample, without rattlers and with added rattlers

    porenet's /grading (thesis sec. 2.1.1: Kezdi {kezdi_rule}, Kenney and Lau {kenney_lau_rule}; Li and Fannin 2008)
    of the sample (the radii of every stabilized state) and of the states erode changed (4.6: rattlers removed,
    rattlers of r_th added), grading/*.h5. The thesis assesses none of its samples one by one:
    {psd_internal_stability}."""
    states = [("sample", c.path("grading", "sample.h5"), None)]
    for kind, label in (("norattlers", "rattlers removed"), ("addrattlers", "rattlers added")):
        for p in sorted_by(files(c.dir, f"grading/{kind}/eta*.h5"), "eta{}.h5"):
            states.append((f"{label}, eta = {number('eta{}.h5', p):g}", p, None))
    c.need([p for _, p, _ in states if os.path.exists(p)], "grading/*.h5 (porenet on the sample and erode's states)")
    rows, found = grading_rows(states, lambda label, key: "not assessed" + (
        "; " + cite("psd_internal_stability") if label == "sample" and key == "kezdi" else ""))
    got = [g for g in found.values() if g]
    c.headline("states internally unstable (by any criterion)",
               f"{sum(g.get('verdict') == 'unstable' for g in got)} of {len(got)}", "{psd_internal_stability}",
               verdict=unknown("the thesis assesses none of its samples one by one"))
    return rows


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
    c.headline("void ratio of the sample (20 kPa)", fmt(e0, ".3f"), "about {ch4_void_ratio}",
               verdict=versus(e0, thesis_number("ch4_void_ratio"), tol=0.05))
    c.headline("peak stress ratio eta", fmt(float(np.max(h["eta"])), ".3f"))


@reg.table("Fig. 4.2", header=["eta", "eta reached", "void ratio", "F_unb", "delayed eps_v", "rattlers %", "chained %",
                               "I_p > 0.9 %"])
def stabilized_states(c):
    """Stabilized states (thesis rattlers: {rattler_fraction})"""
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


@reg.figure("Fig. 4.3", size=(12, 5))
def fig4_3(c, fig):
    """circular second-order work for every state

    Normalized second-order work W2/(|d sigma| |d eps|) of the stress probes of |d sigma| = {probe_magnitude} in
    Rendulic's plane (theta = 0 along sqrt(2) sigma_xx, 90 deg along sigma_zz), one curve per stress ratio; red
    dashed: W2 = 0. Left: the quasi-static regime of the triaxial test; right: its dynamic regime, where eta rises
    in bursts (thesis: above eta = {quasi_static_eta}, the states {dynamic_etas}; here CH4_DYNAMIC_ETAS = {ours}).
    Thesis: the first instability cone appears at eta about {first_cone_eta}, for directions {first_cone_direction}
    (the cone spans {first_cone_range}); in
    the dynamic regime W2 is positive again in every direction but for {dynamic_cones}."""
    c.need_envs()
    quasi = [(f"eta = {v:g}", p) for v, p in c.envs if not c.is_dynamic(v)]
    dyn = [(f"eta = {v:g}", p) for v, p in c.envs if c.is_dynamic(v)]
    polar_envelopes(fig, quasi, title="quasi-static regime", pos=(1, 2, 1))
    ax = polar_envelopes(fig, dyn, title="dynamic regime", pos=(1, 2, 2))
    if not dyn:
        ax.text(0.5, 0.5, "no state of the dynamic regime at this scale", transform=ax.transAxes, ha="center")
    dyn_cones = [(v, cones_of(*envelope(p))) for v, p in c.envs if c.is_dynamic(v)]
    cones = [f"{v:g}: {cone_text(r)}" for v, r in dyn_cones]
    # the thesis: of its dynamic states only eta = 0.55 has a cone; ours should have one exactly where that holds
    with_cone = {f"{v:g}" for v, r in dyn_cones if r}
    expected = {f"{v:g}" for v, _ in dyn_cones if abs(v - thesis_number("dynamic_cones")) < 1e-9}
    c.headline("cones in the dynamic regime", "; ".join(cones) if cones else "no such state", "{dynamic_cones}",
               verdict=holds(with_cone == expected, "cones at eta = " + (", ".join(sorted(with_cone)) or "none")
                             + (", none at 0.55" if expected - with_cone else "")) if dyn_cones
               else unknown("no state of the dynamic regime at this scale"))
    fig.subplots_adjust(wspace=0.6)
    return {"ours": ", ".join(f"{v:g}" for v, _ in c.envs if c.is_dynamic(v)) or "none"}


@reg.table("Fig. 4.3", header=["eta", "min W2 normalized", "cone (W2 < 0)", "unstable", "E_h (Pa)", "E_v (Pa)", "nu"])
def directional_analyses(c):
    """Directional analyses"""
    c.need_envs()
    rows, first = envelope_rows(c.envs, lambda v: f"{v:g}")
    c.headline("first eta with a cone", fmt(first[0], "g") if first else "none", "{first_cone_eta}",
               verdict=versus(first[0], thesis_number("first_cone_eta")) if first else holds(False, "no cone"))
    c.headline("cone range at that eta", cone_text(first[1]) if first else "none",
               "{first_cone_direction}; {first_cone_range}",
               verdict=cone_around(first[1], thesis_number("first_cone_direction")) if first else holds(False, "no cone"))
    return rows


STABILITY_MAPS = (("loose", "stabmap/loose/map.h5"), ("dense (chapter 3)", "stabmap/dense/map.h5"))


@reg.figure("Fig. 4.3", size=(10, 4))
def stability_map(c, fig):
    """stability map: cone width and W2n min against the stress ratio (beyond the thesis)

    The cone search (cones.mk: a coarse fan, then probes where W2n changes sign, edges to {ours_edge} deg) at the
    chapter's stabilized states and at new ones along the same triaxial path (a triaxial run from the sample saved
    at eta, stabilized as the chapter's), the stress ratio eta_c of the first cone (W2n < 0) bisected to
    {ours_tol}: dotted, its bracket shaded; open circles: no cone, filled: a cone. The loose sample (chapter 4's)
    and, when the scale maps it, chapter 3's densest sample along its triaxial path, stabilized and probed as
    chapter 4's (pipelines/stabmap.mk). Thesis: the first cone at eta about {first_cone_eta}, {first_cone_direction},
    from 9 states 0.05 apart."""
    paths = [(label, c.path(rel)) for label, rel in STABILITY_MAPS]
    drawn = stability_map_axes(fig, paths)
    if "dense (chapter 3)" not in drawn:
        c.partial("the dense sample's map (STABMAP_DENSE_ETAS empty at this scale: chapter 3's sample not mapped)")
    m = drawn["loose"] if "loose" in drawn else None
    if m is None:
        raise NotComputed("stabmap/loose/map.h5 (make stability-map)")
    lo, hi = m.get("bracket_stable"), m.get("bracket_unstable")
    thesis_eta = thesis_number("first_cone_eta")
    c.headline("eta_c of the first cone, bisected (loose)", stability_map_text(m), "{first_cone_eta}",
               verdict=(holds(lo < thesis_eta <= hi, f"the thesis's {thesis_eta:g} "
                              + ("in" if lo < thesis_eta <= hi else "outside") + " the bracket")
                        if m["status"] in ("bracketed", "open") else versus(hi, thesis_eta) if hi is not None
                        else holds(False, "no cone")))
    if "dense (chapter 3)" in drawn:
        c.headline("eta_c of the first cone, bisected (dense)", stability_map_text(drawn["dense (chapter 3)"]),
                   verdict=unknown("the thesis maps no dense sample"))
    return {"ours_tol": f"{m['tolerance']:g}", "ours_edge": _cones_tolerance(c)}


def _cones_tolerance(c):
    p = c.path(".params", "CONES_TOLERANCE.param")
    return open(p).read().strip() if os.path.exists(p) else "1"


@reg.table("Fig. 4.3", header=STABILITY_MAP_COST_HEADER)
def stability_map_cost(c):
    """Stability maps: eta_c and the cost

    Per sample: eta_c with its bracket, the stress ratios visited (of them new states: a triaxial run from the sample
    to past the first crossing of eta, and stabilize), the bisection rounds, the probes of all the cone searches,
    and the wall seconds of the new states' preparation and of the searches (their probes and w2env), this run's
    (a reused state's preparation is the chapter's, not counted)."""
    rows = []
    for label, rel in STABILITY_MAPS:
        m = stability_map_of(c.path(rel))
        if m is not None:
            rows.append(stability_map_cost_row(label, m))
    if not rows:
        raise NotComputed("stabmap/*/map.h5 (make stability-map)")
    return rows


def in_range(x, lo, hi):
    """x (deg) inside the direction range lo..hi (hi < lo wraps through 0)."""
    x, lo, hi = x % 360, lo % 360, hi % 360
    return lo <= x <= hi if lo <= hi else (x >= lo or x <= hi)


def cone_around(ranges, theta, tol=5.0):
    """Verdict of cones against the thesis's direction 'around theta': agree when a cone holds it or ends within
    tol degrees of it, else the angular distance to the nearest end."""
    if any(in_range(theta, lo, hi) for lo, hi in ranges):
        return holds(True, why=f"the cone holds {theta:g} deg")
    d = min(min(abs((e - theta + 180) % 360 - 180) for e in r) for r in ranges)
    return Verdict(d <= tol, f"{'agree' if d <= tol else 'differ'} (its nearest end {d:.0f} deg from {theta:g} deg)",
                   d / 30.0)


def cone_width(ranges):
    """Total width (deg) of direction ranges (w2env's cones or probe directions)."""
    return sum(((hi - lo) % 360) if (lo, hi) != (0.0, 360.0) else 360.0 for lo, hi in ranges)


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


def interval_holds(a, b, x, tol=0.15):
    """Verdict of an interval [a, b] of the run against a thesis value x: agree when it holds x (or ends within
    tol of it), else the factor of the nearer end over x."""
    if a <= x <= b:
        return holds(True, why=f"the interval holds {x:g}")
    f = (a if x < a else b) / x
    ok = abs(f - 1) <= tol
    return Verdict(ok, f"{'agree' if ok else 'differ'} (x {f:.3g}: its nearer end over {x:g})", abs(math.log(f)))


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
        big = float(np.max(np.abs(de)))
        # thesis: approximately 1e-5 along the stable direction (within a factor 2 here), several % (2 % or more)
        # along the unstable one
        c.headline(f"largest |d eps_ii| at the end, theta = {t:g} deg", fmt(big, ".2e"),
                   "{stable_strain}" if k == 0 else "{unstable_strain}",
                   verdict=versus(big, (0.5 * thesis_number("stable_strain"), 2 * thesis_number("stable_strain")))
                   if k == 0 else versus(big, (0.02, None)))
        if k == 0:
            c.headline(f"d eps_v at the end, theta = {t:g} deg", fmt(float(np.sum(de)), ".2e"))
        else:
            c.headline(f"d eps_v at the end, theta = {t:g} deg", fmt(float(np.sum(de)), ".2e"), "{unstable_densifies}",
                       verdict=holds(float(np.sum(de)) > 0, "it dilates"))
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
                   "{w2_vanishing_time}" if k else None,
                   verdict=(versus(float(h["probe_time"][ok][neg[0]]), thesis_number("w2_vanishing_time")) if len(neg)
                            else holds(False, "never")) if k else None)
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
                       f"{th[0]:g}-{th[1]:g} kPa (drop {th[2]:.2f})" if th else "no drop", "{sliding_threshold}",
                       verdict=interval_holds(th[0], th[1], thesis_number("sliding_threshold")) if th
                       else holds(False, "no drop"))
            c.headline(f"remaining fraction at the largest magnitude, theta = {t:g} deg", fmt(100 * pts[-1][1], ".0f")
                       + " %", "{sliding_plateau}", verdict=versus(100 * pts[-1][1], thesis_number("sliding_plateau"),
                                                                    tol=0.25))
            ours = (f" Ours: the fraction drops most between {th[0]:g} and {th[1]:g} kPa ({len(pts)} magnitudes)."
                    if th else f" Ours: no drop over {len(pts)} magnitudes.")
    reference(ax.axhline(1, color="0.6", lw=0.8))
    ax.set_xlabel(r"$\|d\sigma\|$ (kPa)"), ax.set_ylabel(r"$N_f(I_p > 0.9) / N_i(I_p > 0.9)$"), ax.legend(fontsize=7)
    return {"ours": ours}


def stiffness_runs(c):
    """(r, stiffness/r<r>.h5) of the stiffening and softening experiments, by r."""
    return sorted((number("r{}.h5", p), p) for p in files(c.dir, "stiffness/r*.h5") if not p.endswith("_ramp.h5"))


def stage_jump(scale, ke, before=None):
    """(k_n^new / k_n, ratio) of the stiffness stage whose kinetic energy peak is largest against the energy at the
    end of the stage before it, or None without a stage. The first stage starts at the first row; its reference is
    `before`, the kinetic energy of the state the stages start from (without it, the first row of the stage)."""
    scale, ke = np.asarray(scale, float), np.asarray(ke, float)
    if not len(scale):
        return None
    starts = [0] + list(np.nonzero(np.diff(scale) != 0)[0] + 1)
    bounds = list(zip(starts, starts[1:] + [len(scale)]))
    ref = lambda a: ke[a - 1] if a > 0 else (before if before is not None else ke[0])
    jumps = [(float(scale[a]), float(np.max(ke[a:b]) / max(ref(a), 1e-300))) for a, b in bounds]
    return max(jumps, key=lambda j: j[1])


def energy_at_end(path):
    """The kinetic energy (J) of a state file at its end: the last row of its /history, else None."""
    if not os.path.exists(path):
        return None
    h, _ = history(path)
    ke = h.get("kinetic_energy")
    return float(ke[-1]) if ke is not None and len(ke) else None


SOFT_JUMP = 10.0  # a softening stage whose E_c peak exceeds this times the energy before it: an inertial transition


@reg.figure("Fig. 4.10", size=(10, 3.8))
def fig4_10(c, fig):
    """stiffening and softening experiments

    k_n^new / k_n (dashed, right axis) and kinetic energy E_c of the sample (solid) against time while the contact
    stiffness is changed in stages, each followed by a re-stabilization, at eta = {micro_eta}: softening (a),
    stiffening (b). The headline jump of a stage is its largest E_c over the E_c at the end of the stage before
    (for the first stage, of the stabilized state the stages start from). Thesis: the softened sample re-stabilizes
    after every stage; the stiffened one fails to adapt when k_n^new / k_n reaches {stiffening_failure} and
    collapses in a burst of kinetic energy."""
    runs = stiffness_runs(c)
    c.need([p for _, p in runs], "stiffness/r*.h5 (probe --stiffness-scale)")
    groups = [("(a) softening", [rp for rp in runs if rp[0] < 1]), ("(b) stiffening", [rp for rp in runs if rp[0] > 1])]
    groups = [g for g in groups if g[1]]
    before = energy_at_end(c.path("stable", f"eta{c.sweep_eta}.h5"))  # the state the stages start from
    for i, (title, rs) in enumerate(groups):
        ax = fig.add_subplot(1, len(groups), i + 1)
        ax2 = ax.twinx()
        for r, p in rs:
            h, _ = history(p)
            st = h["probe_time"] < 0
            t = h["time"][st] - h["time"][0]
            l, = ax.semilogy(t, np.maximum(h["kinetic_energy"][st], 1e-30), "-", label=f"E_c, r = {r:g}")
            ax2.plot(t, h["stiffness_scale"][st], "--", color=l.get_color())
            jump = stage_jump(h["stiffness_scale"][st], h["kinetic_energy"][st], before)
            if jump:
                # stiffening: where it fails, k_n^new / k_n - 1 against the thesis's 0.025; softening: no
                # inertial transition, no stage whose peak exceeds 10 times the energy before it
                c.headline(f"largest E_c jump of a stage towards r = {r:g} (peak over the previous stage's end)",
                           f"x {jump[1]:.3g} at k_n^new / k_n = {jump[0]:.3f}",
                           "the stiffening fails at {stiffening_failure}" if r > 1 else "{softening_jumps}",
                           verdict=versus(jump[0] - 1, thesis_number("stiffening_failure") - 1) if r > 1
                           else holds(jump[1] < SOFT_JUMP, f"a jump of x {jump[1]:.3g} > x {SOFT_JUMP:g}"))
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
                       f"t = {h['probe_time'][rise[0]]:.4f} s" if len(rise) else "never", "{burst_onset}",
                       verdict=versus(float(h["probe_time"][rise[0]]), thesis_number("burst_onset"), tol=0.3)
                       if len(rise) else holds(False, "no rise"))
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
               f"t = {h['probe_time'][lost[0]]:.4f} s" if len(lost) else "never", "{controllability_loss}",
               verdict=versus(float(h["probe_time"][lost[0]]), thesis_number("controllability_loss"), tol=0.3)
               if len(lost) else holds(False, "never"))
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


def renewal_run(c):
    """(magnitude, probe file, chains file) of the micro-analysed probe of Fig. 4.14 and 4.18: the largest of
    micro/m<M>/ with a chains series (thesis 5 kPa), else micro/probe.h5 and micro/chains.h5."""
    runs = [r for r in micro_runs(c) if r[2]]
    if runs:
        return runs[-1]
    p, ch = c.path("micro", "probe.h5"), c.path("micro", "chains.h5")
    c.need([ch] if os.path.exists(p) and os.path.exists(ch) else [], "micro/m*/chains.h5 (probe, chains)")
    with h5py.File(p, "r") as f:
        return attr(f, "magnitude") or float("nan"), p, ch


def burst_times(probe):
    """(onset, end of propagation) of the burst of kinetic energy of a micro-analysed probe (s since the ramp,
    sec. 4.3.1), either None when not seen: the onset where the mean kinetic energy per particle of the control
    volume first exceeds 10 times its start, the end of the propagation the first time after it where the whole
    sample's comes within a factor 2 of the control volume's (thesis: 0.005 s and 0.015 s)."""
    h, whole, box = mean_energies(probe)
    if box is None or not len(box):
        return None, None
    t = h["probe_time"]
    up = np.flatnonzero(box > 10 * box[0])
    if not len(up):
        return None, None
    caught = np.flatnonzero((t >= t[up[0]]) & (whole >= 0.5 * box))
    return float(t[up[0]]), (float(t[caught[0]]) if len(caught) else None)


def burst_lines(ax, onset, end):
    """The onset and the end of the propagation of the burst, vertical solid lines (drawn whatever the data)."""
    for v in (onset, end):
        if v is not None:
            reference(ax.axvline(v, color="0.3", lw=0.8))


def value_at(t, v, when, before=True):
    """v at the last series time at or before `when` (before) or the first at or after it."""
    k = np.flatnonzero(t <= when + 1e-12) if before else np.flatnonzero(t >= when - 1e-12)
    return float(v[k[-1] if before else k[0]]) if len(k) else None


@reg.figure("Fig. 4.14", partial={"Fig. 4.14": "the force chains of the initial and final states (a, b), "
                                                "pictures: open micro/m<M>/chains.xmf in ParaView"})
def fig4_14(c, fig):
    """chained particle populations during the micro-analysed probe

    Panel (c) of the thesis's figure: the number of chained particles N_tot (black), of new ones N_born (green: not
    chained in the state before the probe) and of former ones N_died (red: chained before, no longer) over the
    saved states of the largest micro-analysed probe ({m} kPa at eta = {micro_eta}, theta = CH4_MICRO_THETA; thesis
    5 kPa, {micro_theta}) against time since the ramp started; vertical lines: onset and end of the propagation of
    the burst of kinetic energy (Fig. 4.13). Thesis: {ch4_renewed} of the chained particles renewed, their number
    {ch4_chained_count}."""
    m, p, ch = renewal_run(c)
    t, _ = series_time(ch, p)
    with h5py.File(ch, "r") as f:
        s = {k: f["series"][k][()] for k in ("n_chained", "n_born", "n_died")}
    ax = fig.add_subplot(1, 1, 1)
    for k, col, lab in (("n_chained", "k", "$N_{tot}$"), ("n_born", "g", "$N_{born}$"), ("n_died", "r", "$N_{died}$")):
        ax.plot(t, s[k], ".-", color=col, label=lab)
    burst_lines(ax, *burst_times(p))
    ax.set_xlabel("t (s) since the ramp started"), ax.set_ylabel("chained particles"), ax.legend(fontsize=7)
    n0, n1 = float(s["n_chained"][0]), float(s["n_chained"][-1])
    if n0 > 0:
        died = 100 * float(s["n_died"][-1]) / n0
        c.headline(f"initial chained particles renewed (N_died / N_tot at the start), end of the {m / 1e3:g} kPa probe",
                   fmt(died, ".3g") + " %", "{ch4_renewed}", verdict=versus(died, 50.0))
        c.headline(f"N_tot start -> end, {m / 1e3:g} kPa", f"{n0:.0f} -> {n1:.0f}", "{ch4_chained_count}",
                   verdict=versus(n1 / n0, 2661 / 2821, tol=0.05))
    return {"m": f"{m / 1e3:g}"}


@reg.figure("Fig. 4.18", size=(10, 3.8))
def fig4_18(c, fig):
    """contacts between chained and non-chained particles during the micro-analysed probe

    N_cc (chained/chained), N_nc (non-chained/chained) and N_nn (non-chained/non-chained) over the saved states of
    the largest micro-analysed probe ({m} kPa; thesis 5 kPa) against time since the ramp started, for the whole
    sample (left) and for the control volume around the burst's initiation (right: contacts with their contact
    point in the box, chains --box); vertical lines: onset and end of the propagation of the burst of kinetic
    energy (Fig. 4.13: the control volume's energy 10 times its start, then the whole sample's within a factor 2 of
    it). Thesis: {ch4_nc_drop}."""
    m, p, ch = renewal_run(c)
    t, _ = series_time(ch, p)
    with h5py.File(ch, "r") as f:
        s = {k: f["series"][k][()] for k in f["series"] if k.startswith(("n_", "box_n_"))}
    onset, end = burst_times(p)
    for k, (title, pre) in enumerate((("whole sample", ""), ("control volume", "box_"))):
        ax = fig.add_subplot(1, 2, k + 1)
        for kind, ls in (("cc", (0, (1, 1))), ("nc", "-"), ("nn", "--")):
            if pre + "n_" + kind in s:
                ax.plot(t, s[pre + "n_" + kind], linestyle=ls, marker=".", label=f"$N_{{{kind}}}$")
        if pre and "box_n_nc" not in s:
            c.partial("the control-volume panel (chains without --box)")
            ax.text(0.5, 0.5, "no control-volume series\n(chains --box)", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
        burst_lines(ax, onset, end)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("t (s) since the ramp started"), ax.set_ylabel("contacts"), ax.legend(fontsize=7)
    if onset is not None and "box_n_nc" in s:
        a, b = float(s["box_n_nc"][0]), value_at(t, s["box_n_nc"], onset)
        c.headline(f"control volume N_nc, start -> the onset of the burst (t = {onset:.4f} s), {m / 1e3:g} kPa",
                   f"{a:.0f} -> {b:.0f}", "{ch4_nc_drop}", verdict=holds(b < a, "no drop before the onset"))
    if onset is not None and end is not None and "n_nc" in s:
        a, b = value_at(t, s["n_nc"], onset), value_at(t, s["n_nc"], end, before=False)
        if a is not None and b is not None:
            c.headline(f"whole-sample N_nc, onset -> end of the propagation ({onset:.4f} -> {end:.4f} s), "
                       f"{m / 1e3:g} kPa", f"{a:.0f} -> {b:.0f}", "{ch4_nc_drop}",
                       verdict=holds(b < a, "no drop during the propagation"))
    fig.tight_layout()
    return {"m": f"{m / 1e3:g}"}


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
    if fit:  # the state nearest the thesis's, one headline per parameter
        v, a = min(fit, key=lambda va: abs(va[0] - float(VALUES["fit_eta"])))
        other = "" if abs(v - float(VALUES["fit_eta"])) < 1e-9 else " at eta = {fit_eta}"
        for k, u, t in FIT:
            name, unit = FIT_NAMES[k]
            ours = a[k] / u if a.get(k) is not None else None
            c.headline(f"{name} at eta = {v:g}" + (f" ({unit})" if unit else ""), fmt(ours), "{" + t + "}" + other,
                       verdict=(angle(ours, thesis_number(t)) if unit == "deg" else versus(ours, thesis_number(t))))
    return rows


FIT_NAMES = {"E_h": ("E_h", "MPa"), "E_v": ("E_v", "MPa"), "nu": ("nu", ""), "phi_deg": ("phi", "deg"),
             "dphi_deg": ("dphi", "deg"), "eps_p": ("eps_p", "")}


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


def read_w2env(path):
    """Every dataset of a w2env file by its path ('model/theta') and the root attributes."""
    d = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: d.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) and
                     not n.startswith("provenance") else None)
        a = {k: attr(f, k) for k in f.attrs}
    return d, a


def norm2(xy):
    xy = np.asarray(xy, float).reshape(-1, 2)
    return np.hypot(xy[:, 0], xy[:, 1])


def range_text(lo, hi):
    return f"{lo:.1f}-{hi:.1f} deg"


def arcs(lo, hi):
    """(start, width) pieces in [0, 360) of the direction range lo..hi (deg, hi < lo wraps through 0)."""
    lo, hi = lo % 360, hi % 360
    return [(lo, hi - lo)] if hi >= lo else [(lo, 360 - lo), (0, hi)]


def plastic_directions(theta, plastic, fraction=0.05):
    """Probe directions whose plastic strain exceeds `fraction` of the largest (the DEM's own range)."""
    n = norm2(plastic)
    return cone(theta, fraction * n.max() - n) if n.max() > 0 else []


def half_planes(a):
    """(label, short label, start, end) of the plastic half-planes of a w2env file with a model."""
    rows = [("fit of eq. 4.18: phi + dphi -/+ 90 deg", "fit, eq. 4.18",
             a.get("plastic_fit_range_start"), a.get("plastic_fit_range_end")),
            (f"Mohr-Coulomb, stresses of the state (phi_m = {a['material_friction_deg']:.1f} deg)",
             "Mohr-Coulomb,\nstresses", a["plastic_range_start"], a["plastic_range_end"])]
    if a.get("material_friction_printed_deg") is not None:
        rows.append((f"Mohr-Coulomb, eq. 4.20 as printed (phi_m = {a['material_friction_printed_deg']:.1f} deg)",
                     "Mohr-Coulomb,\neq. 4.20 printed", a["plastic_range_printed_start"], a["plastic_range_printed_end"]))
    return [r for r in rows if r[2] is not None]


@reg.figure("Fig. 4.21", size=(8, 5))
def fig4_21(c, fig):
    """norm of the plastic strain increment against theta with its fit

    |d eps^p| of the probes at eta = {eta} (total strain minus the elastic probe's of the same direction; dots) and
    the truncated cosine of eq. 4.18 fitted to them, eps_p max(0, cos(theta - phi - dphi)) (dashed). Bars below:
    the plastic half-planes. The fit takes none from Mohr-Coulomb: its normal phi + dphi is fitted, so the fit's
    half-plane is the DEM's own ({fit_range}; the probe directions with |d eps^p| above 5 % of its largest:
    {sampled}). Mohr-Coulomb (eq. 4.19-4.22) through the stresses of the state, the one w2env reports and the
    report compares: phi_m = {phi_m} deg, {mc_range_ours}; through the axial stress of eq. 4.20 as printed, which
    the thesis used: phi_m = {phi_printed} deg, {mc_printed}. Eq. 4.20 prints sigma_zz = sigma_0 (2 eta + 1)/(1 -
    eta), dimensionally sound but inconsistent with eta = q/p (eq. 4.2): at eta = 0.45 it gives sigma_zz/sigma_0 =
    3.45, the state of q/p = 1.35, above the peak of Fig. 4.2, and it diverges at eta = 1 where q/p can reach 3
    (sigma_0 -> 0, phi_m -> 90 deg); the state of eta = q/p has sigma_zz = sigma_0 (3 + 2 eta)/(3 - eta), sin phi_m
    = 3 eta/(6 + eta). Eq. 4.21 checked by expanding eq. 4.19: its constant term follows from eq. 4.20, its
    amplitude lacks a factor 1/sqrt(2) (irrelevant to the sign), and theta0 of eq. 4.22 is right: phi_m = 0 gives
    the half-plane of increasing q from 35.3 deg, phi_m -> 90 deg that of decreasing sigma_xx, [90, 270] deg
    (tested). Thesis: plastic for {plastic_range}; Mohr-Coulomb phi_m = {mc_phi_m}, {mc_range}, 18 deg away, whence
    "not perfectly Mohr-Coulomb"; from the stresses of eta = q/p = 0.45 Mohr-Coulomb gives 12.1 deg and
    47.2-227.2 deg, within 2.5 deg of the thesis's own DEM range."""
    v, path = c.fit_model()
    d, a = read_w2env(path)
    th, pl = d["envelope/theta"], d["split/plastic_strain_rendulic"]
    gs = fig.add_gridspec(2, 1, height_ratios=(3, 1), hspace=0.08)
    ax, bars = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
    ax.plot(th, norm2(pl), "ko", label=r"DEM: $\|d\varepsilon^p\|$")
    ax.plot(d["model/theta"], norm2(d["model/plastic_strain_rendulic"]), "k--",
            label=rf"eq. 4.18: $\varepsilon_p$ = {a['eps_p']:.3g}, $\varphi$ = {a['phi_deg']:.1f}, "
                  rf"$\Delta\varphi$ = {a['dphi_deg']:.1f} deg")
    ax.set_ylabel(r"$\|d\varepsilon^p\|$"), ax.legend(fontsize=8, loc="center right"), ax.set_xlim(0, 360)
    ax.tick_params(labelbottom=False)
    hp = half_planes(a)
    for k, (label, short, lo, hi) in enumerate(hp):
        y = len(hp) - 1 - k
        for x0, w in arcs(lo, hi):
            bars.broken_barh([(x0, w)], (y - 0.35, 0.7), color=f"C{k}", alpha=0.6)
            bars.text(x0 + w / 2, y, range_text(lo, hi) if w > 60 else "", ha="center", va="center", fontsize=7)
    bars.set_xlim(0, 360), bars.set_ylim(-0.6, len(hp) - 0.4)
    bars.set_yticks(range(len(hp)), [h[1] for h in hp][::-1], fontsize=7)
    bars.set_xlabel(r"$\theta$ (deg)"), bars.set_xticks(range(0, 361, 45))
    ours = range_text(a["plastic_fit_range_start"], a["plastic_fit_range_end"])
    lo, hi = thesis_numbers("plastic_range")
    c.headline("plastic half-plane of the fit, phi + dphi -/+ 90 deg", ours, "{plastic_range}",
               verdict=worst(angle(a["plastic_fit_range_start"], lo), angle(a["plastic_fit_range_end"], hi)))
    c.headline("Mohr-Coulomb phi_m and half-plane, stresses of the state",
               f"{a['material_friction_deg']:.1f} deg, {range_text(a['plastic_range_start'], a['plastic_range_end'])}",
               "not computed: the thesis uses eq. 4.20 as printed",
               verdict=unknown("the thesis computes it through eq. 4.20 as printed, the row below"))
    if a.get("material_friction_printed_deg") is not None:
        mlo, mhi = thesis_numbers("mc_range")
        c.headline("Mohr-Coulomb phi_m and half-plane, eq. 4.20 as printed",
                   f"{a['material_friction_printed_deg']:.1f} deg, "
                   f"{range_text(a['plastic_range_printed_start'], a['plastic_range_printed_end'])}",
                   "{mc_phi_m}, {mc_range}",
                   verdict=worst(angle(a["material_friction_printed_deg"], thesis_number("mc_phi_m"), tol=2.0),
                                 angle(a["plastic_range_printed_start"], mlo), angle(a["plastic_range_printed_end"], mhi)))
    return {"eta": f"{v:g}", "fit_range": ours, "sampled": cone_text(plastic_directions(th, pl)),
            "phi_m": fmt(a["material_friction_deg"], ".1f"),
            "mc_range_ours": range_text(a["plastic_range_start"], a["plastic_range_end"]),
            "phi_printed": fmt(a.get("material_friction_printed_deg"), ".1f"),
            "mc_printed": range_text(a["plastic_range_printed_start"], a["plastic_range_printed_end"])
            if a.get("plastic_range_printed_start") is not None else "n/a (eta >= 1)"}


@reg.table("Fig. 4.21", header=["plastic half-plane", "ours", "thesis"])
def plastic_half_planes(c):
    """Plastic half-planes of the fitted state: the DEM's (the fit's, and the probe directions with a plastic
    strain) and Mohr-Coulomb's through the measured stresses (what w2env writes as plastic_range) and through eq.
    4.20 as printed (what the thesis computes)"""
    v, path = c.fit_model()
    d, a = read_w2env(path)
    thesis = {0: "{plastic_range}", 2: "{mc_phi_m}: {mc_range}"}
    rows = [[label, range_text(lo, hi), text(thesis.get(k, "not computed in the thesis"), VALUES)]
            for k, (label, _, lo, hi) in enumerate(half_planes(a))]
    rows.insert(1, ["probe directions with |d eps^p| > 5 % of the largest",
                    cone_text(plastic_directions(d["envelope/theta"], d["split/plastic_strain_rendulic"])),
                    "plastic over 180 deg (Fig. 4.21)"])
    return rows


@reg.figure("Fig. 4.23", size=(14, 4.6))
def fig4_23(c, fig):
    """fitted elasto-plastic response in incremental strain space

    Left: the fitted model of eq. 4.10 and 4.18 at eta = {eta} for stress probes describing the circle of |d sigma|
    = {magnitude} kPa in Rendulic's plane: its elastic part (an ellipse, three parameters E_h, E_v, nu), its
    plastic part (along the flow direction phi, three parameters phi, dphi, eps_p) and their sum. Middle: the
    DEM's (the probes, the elastic probes, their difference), on the same axes. Right: the elastic parts alone,
    model (line) and elastic probes (dots). Ellipse tilt theta_t+ = {tilt} deg (eq. 4.16; thesis {tilt_theta})."""
    v, path = c.fit_model()
    d, a = read_w2env(path)
    a1, a2, a3 = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    close = lambda xy: np.vstack([xy, xy[:1]])
    m_el, m_pl, m_tot = (np.asarray(d[f"model/{k}"]).reshape(-1, 2) for k in
                         ("elastic_strain_rendulic", "plastic_strain_rendulic", "strain_rendulic"))
    e_el, e_pl, e_tot = (np.asarray(d[k]).reshape(-1, 2) for k in
                         ("split/elastic_strain_rendulic", "split/plastic_strain_rendulic", "envelope/strain_rendulic"))
    a1.plot(*close(m_el).T, "b-", label="elastic (eq. 4.10)")
    a1.plot(*close(m_pl).T, "r-", lw=2, label=rf"plastic (eq. 4.18, $\varphi$ = {a['phi_deg']:.1f} deg)")
    a1.plot(*close(m_tot).T, "k-", lw=0.8, label="total")
    a2.plot(*close(e_el).T, "b.--", label="elastic probes (friction 90 deg)")
    a2.plot(*close(e_pl).T, "r.--", label="plastic: difference")
    a2.plot(*close(e_tot).T, "k.-", lw=0.8, label="probes")
    a3.plot(*close(m_el).T, "b-", label="model")
    a3.plot(*e_el.T, "bo", label="elastic probes")
    pts = np.vstack([m_tot, e_tot, m_el, e_el])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * (hi - lo).max()
    for ax, t in ((a1, "fitted model"), (a2, "DEM"), (a3, "elastic parts")):
        if ax is not a3:
            ax.set_xlim(lo[0] - pad, hi[0] + pad), ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal", adjustable="datalim")
        ax.axhline(0, color="0.8", lw=0.5), ax.axvline(0, color="0.8", lw=0.5)
        ax.set_xlabel(r"$\sqrt{2}\, d\varepsilon_{xx}$"), ax.set_ylabel(r"$d\varepsilon_{zz}$")
        ax.set_title(t, fontsize=10), ax.legend(fontsize=7)
        ax.ticklabel_format(style="sci", scilimits=(-2, 2))
    tilt = a.get("tilt_theta_deg")
    c.headline("elastic ellipse tilt theta_t+ (eq. 4.16)", fmt(tilt, ".1f") + " deg", "{tilt_theta}",
               verdict=angle(tilt, thesis_number("tilt_theta"), tol=2.0) if tilt is not None else unknown("no tilt"))
    fig.tight_layout()
    return {"eta": f"{v:g}", "magnitude": fmt(a["magnitude"] / 1e3, "g"), "tilt": fmt(tilt, ".1f")}


@reg.figure("Fig. 4.25", size=(6.4, 4.8))
def fig4_25(c, fig):
    """admissible (nu, E_v/E_h) with the fitted point

    Couples (nu, E_v/E_h) for which the compliance of eq. 4.10 is positive definite (shaded): a = (1 - nu)/E_h > 0
    and a c > b^2, i.e. 2 (E_v/E_h) nu^2 + nu - 1 < 0, nu strictly between the roots (-1 -/+ sqrt(1 + 8 E_v/E_h))
    / (4 E_v/E_h) (w2env's /admissibility). The condition is dimensionless as it must be; E_v = E_h gives the
    isotropic -1 < nu < 1/2, E_v/E_h -> 0 the bound nu < 1, E_v/E_h -> infinity squeezes nu to 0. Eq. 4.26 prints
    the complement (nu below the lower or above the upper root): it is condition 4.25 at eps_p = 0, alpha^2 <=
    beta^2 + gamma^2, i.e. a c <= b^2, the non-positive-definite compliance, though the text calls it the positive
    definition. Ours at eta = {eta}: nu = {nu}, E_v/E_h = {ratio}, {verdict}; thesis (Table 4.1):
    {fit_admissible}."""
    v, path = c.fit_model()
    d, a = read_w2env(path)
    r, lo, hi = d["admissibility/ev_over_eh"], d["admissibility/nu_min"], d["admissibility/nu_max"]
    ax = fig.add_subplot(1, 1, 1)
    ax.fill_betweenx(r, lo, hi, color="0.85", label="positive definite (admissible)")
    ax.plot(lo, r, "k-", lw=0.8), ax.plot(hi, r, "k-", lw=0.8)
    ratio = a["E_v"] / a["E_h"]
    ax.plot(a["nu"], ratio, "r*", ms=12, label=f"ours, eta = {v:g}")
    tr = float(VALUES["fit_E_v"].split()[0]) / float(VALUES["fit_E_h"].split()[0])
    ax.plot(float(VALUES["fit_nu"]), tr, "bD", label="thesis, Table 4.1")
    ax.set_yscale("log"), ax.set_xlim(-2, 1), ax.set_xlabel(r"$\nu$"), ax.set_ylabel(r"$E_v / E_h$")
    ax.legend(fontsize=8, loc="lower left")
    ok = bool(a.get("elastically_admissible"))
    verdict = (f"{'admissible' if ok else 'not admissible'} (nu in ({a['nu_admissible_min']:.3f}, "
               f"{a['nu_admissible_max']:.3f}))")
    c.headline("elastic fit admissible (eq. 4.26 corrected)", f"nu = {a['nu']:.3f}, E_v/E_h = {ratio:.3f}: {verdict}",
               "{fit_admissible}", verdict=holds(ok, "not admissible"))
    return {"eta": f"{v:g}", "nu": fmt(a["nu"], ".3f"), "ratio": fmt(ratio, ".3f"), "verdict": verdict}


@reg.figure("Fig. 4.26", size=(7.5, 5))
def fig4_26(c, fig):
    """analytical envelopes for decreasing plastic intensities

    Normalized W2 of the fitted model (eq. 4.23-4.24) at eta = {eta} with eps_p times the factors CH4_EPS_P_FACTORS
    (thesis: eps_p, eps_p/20, eps_p/50, eps_p/100), the five other parameters kept (w2env --eps-p-factors); red
    dashed: W2 = 0. Ours: eps_p = {eps_p}, cone widths {widths}. Thesis ({fit_eps_p}): {eps_p_scan}."""
    v, path = c.fit_model()
    d, a = read_w2env(path)
    c.need([path] if "scan/eps_p_factor" in d else [], "model/eta*.h5 with an eps_p scan (w2env --eps-p-factors)")
    ax = fig.add_subplot(1, 1, 1, projection="polar")
    t = np.radians(np.append(d["model/theta"], d["model/theta"][0]))
    w = np.asarray(d["scan/w2_normalized"])
    for f, row in zip(d["scan/eps_p_factor"], w):
        label = "eps_p" if f == 1 else (f"eps_p / {1 / f:.4g}" if f > 0 else "eps_p = 0")
        ax.plot(t, np.append(row, row[0]), label=label)
    w2_zero(ax)
    ax.set_rorigin(min(-1.0, float(w.min()) - 0.2))
    ax.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=8)
    widths = ", ".join(f"{x:.1f}" for x in d["scan/cone_width"]) + " deg"
    # the factors in the order of the file; the larger eps_p, the wider the cone (a tie counts)
    fw = sorted(zip(d["scan/eps_p_factor"], d["scan/cone_width"]), reverse=True)
    grows = all(w1 >= w2 for (_, w1), (_, w2) in zip(fw, fw[1:]))
    c.headline("model cone width for each factor on eps_p", widths, "{eps_p_scan}",
               verdict=holds(grows, "a smaller eps_p gives a wider cone"))
    return {"eta": f"{v:g}", "eps_p": fmt(a["eps_p"]), "widths": widths}


RATTLER_LABELS = {"eta": "initial", "norattlers_eta": "rattlers removed", "addrattlers_eta": "rattlers added"}


@reg.figure("Fig. 4.34", size=(13, 4.6))
def fig4_34(c, fig):
    """incremental strain envelopes of the three microstructures

    Strain response envelopes (sqrt(2) d eps_xx, d eps_zz) of the probes at eta = {eta} for the initial sample,
    without rattlers and with added rattlers, at three zooms (each panel frames one envelope). Ours: eps_p =
    {eps_p} (the fitted model and the refits with the loading normal kept, Table 4.2). Thesis: eps_p =
    {eps_p_rattlers}."""
    v, path = c.fit_model()
    envs = {k: c.path("envelope", f"{k}{v:g}.h5") for k in RATTLER_LABELS}
    envs = {k: p for k, p in envs.items() if os.path.exists(p)}
    c.need(list(envs.values()) if len(envs) > 1 else [], f"envelope/norattlers_eta{v:g}.h5, addrattlers_eta{v:g}.h5")
    pts = {k: np.asarray(envelope(p)[0]["strain_rendulic"]).reshape(-1, 2) for k, p in envs.items()}
    frames = sorted(pts, key=lambda k: -np.abs(pts[k]).max())
    for i, frame in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), i + 1)
        for k, xy in pts.items():
            ax.plot(*np.vstack([xy, xy[:1]]).T, ".-", label=RATTLER_LABELS[k])
        lim = 1.15 * np.abs(pts[frame]).max()
        ax.set_xlim(-lim, lim), ax.set_ylim(-lim, lim), ax.set_aspect("equal")
        ax.set_title(f"framing: {RATTLER_LABELS[frame]}", fontsize=9)
        ax.set_xlabel(r"$\sqrt{2}\, d\varepsilon_{xx}$"), ax.set_ylabel(r"$d\varepsilon_{zz}$")
        ax.ticklabel_format(style="sci", scilimits=(-2, 2))
    ax.legend(fontsize=8)
    fig.tight_layout()
    eps = [envelope(path)[1].get("eps_p")]
    try:
        _, ref = c.refits()
        eps += [envelope(ref[k])[1].get("eps_p") if k in ref else None for k in ("norattlers", "addrattlers")]
    except NotComputed:
        eps += [None, None]
    text_eps = ", ".join(fmt(e) for e in eps) + " (initial, without, with added rattlers)"
    c.headline("eps_p of the three microstructures", text_eps, "{eps_p_rattlers}",
               verdict=worst(*[versus(e, t / 100) for e, t in zip(eps, thesis_numbers("eps_p_rattlers"))]))
    return {"eta": f"{v:g}", "eps_p": text_eps}


@reg.figure("Fig. 4.35", size=(12, 5))
def fig4_35(c, fig):
    """envelopes without and with added rattlers and their refitted models

    Normalized W2 of the probes at eta = {eta} without rattlers (a) and with added rattlers (b) (dots), and the
    model of the initial sample refitted to each (w2env --reference: the elasticity of the initial sample's elastic
    probes, the total strain minus it as plastic strain): dashed, phi and dphi of the initial fit with eps_p
    refitted alone; solid, the loading normal phi + dphi kept and phi, eps_p refitted (Table 4.2). Radial lines:
    phi + dphi (dashed) and phi (thick) of the refit; red dashed: W2 = 0. Thesis: removing rattlers rotates the flow
    direction phi (a clockwise rotation of about 10 deg) with the plastic half-plane unchanged."""
    v, ref = c.refits()
    for i, kind in enumerate(("norattlers", "addrattlers")):
        ax = fig.add_subplot(1, 2, i + 1, projection="polar")
        ax.set_title(f"({'ab'[i]}) {RATTLER_LABELS[kind + '_eta']}", fontsize=10)
        w2_zero(ax)
        if kind not in ref:
            continue
        d, a = read_w2env(ref[kind])
        t, w = d["envelope/theta"], d["envelope/w2_normalized"]
        o = np.argsort(t)
        ax.plot(np.radians(t[o]), w[o], "ko", ms=4, label="probes")
        mt = np.radians(np.append(d["model/theta"], d["model/theta"][0]))
        ff = d["model/w2_normalized_fixed_flow"]
        ax.plot(mt, np.append(ff, ff[0]), "b--", label=f"phi, dphi of the initial fit, eps_p = {a['eps_p_fixed_flow']:.3g}")
        mw = d["model/w2_normalized"]
        ax.plot(mt, np.append(mw, mw[0]), "b-", label=f"refit: phi = {a['phi_deg']:.1f} deg, eps_p = {a['eps_p']:.3g}")
        lo = min(-1.0, float(np.min(w)) - 0.2, float(np.min(mw)) - 0.2, float(np.min(ff)) - 0.2)
        ax.set_rorigin(lo)
        for ang, style in ((a["phi_deg"] + a["dphi_deg"], dict(ls="--", lw=1)), (a["phi_deg"], dict(ls="-", lw=2.5))):
            reference(*ax.plot([np.radians(ang)] * 2, [lo, 1], color="k", **style))
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), fontsize=7)
    return {"eta": f"{v:g}"}


@reg.table("Table 4.2", header=["sample", "phi (deg)", "dphi (deg)", "eps_p", "eps_p, phi and dphi kept", "rms",
                                "thesis"])
def table4_2(c):
    """Plastic parameters refitted without and with added rattlers (w2env --reference; the initial fit's
    elasticity and loading normal phi + dphi kept), as changes from the initial fit

    eps_p >= 0 by definition, so a plastic strain opposite to the initial flow shows as phi turned by about 180
    deg; where the changed sample's plastic strain is within the noise of the elastic subtraction (eps_p near
    0, the column 'phi and dphi kept' near 0 or negative), phi is undetermined."""
    v, ref = c.refits()
    rows = []
    for kind, thesis_key in (("norattlers", "refit_no_rattlers"), ("addrattlers", "refit_more_rattlers")):
        if kind not in ref:
            continue
        _, a = read_w2env(ref[kind])
        p0, d0 = a["reference_phi_deg"], a["reference_dphi_deg"]
        dp = a["phi_deg"] - p0
        rows.append([f"{RATTLER_LABELS[kind + '_eta']}, eta = {v:g}", f"{p0:.1f} {'+-'[dp < 0]} {abs(dp):.1f}",
                     f"{d0:.1f} {'+-'[a['dphi_deg'] - d0 < 0]} {abs(a['dphi_deg'] - d0):.1f}", fmt(a["eps_p"]),
                     fmt(a["eps_p_fixed_flow"]), fmt(a["plastic_rms"]), VALUES[thesis_key]])
        tp = thesis_numbers(thesis_key)  # phi0, its change, dphi0, its change, eps_p (signs in the text)
        sign = -1 if kind == "norattlers" else 1
        c.headline(f"refit {RATTLER_LABELS[kind + '_eta']}: phi, dphi (deg), eps_p", ", ".join(rows[-1][1:4]),
                   "{" + thesis_key + "}",
                   verdict=worst(angle(dp, sign * tp[1], tol=3.0), versus(a["eps_p"], tp[4])))
    return rows


@reg.figure("Fig. 4.31", "Fig. 4.33", size=(10, 4.5))
def fig4_31(c, fig):
    """rattlers removed and added

    Normalized second-order work of the initial microstructure, without rattlers, and with free particles added in
    the pores larger than r_th = r_min/2. Thesis: the cone is {cone_without_rattlers} without rattlers and
    {cone_with_added_rattlers} with added ones."""
    rat = {}
    for kind in RATTLER_LABELS:
        for p in files(c.dir, f"envelope/{kind}*.h5"):
            v = number(f"{kind}{{}}.h5", p)
            if v is not None and os.path.basename(p).startswith(kind):
                rat.setdefault(v, {})[kind] = p
    rat = {v: k for v, k in rat.items() if len(k) > 1}
    c.need(list(rat), "envelope/norattlers_eta*.h5, addrattlers_eta*.h5 (erode, probe, w2env)")
    n = len(rat)
    for i, (v, k) in enumerate(sorted(rat.items())):
        sub = fig.add_subplot(1, n, i + 1, projection="polar")
        for kind, label in RATTLER_LABELS.items():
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
        w0 = cone_width(cones_of(*envelope(k["eta"]))) if "eta" in k else None
        for kind in ("norattlers_eta", "addrattlers_eta"):
            if kind in k:
                e, a = envelope(k[kind])
                w = cone_width(cones_of(e, a))
                wider = kind.startswith("no")
                c.headline(f"cone at eta = {v:g}, {kind.split('_')[0]}", cone_text(cones_of(e, a)),
                           "{cone_without_rattlers}" if wider else "{cone_with_added_rattlers}",
                           verdict=unknown("no initial envelope") if w0 is None else
                           unknown("no cone initially, none with added rattlers") if not wider and w0 == 0 == w else
                           holds(w > w0 if wider else w < w0, *[f"{w:.0f} deg of cone against {w0:.0f} initially"] * 2))


# ParaView pictures (pipelines/report/render.py, rendered by chapter4.mk into
# pictures/).

def _picture_eta(c):
    """The last stress ratio with both erode outputs (chapter4.mk's CH4_PIC_ETA)."""
    both = [number("eta{}.h5", p) for p in files(c.dir, "norattlers/eta*.h5")
            if os.path.exists(c.path("addrattlers", os.path.basename(p)))]
    return max(both) if both else None


@reg.picture("Fig. 4.12")
def fig4_12(c):
    """the particles by kinetic energy during the micro-analysed probe (ParaView)

    Particles coloured by their kinetic energy (log scale) at up to six states of the probe of micro/ (first, last
    and evenly spaced saved states, time from the state before the probe), those with E_c above
    E_c* = 1e-8 J opaque (their count in each title), the others transparent. ParaView: micro/chains.xmf, colour by
    kinetic_energy (log), Threshold kinetic_energy >= 1e-8. Thesis: at eta = 0.45, theta = 210.5 deg a local
    burst of kinetic energy that spreads to the whole sample."""
    c.need([p for p in [c.path("micro", "chains.h5")] if os.path.exists(p)], "micro/chains.h5 (probe, chains)")
    return c.rendered("pictures/fig4_12.png", "render.py kinetic")


@reg.picture("Fig. 4.30")
def fig4_30(c):
    """the rattlers removed (ParaView)

    The state at eta = {eta} (a) with its {removed} rattlers (Z_c = 0, walls included: what erode --remove-rattlers
    removes) in white, the others coloured by Z_c, and the sample without them (b, coloured by radius).
    ParaView: chains/eta<v>.xmf, colour by coordination; norattlers/eta<v>.xmf. Thesis: 3,480 of 10,000
    particles removed at eta = 0.45."""
    e = _picture_eta(c)
    c.need([c.path(f"norattlers/eta{e:g}.h5")] if e is not None else [], "norattlers/eta*.h5 (erode)")
    with h5py.File(c.path(f"norattlers/eta{e:g}.h5"), "r") as f:
        removed = int(f.attrs["removed"])
    with h5py.File(c.path(f"chains/eta{e:g}.h5"), "r") as f:
        rattlers = int(np.sum(f["particles/coordination"][()] == 0))
        n = int(f.attrs["particle_count"])
    if rattlers != removed:  # the white particles must be the removed ones
        raise ValueError(f"eta {e:g}: {rattlers} particles with Z_c = 0 but erode removed {removed}")
    png = c.rendered("pictures/fig4_30.png", "render.py rattlers")
    return png, {"eta": f"{e:g}", "removed": f"{removed} of {n}"}


@reg.picture("Fig. 4.32")
def fig4_32(c):
    """the rattlers added (ParaView)

    The state at eta = {eta} (a) with its rattlers (Z_c = 0) in white, and the sample with the {added} particles
    erode --add-rattlers put in its voids (b, blue: ids above the input's largest). ParaView: chains/eta<v>.xmf;
    addrattlers/eta<v>.xmf, Threshold id. Thesis: 12,805 particles added to 10,000 at eta = 0.45."""
    e = _picture_eta(c)
    c.need([c.path(f"addrattlers/eta{e:g}.h5")] if e is not None else [], "addrattlers/eta*.h5 (erode)")
    with h5py.File(c.path(f"addrattlers/eta{e:g}.h5"), "r") as f:
        added, n = int(f.attrs["added"]), len(f["particles/id"])
    png = c.rendered("pictures/fig4_32.png", "render.py added")
    return png, {"eta": f"{e:g}", "added": f"{added} (of {n} after)"}
