"""The figures and headline tables of thesis chapters 3, 4 and 5, drawn from
the pipeline outputs (file layout: pipelines/chapter{3,4,5}.mk)."""
import math
import os

import h5py
import numpy as np

from h5util import attr, cone, cones_of, dataset, envelope, files, history, number, run_attr, sorted_by

RHO_F, G = 1000.0, 9.81  # eq. 3.17


def fmt(v, spec=".3g"):
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def strain_stress(path):
    """Root strain and stress (3 x 3) of a state file."""
    with h5py.File(path, "r") as f:
        return np.asarray(f.attrs["strain"], float).reshape(3, 3), np.asarray(f.attrs["stress"], float).reshape(3, 3)


def eta_of(stress):
    s = np.diag(stress)
    p = s.mean()
    dev = stress - p * np.eye(3)
    return math.sqrt(1.5 * np.sum(dev * dev)) / p


def mean_radius(path):
    with h5py.File(path, "r") as f:
        return float(np.mean(f["particles/radius"][()]))


def last(h, key):
    v = h.get(key)
    return float(v[-1]) if v is not None and len(v) else None


def find(f, *words):
    """First dataset whose path contains all words (for outputs whose
    optional datasets are named by their tool)."""
    hits = []
    f.visititems(lambda n, o: hits.append(n) if isinstance(o, h5py.Dataset) and all(w in n for w in words) else None)
    return sorted(hits, key=len)[0] if hits else None


def triaxial_axes(fig, runs, marks=()):
    """eta and eps_v against eps_zz (Fig. 3.2, 4.2, 5.18); runs: (label, path)."""
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for label, path in runs:
        h, _ = history(path)
        with h5py.File(path, "r") as f:
            t0 = run_attr(f, "axial_start_time", 0.0)
        ezz, keep = h["strain_zz"], h["time"] >= t0  # the axial stage only
        a1.plot(100 * ezz[keep], h["eta"][keep], label=label)
        a2.plot(100 * ezz[keep], 100 * h["strain_v"][keep], label=label)
    for path in marks:
        eps, sig = strain_stress(path)
        a1.plot(100 * eps[2, 2], eta_of(sig), "kD", ms=5)
    a1.set_xlabel(r"$\varepsilon_{zz}$ (%)"), a1.set_ylabel(r"$\eta = q/p$")
    a2.set_xlabel(r"$\varepsilon_{zz}$ (%)"), a2.set_ylabel(r"$\varepsilon_v$ (%), contraction > 0")
    if len(runs) > 1:
        a1.legend()
    fig.tight_layout()


def polar_envelopes(fig, curves, title=None):
    """Normalized W2 against theta (Fig. 4.3, 4.7, 4.31, 5.19, 5.26); W2 = 0
    dashed red. The radius is W2_normalized + 1 so that negative values show."""
    ax = fig.add_subplot(1, 1, 1, projection="polar")
    lo = 0.0
    for label, path in curves:
        e, _ = envelope(path)
        t, w = np.asarray(e["theta"]), np.asarray(e["w2_normalized"])
        o = np.argsort(t)
        t, w = np.append(t[o], t[o][0]), np.append(w[o], w[o][0])
        ax.plot(np.radians(t), w, marker=".", label=label)
        lo = min(lo, float(w.min()))
    ring = np.linspace(0, 2 * np.pi, 200)
    ax.plot(ring, np.zeros_like(ring), "r--", lw=1)
    ax.set_rorigin(min(-1.0, lo - 0.2))
    ax.set_title(title or r"$W_2 / (\|d\sigma\| \|d\varepsilon\|)$ against $\theta$", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=8)


def cone_text(ranges):
    return ", ".join(f"{lo:.4g}-{hi:.4g} deg" for lo, hi in ranges) if ranges else "none"


def envelope_rows(paths, label):
    rows, first = [], None
    for v, path in paths:
        e, a = envelope(path)
        r = cones_of(e, a)
        if r and first is None:
            first = (v, r)
        rows.append([label(v), fmt(float(np.min(e["w2_normalized"]))), cone_text(r),
                     fmt(a.get("unstable")), fmt(a.get("E_h")), fmt(a.get("E_v")), fmt(a.get("nu"))])
    return rows, first


# ---------------------------------------------------------------- chapter 3

