"""Thesis chapter 4 (directional analyses, second-order work, micro-analysis,
elasto-plastic fit, rattlers) from the files of pipelines/chapter4.mk."""
import math
import os
from functools import cached_property

import h5py
import numpy as np

from common import (cone_text, envelope_rows, eta_of, find, fmt, last, polar_envelopes, psd_axes, strain_stress,
                    triaxial_axes)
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


@reg.figure("Fig. 4.9")
def fig4_9(c, fig):
    """contacts close to sliding after a probe

    Fraction of contacts with sliding index I_p > 0.9 (eq. 4.6) after each probe relative to before (dots:
    directions; red: mean) against the increment magnitude. Thesis: large increments release the near-sliding
    contacts."""
    c.need([p for _, p in c.sweep], "probe/sweep_m*/ (probe)")
    ax = fig.add_subplot(1, 1, 1)
    eta = c.sweep_eta
    base = sliding_fraction(c.path("stable", f"eta{eta}.h5"))
    groups = [(m, files(c.dir, f"probe/{os.path.basename(p)[:-3]}/theta*.h5")) for m, p in c.sweep]
    groups.append((None, files(c.dir, f"probe/eta{eta}/theta*.h5")))
    for m, ps in groups:
        if not ps:
            continue
        if m is None:
            with h5py.File(ps[0], "r") as f:
                mag = attr(f, "magnitude") or 5e3
        else:
            mag = m
        fr = [sliding_fraction(p) / base for p in ps]
        ax.plot([mag / 1e3] * len(fr), fr, "k.", alpha=0.4)
        ax.plot(mag / 1e3, np.nanmean(fr), "ro")
    ax.set_xlabel(r"$\|d\sigma\|$ (kPa)"), ax.set_ylabel(r"remaining fraction of contacts with $I_p > 0.9$")


@reg.figure("Fig. 4.13")
def fig4_13(c, fig):
    """kinetic energy during the micro-analysed probe

    Mean kinetic energy per particle during the probe (theta = CH4_MICRO_THETA, thesis {micro_theta} at eta =
    {micro_eta}): an unstable direction shows a burst that grows instead of decaying (threshold E_c* =
    {burst_energy} in the thesis)."""
    micro = c.path("micro", "probe.h5")
    c.need([micro] if os.path.exists(micro) else [], "micro/probe.h5 (probe)")
    h, a = history(micro)
    with h5py.File(micro, "r") as f:
        n = attr(f, "particle_count") or len(f["particles/radius"])
    ax = fig.add_subplot(1, 1, 1)
    ax.semilogy(h["time"] - h["time"][0], h["kinetic_energy"] / n)
    ax.set_xlabel("t (s) since the probe started"), ax.set_ylabel("mean kinetic energy per particle (J)")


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