def chapter3(r):
    d = r.dir
    samples = sorted_by(files(d, "triaxial_e*.h5"), "triaxial_e{}.h5")
    runs = [(f"e = {number('triaxial_e{}.h5', p):g} (e0 {fmt(attr(h5py.File(p, 'r'), 'void_ratio'), '.3f')})", p) for p in samples]
    r.figure("fig3_2", "Fig. 3.2: drained triaxial response of the three samples",
             "Stress ratio (left) and volumetric strain (right) against axial strain for the samples "
             "densified to the void ratios of the scale (thesis: 0.8, 0.7, 0.6 = loose, medium, dense; "
             "sigma_0 = 100 kPa, 20 % axial strain). The dense sample dilates after a peak; the loose one contracts.",
             [(samples, "triaxial_e*.h5 (gen-sample, triaxial)")], lambda fig: triaxial_axes(fig, runs), size=(9, 3.6))
    rows = []
    for p in samples:
        e = number("triaxial_e{}.h5", p)
        h, _ = history(p)
        with h5py.File(os.path.join(d, f"sample_e{e:g}.h5"), "r") as f:
            e0 = attr(f, "void_ratio")
        rows.append([f"{e:g}", fmt(e0, ".3f"), fmt(float(np.max(h["eta"])), ".3f"), fmt(last(h, "void_ratio"), ".3f")])
    r.table("Samples (thesis: void ratios 0.8, 0.7, 0.6)", ["target e", "e after preparation", "peak eta", "e at the end"], rows)

    # force chains against strain (Fig. 3.6) and the radius pdf (Fig. 3.7)
    chains = files(d, "chains/e*_strain*.h5")
    def per_sample(paths):
        out = {}
        for p in paths:
            b = os.path.basename(p)[1:-3]
            e, s = b.split("_strain")
            out.setdefault(float(e), []).append((float(s), p))
        return {k: sorted(v) for k, v in sorted(out.items())}
    def draw_chains(fig):
        keys = [("chained_fraction", "chained fraction"), ("chain_count", "number of chains"), ("mean_chain_length", "mean chain length")]
        for i, (k, lab) in enumerate(keys):
            ax = fig.add_subplot(1, 3, i + 1)
            for e, series in per_sample(chains).items():
                ax.plot([100 * s for s, _ in series], [attr(h5py.File(p, "r"), k) for _, p in series], "o-", label=f"e = {e:g}")
            ax.set_xlabel(r"$|\varepsilon_{zz}|$ (%)"), ax.set_ylabel(lab)
        ax.legend(fontsize=8)
        fig.tight_layout()
    r.figure("fig3_6", "Fig. 3.6: force chains against axial strain",
             "Fraction of chained particles (a), number of force chains (b) and mean chain length (c) for the "
             "three samples (Peters et al. 2005 with sigma1_min/<sigma1> = 1, theta_max = 45 deg, L_min = 3). "
             "Thesis: 23-31 % of the particles are chained.",
             [(chains, "chains/*.h5 (chains)")], draw_chains, size=(11, 3.4))
    crow = []
    for e, series in per_sample(chains).items():
        crow.append([f"{e:g}"] + [fmt(100 * attr(h5py.File(p, "r"), "chained_fraction"), ".1f") for _, p in series])
    if chains:
        strains = [f"{100 * s:g} %" for s, _ in next(iter(per_sample(chains).values()))]
        r.table("Chained fraction, % (thesis: 23-31 %)", ["sample e"] + strains, crow)

    dense = samples[0] if samples else None  # the lowest void ratio
    dense_e = number("triaxial_e{}.h5", dense) if dense else None
    first_strain = None
    if dense:
        st = sorted_by(files(d, f"states/e{dense_e:g}_strain*.h5"), "_strain{}.h5")
        first_strain = st[0] if st else None
    dchain = os.path.join(d, "chains", os.path.basename(first_strain)) if first_strain else None
    def draw_pdf(fig):
        with h5py.File(dchain, "r") as f:
            chained = f["particles/chained"][()].astype(bool)
        with h5py.File(first_strain, "r") as f:
            rad = f["particles/radius"][()]
        rm = rad.mean()
        bins = np.linspace(rad.min() / rm, rad.max() / rm, 12)
        ax = fig.add_subplot(1, 1, 1)
        ax.hist(rad / rm, bins=bins, density=True, histtype="step", label="all particles")
        ax.hist(rad[chained] / rm, bins=bins, density=True, histtype="step", label="chained particles")
        ax.set_xlabel(r"$r / r_{mean}$"), ax.set_ylabel("probability density"), ax.legend()
    r.figure("fig3_7", "Fig. 3.7: probability density by radius, chained and all particles",
             "Dense sample in the isotropic state: large particles are over-represented among the chained ones.",
             [([dchain] if dchain and os.path.exists(dchain) else [], "chains of the dense isotropic state")], draw_pdf)

    # autocorrelation (Fig. 3.10-3.11)
    ac = files(d, "autocorr/*_chained.h5")
    def draw_ac(fig):
        ax = fig.add_subplot(1, 2, 1)
        for p in sorted(files(d, f"autocorr/e{dense_e:g}_strain*_chained.h5"))[:2]:
            with h5py.File(p, "r") as f:
                for axis in "xyz":
                    if f"axis_{axis}/h" in f:
                        ax.plot(f[f"axis_{axis}/h"][()] / r_mean_dense, f[f"axis_{axis}/c_normalized"][()],
                                label=f"{os.path.basename(p).split('_')[1]} {axis}")
        ax.set_xlabel(r"$h / r_{mean}$"), ax.set_ylabel(r"$\tilde C(h)$"), ax.legend(fontsize=7)
        ax = fig.add_subplot(1, 2, 2)
        series = sorted((number("_strain{}_", p), p) for p in files(d, f"autocorr/e{dense_e:g}_strain*_chained.h5"))
        for axis in "xyz":
            vals = []
            for _, p in series:
                with h5py.File(p, "r") as f:  # L' of eq. 3.12 when autocorr gives it, else L of eq. 3.5
                    vals.append((attr(f, f"Lp_{axis}") or attr(f, f"L_{axis}")) / r_mean_dense)
            ax.plot([100 * s for s, _ in series], vals, "o-", label=f"L'_{axis}")
        ax.set_xlabel(r"$|\varepsilon_{zz}|$ (%)"), ax.set_ylabel(r"$L' / r_{mean}$"), ax.legend()
        fig.tight_layout()
    r_mean_dense = mean_radius(first_strain) if first_strain else 1.0
    r.figure("fig3_10", "Fig. 3.10-3.11: autocorrelation of the chained phase, dense sample",
             "Normalized two-point autocorrelation (eq. 3.4) along x, y, z at the first strains (left) and the lengths "
             "L' = 2 pi^(1/3) L of eq. 3.12 (L the fit of eq. 3.5) against strain (right), in mean radii. Thesis: L' about (3, 3, 4) r_mean at critical "
             "state, the z length growing with the load-induced anisotropy.",
             [(ac, "autocorr/*_chained.h5 (autocorr)")], draw_ac, size=(10, 3.6))
    lrow = []
    for p in sorted(ac):
        with h5py.File(p, "r") as f:
            rm = r_mean_dense
            lp = [attr(f, k) for k in ("Lp_x", "Lp_y", "Lp_z")]
            lrow.append([os.path.basename(p)[:-3]] + [fmt(attr(f, f"L_{a}") / rm, ".2f") for a in "xyz"]
                        + [fmt(v / rm if v is not None else None, ".2f") for v in lp] + [fmt(attr(f, "volume_fraction"), ".3f")])
    r.table("Autocorrelation lengths / r_mean (thesis L' about (3, 3, 4) at critical state)",
            ["state_phase", "L_x", "L_y", "L_z", "L'_x", "L'_y", "L'_z", "volume fraction"], lrow)

    # pore network (Fig. 3.14)
    nets = files(d, "porenet/*.h5")
    def draw_pores(fig):
        ax = fig.add_subplot(1, 1, 1)
        net = os.path.join(d, "porenet", os.path.basename(first_strain))
        with h5py.File(net, "r") as f:
            pr, cr = f["pores/radius"][()] / r_mean_dense, f["constrictions/radius"][()] / r_mean_dense
            grains = {k: f[f"pdf/{k}"][()] for k in ("grain", "non_chained_grain") if f"pdf/{k}" in f}
            edges = f["pdf/bin_edges"][()] if "pdf/bin_edges" in f else None
        b = np.linspace(0, max(pr.max(), cr.max()), 40)
        ax.hist(pr, bins=b, density=True, histtype="step", ls="--", label="pores")
        ax.hist(cr, bins=b, density=True, histtype="step", label="constrictions")
        for (k, v), ls in zip(grains.items(), (":", "-.")):  # porenet --chains (in r_mean)
            if edges is not None and len(edges) == len(v) + 1:
                ax.stairs(v, edges, ls=ls, label=k.replace("_", "-") + "s")
        ax.set_xlabel(r"$r / r_{mean}$"), ax.set_ylabel("probability density"), ax.legend()
    r.figure("fig3_14", "Fig. 3.14: pore and constriction radii, dense isotropic sample",
             "Probability densities of the inscribed pore radii (tetrahedra) and constriction radii (faces) of the "
             "weighted Delaunay triangulation in the central 0.8^3 core, and of the grain and non-chained grain radii. "
             "Thesis: constriction mode about 0.2-0.25 r_mean.",
             [(nets, "porenet/*.h5 (porenet)")], draw_pores)
    prow = []
    for p in nets:
        with h5py.File(p, "r") as f:
            cr = f["constrictions/radius"][()]
            pdf = (f["pdf/constriction"][()], f["pdf/bin_edges"][()]) if "pdf/constriction" in f and "pdf/bin_edges" in f else None
        st = os.path.join(d, "states", os.path.basename(p))
        rm = mean_radius(st) if os.path.exists(st) else float("nan")
        # porenet's own density (bins in r_mean) when present, else 40 bins
        hist, edges = pdf if pdf is not None and len(pdf[1]) == len(pdf[0]) + 1 else np.histogram(cr / rm, bins=40)
        k = int(np.argmax(hist))
        prow.append([os.path.basename(p)[:-3], fmt(0.5 * (edges[k] + edges[k + 1]), ".3f"), fmt(float(np.median(cr / rm)), ".3f")])
    r.table("Constriction radius / r_mean (thesis mode 0.2-0.25)", ["state", "mode", "median"], prow)

    # transport (Fig. 3.17, 3.22)
    tr = files(d, "transport/e*.h5")
    def draw_transport(fig):
        ax = fig.add_subplot(1, 1, 1)
        ax2 = ax.twinx()
        for p in sorted(files(d, f"transport/e{dense_e:g}_strain*.h5")):
            with h5py.File(p, "r") as f:
                rr = f["mean/radius"][()] / r_mean_dense
                l, = ax.plot(rr, f["mean/d_true"][()] / r_mean_dense, "-", label=os.path.basename(p)[:-3])
                ax2.plot(rr, f["mean/tortuosity"][()], "--", color=l.get_color())
        ax.set_xlabel(r"$r / r_{mean}$"), ax.set_ylabel(r"$\bar D^{true} / r_{mean}$ (solid)")
        ax2.set_ylabel(r"$\bar T$ (dashed)"), ax.legend(fontsize=7)
    r.figure("fig3_17", "Fig. 3.17: mean travel distance and tortuosity against particle radius",
             "Transport model of eq. 3.14-3.16 in a linear pressure field along the flow direction, dense sample at each "
             "strain: D_true (solid) and tortuosity (dashed). Travel distances fall to zero above the largest constrictions.",
             [(tr, "transport/*.h5 (porenet, transport)")], draw_transport)

    seeps = sorted_by(files(d, "seep/oneway_I*.h5"), "oneway_I{}.h5")
    def draw_profile(fig):
        ax = fig.add_subplot(1, 1, 1)
        for p in seeps:
            with h5py.File(p, "r") as f:
                if "flow/profile/mean" in f:  # seep's slab averages along the flow
                    x, m, s = (f[f"flow/profile/{k}"][()] for k in ("position", "mean", "stddev"))
                    lin, p0 = f["flow/profile/linear"][()], attr(f, "upstream_pressure") or float(np.max(f["flow/profile/linear"][()]))
                    ax.errorbar((x - x.min()) / (x.max() - x.min()), (m - lin) / p0, yerr=s / p0, capsize=2,
                                label=f"I = {number('oneway_I{}.h5', p):g}")
                    continue
                pp, c = f["flow/pore_pressure"][()], f["flow/pore_center"][()]
            axis = {"x": 0, "y": 1, "z": 2}.get(os.environ.get("CH3_FLOW_DIRECTION", "x"), 0)
            x = c[:, axis]
            x0, x1 = x.min(), x.max()
            p0 = pp.max()
            lin = p0 * (1 - (x - x0) / (x1 - x0))
            b = np.linspace(x0, x1, 21)
            k = np.digitize(x, b) - 1
            m = [np.mean((pp - lin)[k == i]) / p0 if np.any(k == i) else np.nan for i in range(20)]
            s = [np.std((pp - lin)[k == i]) / p0 if np.any(k == i) else np.nan for i in range(20)]
            ax.errorbar((0.5 * (b[:-1] + b[1:]) - x0) / (x1 - x0), m, yerr=s, capsize=2,
                        label=f"I = {number('oneway_I{}.h5', p):g}")
        for v in (0.2, 0.8):
            ax.axvline(v, ls="--", color="k", lw=0.8)
        ax.set_xlabel(r"$x / \ell_x$"), ax.set_ylabel(r"$(\bar p(x) - p_{macro}) / p_0$"), ax.legend()
    r.figure("fig3_23", "Fig. 3.23: pore pressure against the linear profile",
             "Slice-averaged PFV pore pressure minus the linear p0 (1 - x/l_x), normalized by p0, with standard deviations; "
             "dashed lines at 0.2 and 0.8 l_x. Thesis: the profile is close to linear in the core.",
             [(seeps, "seep/oneway_I*.h5 (seep)")], draw_profile)
    pfv = sorted_by(files(d, "transport/pfv_I*.h5"), "pfv_I{}.h5")
    coupled = sorted_by(files(d, "seep/coupled_I*.h5"), "coupled_I{}.h5")
    def draw_compare(fig):
        ax = fig.add_subplot(1, 1, 1)
        lin = os.path.join(d, "transport", os.path.basename(first_strain))
        for p, style, lab in [(lin, "k--", "linear pressure")] + [(p, ":", f"PFV pressure, I = {number('pfv_I{}.h5', p):g}") for p in pfv]:
            if os.path.exists(p):
                with h5py.File(p, "r") as f:
                    ax.plot(f["mean/radius"][()] / r_mean_dense, f["mean/d_short"][()] / r_mean_dense, style, label=lab)
        for p in coupled:
            with h5py.File(p, "r") as f:
                ds, rr = ("tracking/d_short", "tracking/radius") if "tracking/d_short" in f else (find(f, "d_short"), find(f, "radius"))
                if ds and rr and f[ds].shape == f[rr].shape:
                    ax.plot(f[rr][()] / r_mean_dense, f[ds][()] / r_mean_dense, ".", ms=2,
                            label=f"DEM-PFV, I = {number('coupled_I{}.h5', p):g}")
        ax.set_xlabel(r"$r / r_{mean}$"), ax.set_ylabel(r"$D^{short} / r_{mean}$"), ax.legend(fontsize=7)
    r.figure("fig3_22", "Fig. 3.21-3.22: transport predicted and measured",
             "Shortest travel distance against radius: the transport model with the linear pressure map (dashed) and with "
             "the PFV pressure map (dotted), and the particle displacements measured in the coupled DEM-PFV runs (dots). "
             "Thesis: the smallest particles travel up to about 45 r_mean.",
             [(pfv + coupled, "transport/pfv_I*.h5 or seep/coupled_I*.h5 (seep, transport)")], draw_compare)
    def draw_clog(fig):
        ax = fig.add_subplot(1, 1, 1)
        for p in coupled:
            with h5py.File(p, "r") as f:
                t = f["history/time"][()] - f["history/time"][0] if "history/time" in f else None
                for w, ls in (("transportable", "-"), ("clogged", "--")):
                    k = find(f, w)
                    if k is not None and t is not None and len(f[k]) == len(t):
                        ax.plot(t, f[k][()], ls, label=f"{w}, I = {number('coupled_I{}.h5', p):g}")
        ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("particles"), ax.legend(fontsize=7)
    # headline numbers against the thesis values
    head = [["void ratios after preparation", ", ".join(fmt(row[1], "") for row in rows), "0.8, 0.7, 0.6"]]
    fr = [attr(h5py.File(p, "r"), "chained_fraction") for p in chains]
    if fr:
        head.append(["chained fraction, all states", f"{100 * min(fr):.1f}-{100 * max(fr):.1f} %", "23-31 %"])
    if dense is not None:
        last_ac = sorted_by(files(d, f"autocorr/e{dense_e:g}_strain*_chained.h5"), "_strain{}_")
        if last_ac:
            with h5py.File(last_ac[-1], "r") as f:
                lp = [(attr(f, f"Lp_{a}") or float("nan")) / r_mean_dense for a in "xyz"]
            head.append([f"L' / r_mean, dense, {os.path.basename(last_ac[-1]).split('_')[1]}, chained",
                         "(" + ", ".join(fmt(v, ".2f") for v in lp) + ")", "about (3, 3, 4) at critical state"])
    if prow:
        dense_rows = [row for row in prow if dense is not None and row[0] == os.path.basename(first_strain)[:-3]]
        for row in dense_rows:
            head.append([f"constriction mode / r_mean, {row[0]}", row[1], "0.2-0.25"])
    r.table("Headline numbers", ["quantity", "this run", "thesis"], head)

    r.figure("fig3_20", "Fig. 3.20: transportable and clogged particles against time",
             "Particles with Z_c < 3 (solid) and Z_c = 3 (dashed) during the coupled runs. Thesis: after about 0.8 s most "
             "initially transportable particles are blocked (filtration is faster at higher gradient).",
             [(coupled, "seep/coupled_I*.h5 (seep)")], draw_clog)


# ---------------------------------------------------------------- chapter 4

def chapter4(r):
    d = r.dir
    tri = r.path("triaxial.h5")
    stable = sorted_by(files(d, "stable/eta*.h5"), "eta{}.h5")
    have_tri = [tri] if os.path.exists(tri) else []
    r.figure("fig4_2", "Fig. 4.2: drained triaxial test of the loose sample",
             "Stress ratio (left) and volumetric strain (right) against axial strain, sigma_0 = 100 kPa (thesis: 10,000 "
             "spheres, r_max = 3.5 r_min, e about 0.73, 0.01 /s to 6 %); diamonds: the stabilized states of the "
             "stability analysis.", [(have_tri, "triaxial.h5 (gen-sample, triaxial)")],
             lambda fig: triaxial_axes(fig, [("loose sample", tri)], stable), size=(9, 3.6))
    if have_tri:
        h, _ = history(tri)
        with h5py.File(r.path("sample.h5"), "r") as f:
            e0 = attr(f, "void_ratio")
        head = [["void ratio of the sample (20 kPa)", fmt(e0, ".3f"), "about 0.73"],
                ["peak stress ratio eta", fmt(float(np.max(h["eta"])), ".3f"), ""]]
    else:
        head = []
    rows = []
    for p in stable:
        v = number("eta{}.h5", p)
        hs, a = history(p)
        with h5py.File(p, "r") as f:
            funb, dv = run_attr(f, "funb"), run_attr(f, "delayed_strain_v")
            sig = np.asarray(f.attrs["stress"]).reshape(3, 3)
        rat = last(hs, "rattler_fraction")
        ch = r.path("chains", os.path.basename(p))
        cf = sf = None
        if os.path.exists(ch):
            with h5py.File(ch, "r") as f:
                cf, sf = attr(f, "chained_fraction"), attr(f, "sliding_fraction_0_9")
                rat = attr(f, "rattler_fraction", rat)
        rows.append([f"{v:g}", fmt(eta_of(sig), ".3f"), fmt(a.get("void_ratio"), ".4f"), fmt(funb, ".1e"), fmt(dv, ".2e"),
                     fmt(100 * rat if rat is not None else None, ".1f"), fmt(100 * cf if cf is not None else None, ".1f"),
                     fmt(100 * sf if sf is not None else None, ".1f")])
    r.table("Stabilized states (thesis: about 35 % rattlers in the loose sample)",
            ["eta", "eta reached", "void ratio", "F_unb", "delayed eps_v", "rattlers %", "chained %", "I_p > 0.9 %"], rows)

    envs = [(number("eta{}.h5", p), p) for p in sorted_by(files(d, "envelope/eta*.h5"), "eta{}.h5")]
    r.figure("fig4_3", "Fig. 4.3: circular second-order work for every state",
             "Normalized second-order work W2/(|d sigma| |d eps|) of the stress probes of |d sigma| = 5 kPa in Rendulic's "
             "plane (theta = 0 along sqrt(2) sigma_xx, 90 deg along sigma_zz), one curve per stress ratio; red dashed: "
             "W2 = 0. Thesis: the first instability cone appears at eta about 0.45, near theta = 210-235 deg.",
             [([p for _, p in envs], "envelope/eta*.h5 (probe, w2env)")],
             lambda fig: polar_envelopes(fig, [(f"eta = {v:g}", p) for v, p in envs]), size=(6.4, 5))
    erow, first = envelope_rows(envs, lambda v: f"{v:g}")
    r.table("Directional analyses", ["eta", "min W2 normalized", "cone (W2 < 0)", "unstable", "E_h (Pa)", "E_v (Pa)", "nu"], erow)
    if envs:
        head.append(["first eta with a cone", fmt(first[0], "g") if first else "none", "0.45"])
        head.append(["cone range at that eta", cone_text(first[1]) if first else "none", "about 210-235 deg"])

    sweep = [(number("sweep_m{}.h5", p), p) for p in sorted_by(files(d, "envelope/sweep_m*.h5"), "sweep_m{}.h5")]
    main_env = [p for v, p in envs if v is not None and p.endswith(f"eta{_sweep_eta(d)}.h5")]
    def draw_sweep(fig):
        curves = [(f"|d sigma| = {m / 1e3:g} kPa", p) for m, p in sweep]
        for p in main_env:
            _, a = envelope(p)
            curves.append((f"|d sigma| = {(a.get('magnitude') or 5e3) / 1e3:g} kPa", p))
        polar_envelopes(fig, curves)
    r.figure("fig4_7", "Fig. 4.7: probe-size sweep at eta = 0.45",
             "Normalized second-order work for several stress increment magnitudes at one state (thesis: "
             "{0.5, 1, 2.5, 5, 7, 10} kPa; the cone widens with the magnitude).",
             [([p for _, p in sweep], "envelope/sweep_m*.h5 (probe, w2env)")], draw_sweep, size=(6.4, 5))

    # sliding index fraction after probes against magnitude (Fig. 4.9)
    def sliding_fraction(path):
        with h5py.File(path, "r") as f:
            ip = dataset(f, "contacts/sliding_index")
        return float(np.mean(ip > 0.9)) if ip is not None and len(ip) else float("nan")
    def draw_sliding(fig):
        ax = fig.add_subplot(1, 1, 1)
        eta = _sweep_eta(d)
        base = sliding_fraction(r.path("stable", f"eta{eta}.h5"))
        groups = [(m, files(d, f"probe/{os.path.basename(p)[:-3]}/theta*.h5")) for m, p in sweep]
        groups.append((None, files(d, f"probe/eta{eta}/theta*.h5")))
        for m, ps in groups:
            if not ps:
                continue
            mag = m if m is not None else (attr(h5py.File(ps[0], "r"), "magnitude") or 5e3)
            fr = [sliding_fraction(p) / base for p in ps]
            ax.plot([mag / 1e3] * len(fr), fr, "k.", alpha=0.4)
            ax.plot(mag / 1e3, np.nanmean(fr), "ro")
        ax.set_xlabel(r"$\|d\sigma\|$ (kPa)"), ax.set_ylabel(r"remaining fraction of contacts with $I_p > 0.9$")
    r.figure("fig4_9", "Fig. 4.9: contacts close to sliding after a probe",
             "Fraction of contacts with sliding index I_p > 0.9 (eq. 4.6) after each probe relative to before (dots: "
             "directions; red: mean) against the increment magnitude. Thesis: large increments release the near-sliding "
             "contacts.", [([p for _, p in sweep], "probe/sweep_m*/ (probe)")], draw_sliding)

    # incremental strain response (Fig. 4.20)
    def draw_strain(fig):
        ax = fig.add_subplot(1, 1, 1)
        for v, env in envs:
            e, _a = envelope(env)
            if "strain_rendulic" in e:  # w2env's (sqrt(2) d eps_xx, d eps_zz), ascending theta
                pts = [tuple(p) for p in e["strain_rendulic"]]
                pts.append(pts[0])
                ax.plot(*zip(*pts), ".-", label=f"eta = {v:g}")
                continue
            ps = files(d, f"probe/eta{v:g}/theta*.h5")
            e0, _s = strain_stress(r.path("stable", f"eta{v:g}.h5"))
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
    r.figure("fig4_20", "Fig. 4.20: incremental strain response envelopes",
             "Strain increments in the axisymmetric plane for the probes of each state (circle of stress probes in "
             "Rendulic's plane). Thesis: the envelope elongates in the unstable directions as eta grows.",
             [([p for _, p in envs], "probe/eta*/ (probe)")], draw_strain)

    # elasto-plastic fit (Fig. 4.21-4.24)
    fit = [(v, p) for v, p in envs if envelope(p)[1].get("E_h") is not None]
    r.table("Elasto-plastic fit (eq. 4.10-4.11, 4.18) from the elastic probes",
            ["eta", "E_h (MPa)", "E_v (MPa)", "nu", "phi (deg)", "dphi (deg)", "eps_p"],
            [[f"{v:g}"] + [fmt(a.get(k) / 1e6 if a.get(k) is not None else None) for k in ("E_h", "E_v")]
             + [fmt(a.get(k)) for k in ("nu", "phi_deg", "dphi_deg", "eps_p")] for v, p in fit for a in [envelope(p)[1]]])

    model = [(v, p) for v, p in envs if "model_theta" in envelope(p)[0]]
    def draw_model(fig):
        ax = fig.add_subplot(1, 1, 1)
        for v, p in model:
            e, _ = envelope(p)
            l, = ax.plot(e["model_theta"], e["model_w2_normalized"], "-", label=f"eq. 4.23, eta = {v:g}")
            ax.plot(e["theta"], e["w2_normalized"], "o", color=l.get_color(), label=f"probes, eta = {v:g}")
        ax.axhline(0, color="r", ls="--", lw=1)
        ax.set_xlabel(r"$\theta$ (deg)"), ax.set_ylabel("normalized $W_2$"), ax.legend(fontsize=7)
    r.figure("fig4_24", "Fig. 4.24: analytical and numerical second-order work",
             "Normalized W2 of the fitted non-associated elasto-plastic model (eq. 4.23-4.24, from the elastic probes and the "
             "fit of E_h, E_v, nu, phi, dphi, eps_p) against the probes' values. Thesis: the model reproduces the cone.",
             [([p for _, p in model], "envelope/eta*.h5 with elastic probes (probe --friction 90, w2env --elastic)")], draw_model)

    # micro-analysis: kinetic energy burst and chain renewal (Fig. 4.13, 4.18)
    micro = r.path("micro", "probe.h5")
    def draw_ke(fig):
        h, a = history(micro)
        with h5py.File(micro, "r") as f:
            n = attr(f, "particle_count") or len(f["particles/radius"])
        ax = fig.add_subplot(1, 1, 1)
        ax.semilogy(h["time"] - h["time"][0], h["kinetic_energy"] / n)
        ax.set_xlabel("t (s) since the probe started"), ax.set_ylabel("mean kinetic energy per particle (J)")
    r.figure("fig4_13", "Fig. 4.13: kinetic energy during the micro-analysed probe",
             "Mean kinetic energy per particle during the probe (theta = CH4_MICRO_THETA, thesis 210.5 deg at eta = 0.45): "
             "an unstable direction shows a burst that grows instead of decaying (threshold E_c* = 1e-8 J in the thesis).",
             [([micro] if os.path.exists(micro) else [], "micro/probe.h5 (probe)")], draw_ke)
    mchains = r.path("micro", "chains.h5")
    def draw_renewal(fig):
        with h5py.File(mchains, "r") as f:
            keys = [find(f, w) for w in ("born", "died", "n_cc", "n_nc", "n_nn")]
            ax = fig.add_subplot(1, 1, 1)
            for k in keys:
                if k is not None:
                    ax.plot(f[k][()], "o-", label=k)
        ax.set_xlabel("state index (initial, saved states, final)"), ax.set_ylabel("count"), ax.legend(fontsize=7)
    r.figure("fig4_18", "Fig. 4.14 and 4.18: force chain renewal during the probe",
             "N_born and N_died against the first state and the contact populations N_cc, N_nc, N_nn over the saved states "
             "of the micro-analysed probe. Thesis: an unstable probe renews a large part of the chains.",
             [([mchains] if os.path.exists(mchains) else [], "micro/chains.h5 (probe, chains)")], draw_renewal)

    # rattlers removed / added (Fig. 4.31, 4.33)
    rat = {}
    for kind in ("eta", "norattlers_eta", "addrattlers_eta"):
        for p in files(d, f"envelope/{kind}*.h5"):
            v = number(f"{kind}{{}}.h5", p)
            if v is not None and os.path.basename(p).startswith(kind):
                rat.setdefault(v, {})[kind] = p
    rat = {v: k for v, k in rat.items() if len(k) > 1}
    def draw_rattlers(fig):
        n = len(rat)
        labels = {"eta": "initial", "norattlers_eta": "rattlers removed", "addrattlers_eta": "rattlers added"}
        for i, (v, k) in enumerate(sorted(rat.items())):
            sub = fig.add_subplot(1, n, i + 1, projection="polar")
            for kind in ("eta", "norattlers_eta", "addrattlers_eta"):
                if kind in k:
                    e, _ = envelope(k[kind])
                    t, w = np.asarray(e["theta"]), np.asarray(e["w2_normalized"])
                    o = np.argsort(t)
                    sub.plot(np.radians(np.append(t[o], t[o][0])), np.append(w[o], w[o][0]), ".-", label=labels[kind])
            ring = np.linspace(0, 2 * np.pi, 200)
            sub.plot(ring, np.zeros_like(ring), "r--", lw=1)
            sub.set_rorigin(-1.0)
            sub.set_title(f"eta = {v:g}", fontsize=10)
        sub.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=8)
    r.figure("fig4_31", "Fig. 4.31 and 4.33: rattlers removed and added",
             "Normalized second-order work of the initial microstructure, without rattlers, and with free particles added in "
             "the pores larger than r_th = r_min/2. Thesis: the cone widens without rattlers and narrows with added ones.",
             [(list(rat), "envelope/norattlers_eta*.h5, addrattlers_eta*.h5 (erode, probe, w2env)")], draw_rattlers, size=(10, 4.5))
    for v, k in sorted(rat.items()):
        for kind in ("norattlers_eta", "addrattlers_eta"):
            if kind in k:
                e, a = envelope(k[kind])
                head.append([f"cone at eta = {v:g}, {kind.split('_')[0]}", cone_text(cones_of(e, a)),
                             "wider" if kind.startswith("no") else "narrower"])
    r.table("Headline numbers", ["quantity", "this run", "thesis"], head)


def _sweep_eta(d):
    p = os.path.join(d, ".params", "CH4_SWEEP_ETA.param")
    return open(p).read().strip() if os.path.exists(p) else "0.45"


# ---------------------------------------------------------------- chapter 5

FLOW_THETA = {"x": 0.0, "z": 90.0, "-x": 180.0, "-z": 270.0}  # the (e_x, e_z) plane of transport --sweep


def sweep_bound(path):
    """transport --sweep output: theta (deg), mean D_short / r_mean of its
    first radius per direction, that radius / r_mean."""
    with h5py.File(path, "r") as f:
        rm = float(attr(f, "r_mean"))
        return (np.asarray(f["sweep/theta"][()], float), np.asarray(f["sweep/d_short"][()], float)[:, 0] / rm,
                float(f["mean/radius_over_rmean"][0]), rm)


def effective_short(path):
    """Mean of seep's tracked D_short (eq. 3.18) over the particles present
    at the start of a coupled run (None when the file has no /tracking), and
    the flow's duration (s; None without /run seep_start_time)."""
    with h5py.File(path, "r") as f:
        v = dataset(f, "tracking/d_short")
        t0, t = run_attr(f, "seep_start_time"), attr(f, "time")
    dur = float(t) - float(t0) if t0 is not None and t is not None else None
    return (float(np.mean(v)) if v is not None and len(v) else None), dur


def ratio(v):
    lo, hi = float(np.min(v)), float(np.max(v))
    return hi / lo if lo > 0 else float("nan")


def transport_sweep(r, d, g, head):
    """Fig. 5.25: bounds of the shortest mean travel distance against the flow
    direction, with the coupled runs' effective values as points."""
    etas = sorted({number("eta{}_all.h5", p) for p in files(d, "sweep/eta*_all.h5")} &
                  {number("eta{}_nonfree.h5", p) for p in files(d, "sweep/eta*_nonfree.h5")})
    data = {e: (sweep_bound(os.path.join(d, "sweep", f"eta{e:g}_all.h5")),
                sweep_bound(os.path.join(d, "sweep", f"eta{e:g}_nonfree.h5"))) for e in etas}
    points, absent, durations = {}, [], set()  # eta -> [(theta, D / r_mean, I, direction)]
    for e in etas:
        rm = data[e][0][3]
        have = set()
        for p in files(g, f"flow/eta{e:g}_I*_*.h5"):
            key = os.path.basename(p)[:-3]
            _, gi, dr = key.split("_", 2)
            v, dur = effective_short(p)
            if dr in FLOW_THETA and v is not None:
                if dur is not None:
                    durations.add(f"{dur:.3g}")
                points.setdefault(e, []).append((FLOW_THETA[dr], v / rm, f"{gi[1:]}", dr))
                have.add(dr)
        absent += [f"eta = {e:g} along {dr}" for dr in ("x", "z") if dr not in have]
    radius = sorted({f"{b[2]:g}" for pair in data.values() for b in pair})
    marks = "oDs^v"
    def draw(fig):
        ax = fig.add_subplot(1, 1, 1, projection="polar")
        for i, e in enumerate(etas):
            c = f"C{i}"
            for (t, v, _, _), ls, lab in ((data[e][0], "--", "lower bound (all particles)"),
                                           (data[e][1], "-", "upper bound (non-free particles)")):
                o = np.argsort(t)
                ax.plot(np.radians(np.append(t[o], t[o][0] + 360)), np.append(v[o], v[o][0]), ls, color=c,
                        marker=".", label=f"eta = {e:g}, {lab}")
            pts = sorted(points.get(e, []))
            for t, v, gi, dr in pts:
                first = float(gi) == min(float(q[2]) for q in pts)
                ax.plot([np.radians(t)], [v], marks[i % len(marks)], color=c, ms=7, mfc=c if first else "white",
                        label=f"eta = {e:g}, DEM/PFV I = {gi} along {dr}")
        ax.set_rlim(0, None)
        ax.set_title(r"$\bar D^{short} / r_{mean}$ against $\theta$ ($\theta = 0$: $e_x$, 90: $e_z$)", fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.0), fontsize=7)
    shown = "; ".join(f"eta = {e:g}: " + ", ".join(f"I = {gi} along {dr} {v:.3g}" for t, v, gi, dr in sorted(points[e]))
                      for e in etas if e in points)
    cap = ("Lower (dashed: pore network of all particles, Fig. 5.23b) and upper (solid: network of the non-free particles "
           "only, porenet --exclude-free, Fig. 5.23c) bounds of the shortest mean travel distance D_short (eq. 3.16, "
           f"in r_mean) of a particle of radius r = {', '.join(radius) or 'n/a'} r_mean (r_min of the scale's sample) "
           "against the flow direction theta in the (e_x, e_z) plane, linear pressure map (transport --sweep, "
           "theta = 360 k / N), for the stabilized graded samples at "
           + (", ".join(f"eta = {e:g}" for e in etas) or "the flow stress ratios") + ". "
           "Points: effective mean shortest travel distance of all particles (eq. 3.18, seep /tracking/d_short) of the "
           "coupled DEM/PFV runs at theta = 0 (flow along x) and 90 deg (along z); one marker per eta (round, then "
           "diamond), filled for the smallest gradient"
           + (f" ({shown})" if shown else "")
           + (f"; flow duration {', '.join(sorted(durations))} s (thesis 1 s): the bounds are complete paths, so a "
              "run too short for the particles to finish their paths puts its points inside the lower bound"
              if durations else "") + ". "
           + (f"No coupled run at this scale for {', '.join(absent)}: no point there. " if absent else "")
           + "Thesis (r = r_min = 0.48 r_mean, eta = 0.7 and 0.9, 36 directions): the polar plots of both bounds are "
           "nearly isotropic, while the coupled runs transport more along z; the simplified model is too rough to "
           "capture that anisotropy.")
    r.figure("fig5_25", "Fig. 5.25: directional analysis of the bounds of the shortest mean travel distance", cap,
             [([os.path.join(d, "sweep", f"eta{e:g}_{n}.h5") for e in etas for n in ("all", "nonfree")],
               "sweep/eta*_all.h5 and sweep/eta*_nonfree.h5 (porenet, transport --sweep)")], draw, size=(7.5, 5))
    rows = []
    for e in etas:
        (tl, lo, rr, rm), (tu, up, _, _) = data[e]
        eff = {dr: v for t, v, gi, dr in sorted(points.get(e, []), key=lambda q: float(q[2]), reverse=True)}
        rows.append([f"{e:g}", f"{rr:g}", f"{lo.min():.3g}-{lo.max():.3g}", fmt(ratio(lo)), f"{up.min():.3g}-{up.max():.3g}",
                     fmt(ratio(up)), fmt(eff.get("x")), fmt(eff.get("z"))])
        head.append([f"D_short bound anisotropy max/min (lower, upper), eta = {e:g}", f"{fmt(ratio(lo))}, {fmt(ratio(up))}",
                     "about 1 (nearly isotropic)"])
    r.table("Directional analysis of transport (Fig. 5.25), D_short in r_mean",
            ["eta", "r / r_mean", "lower bound min-max", "lower max/min", "upper bound min-max", "upper max/min",
             "DEM/PFV along x (smallest I)", "DEM/PFV along z (smallest I)"], rows)


def chapter5(r):
    d = r.dir
    g = r.path("graded")
    tri = os.path.join(g, "triaxial.h5")
    stable = sorted_by(files(g, "stable/eta*.h5"), "eta{}.h5")
    head = []
    loose = sorted(files(d, "loose/flow_*.h5"))
    def draw_collapse(fig):
        a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
        for p in loose:
            h, _ = history(p)
            t = h["time"] - h["time"][0]
            lab = f"flow along {os.path.basename(p)[5:-3]}"
            a1.plot(t, h["strain_zz"] - h["strain_zz"][0], label=lab + r", $d\varepsilon_{zz}$")
            a1.plot(t, h["strain_v"] - h["strain_v"][0], "--", label=lab + r", $d\varepsilon_v$")
            a2.semilogy(t, np.maximum(h["kinetic_energy"], 1e-30), label=lab)
        a1.set_xlabel("t (s)"), a1.set_ylabel("incremental strain"), a1.legend(fontsize=7)
        a2.set_xlabel("t (s)"), a2.set_ylabel("kinetic energy (J)"), a2.legend(fontsize=7)
        fig.tight_layout()
    r.figure("fig5_3", "Fig. 5.3 and 5.8: flow-induced collapse of the loose sample",
             "Chapter 4's loose sample at eta = 0.35 without rattlers under a hydraulic gradient I = 0.1, vertical (z) and "
             "horizontal (x) flow: incremental strains (left) and kinetic energy bursts (right). Thesis: the sample, "
             "unstable in the sense of W2, collapses under the flow.", [(loose, "loose/flow_*.h5 (erode, seep)")],
             draw_collapse, size=(10, 3.6))
    def draw_core(fig):
        ax = fig.add_subplot(1, 1, 1)
        for p in loose:
            with h5py.File(p, "r") as f:
                k = find(f, "history", "pressure")
                if k is not None:
                    t = f["history/time"][()]
                    ax.plot(t - t[0], f[k][()] / 1e3, label=os.path.basename(p)[:-3])
        ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("core pore pressure (kPa)"), ax.legend(fontsize=7)
    r.figure("fig5_10", "Fig. 5.10: pore pressure in the core during the collapse",
             "Average pore pressure in the core of the sample against time for both flow directions.",
             [(loose, "loose/flow_*.h5 (seep)")], draw_core)
    lch = sorted(files(d, "loose/chains_*.h5"))
    def draw_born(fig):
        ax = fig.add_subplot(1, 1, 1)
        for p in lch:
            with h5py.File(p, "r") as f:
                for w, ls in (("born", "-"), ("died", "--")):
                    k = find(f, w)
                    if k is not None:
                        ax.plot(f[k][()], ls, marker="o", label=f"{os.path.basename(p)[7:-3]} {w}")
        ax.set_xlabel("state index"), ax.set_ylabel("chained particles"), ax.legend(fontsize=7)
    r.figure("fig5_12", "Fig. 5.12: N_born and N_died during the collapse",
             "Chained particles born and died against the state before the flow, for both flow directions.",
             [(lch, "loose/chains_*.h5 (seep, chains)")], draw_born)

    r.figure("fig5_18", "Fig. 5.18: drained triaxial test of the widely graded sample",
             "Stress ratio and volumetric strain against axial strain (thesis: 5,000 spheres, r_max/r_min = 10, Cu = 1.98, "
             "e = 0.55, 3 % axial strain); diamonds: the stabilized states.",
             [([tri] if os.path.exists(tri) else [], "graded/triaxial.h5 (gen-sample, triaxial)")],
             lambda fig: triaxial_axes(fig, [("widely graded", tri)], stable), size=(9, 3.6))
    if os.path.exists(os.path.join(g, "sample.h5")):
        with h5py.File(os.path.join(g, "sample.h5"), "r") as f:
            head.append(["void ratio of the graded sample", fmt(attr(f, "void_ratio"), ".3f"), "0.55"])
    envs = [(number("eta{}.h5", p), p) for p in sorted_by(files(d, "envelope/eta*.h5"), "eta{}.h5")]
    r.figure("fig5_19", "Fig. 5.19: circular second-order work of the graded sample",
             "Normalized W2 of 5 kPa probes (1,558 kPa/s in the thesis, 10,000 steps) for each stress ratio; red dashed: W2 = 0.",
             [([p for _, p in envs], "envelope/eta*.h5 (probe, w2env)")],
             lambda fig: polar_envelopes(fig, [(f"eta = {v:g}", p) for v, p in envs]), size=(6.4, 5))
    erow, first = envelope_rows(envs, lambda v: f"{v:g}")
    r.table("Directional analyses before flow", ["eta", "min W2 normalized", "cone (W2 < 0)", "unstable", "E_h", "E_v", "nu"], erow)
    if envs:
        head.append(["first eta with a cone (graded)", fmt(first[0], "g") if first else "none", ""])

    flows = sorted(files(g, "flow/*.h5"))
    def draw_eroded(fig):
        ax = fig.add_subplot(1, 1, 1)
        for p in flows:
            with h5py.File(p, "r") as f:
                if "history/eroded_mass" in f:
                    ax.plot(f["history/time"][()] - f["history/time"][0], f["history/eroded_mass"][()] * 1e6,
                            label=os.path.basename(p)[:-3])
        ax.set_xlabel("t (s)"), ax.set_ylabel("eroded mass (mg)"), ax.legend(fontsize=7)
    r.figure("fig5_24", "Fig. 5.24: eroded mass against time",
             "Mass of the particles extracted at the downstream wall (prediction/correction rule of 5.2.3) for every "
             "(eta, I, direction) of the scale (thesis: eta in {0.7, 0.9}, I in {0.1, 1}, flow along z and x).",
             [(flows, "graded/flow/*.h5 (seep)")], draw_eroded)
    for p in flows:
        with h5py.File(p, "r") as f:
            if "history/eroded_mass" in f and len(f["history/eroded_mass"]):
                head.append([f"eroded mass, {os.path.basename(p)[:-3]}", fmt(float(f["history/eroded_mass"][-1]) * 1e6) + " mg", ""])
    transport_sweep(r, d, g, head)

    after = sorted(files(d, "envelope/after_*.h5"))
    def draw_after(fig):
        curves = []
        for p in after:
            key = os.path.basename(p)[6:-3]
            before = r.path("envelope", key.split("_")[0] + ".h5")
            if os.path.exists(before) and ("before " + key.split("_")[0], before) not in curves:
                curves.append(("before " + key.split("_")[0], before))
            curves.append(("after " + key, p))
        polar_envelopes(fig, curves)
    r.figure("fig5_26", "Fig. 5.26: second-order work before and after the internal flow",
             "Directional analyses of the graded sample before the flow and after the flow with erosion, re-stabilized dry.",
             [(after, "envelope/after_*.h5 (seep, probe, w2env)")], draw_after, size=(6.4, 5))
    r.table("Headline numbers", ["quantity", "this run", "thesis"], head)
