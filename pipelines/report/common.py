"""Readers and plots that several chapters' figures share."""
import math
import os

import h5py
import numpy as np

from h5util import attr, cones_of, envelope, history, run_attr
from ledger import NotComputed, reference
from thesis import THESIS_VALUES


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


def mass_passing(path):
    """Mass-passing PSD of a state file: radii / r_mean (ascending) and the
    fraction of the solid mass (sum of r^3) in spheres up to each radius."""
    with h5py.File(path, "r") as f:
        r = np.sort(np.asarray(f["particles/radius"][()], float))
    m = np.cumsum(r ** 3)
    return r / r.mean(), m / m[-1]


def passing_size(path, fraction):
    """The radius / r_mean below which `fraction` of the mass lies (d_20,
    d_60 as radii: their ratio is Cu = d_60 / d_20 of Fig. 5.17)."""
    x, p = mass_passing(path)
    return float(np.interp(fraction, p, x))


def psd_axes(fig, samples):
    """Mass-passing PSD curves against r / r_mean (Fig. 3.1, 4.1, 5.17);
    samples: (label, state file)."""
    ax = fig.add_subplot(1, 1, 1)
    for label, path in samples:
        x, p = mass_passing(path)
        ax.step(x, p, where="post", label=label)
    ax.set_xlabel("r / r_mean")
    ax.set_ylabel("mass passing fraction")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()


def profile_deviation(linear, mean, stddev, p0):
    """seep's slab profile along the flow (/flow/profile, Fig. 3.23, 5.11):
    distance of each slab from the upstream face over the length (from its
    p_macro = p0 (1 - x / l)), (p - p_macro) / p0 and the slab's standard
    deviation / p0."""
    lin = np.asarray(linear, float)
    return 1 - lin / p0, (np.asarray(mean, float) - lin) / p0, np.asarray(stddev, float) / p0


def last(h, key):
    v = h.get(key)
    return float(v[-1]) if v is not None and len(v) else None


def find(f, *words):
    """First dataset whose path contains all words (for outputs whose
    optional datasets are named by their tool)."""
    hits = []
    f.visititems(lambda n, o: hits.append(n) if isinstance(o, h5py.Dataset) and all(w in n for w in words) else None)
    return sorted(hits, key=len)[0] if hits else None


def axial_start(h, t0):
    """The first row of the axial stage of a triaxial /history: the last row at or before its start time t0
    (/run@axial_start_time). triaxial writes two rows at t0: the last of the isotropic stage, whose strains are
    measured from the sample's box, then the first of the axial stage, whose strain reference is the box at t0."""
    at = np.flatnonzero(np.asarray(h["time"], float) <= t0)
    return int(at[-1]) if len(at) else 0


def strain_zz_from(path, reference):
    """eps_zz of a state file against the box edges `reference` (3, m): (L0_z - L_z) / L0_z from its walls; its own
    strain attribute (against its own reference_length) when it has no /walls/position or no reference is given."""
    with h5py.File(path, "r") as f:
        if reference is not None and "walls/position" in f:
            w = np.asarray(f["walls/position"][()], float)
            return (reference[2] - (w[5] - w[4])) / reference[2]
    return strain_stress(path)[0][2, 2]


def triaxial_axes(fig, runs, marks=()):
    """eta and eps_v against eps_zz (Fig. 3.2, 4.2, 5.18) over the axial stage; runs: (label, path). The marked
    states (diamonds) sit at their eps_zz against the strain reference of the first run's axial stage (a state
    stabilized from the sample, such as chapter 5's eta = 0, has the sample's box as its own reference)."""
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    reference = None
    for k, (label, path) in enumerate(runs):
        h, _ = history(path)
        with h5py.File(path, "r") as f:
            t0 = run_attr(f, "axial_start_time", 0.0)
            if k == 0 and "reference_length" in f.attrs:
                reference = np.asarray(f.attrs["reference_length"], float).reshape(-1)
        a = axial_start(h, t0)  # the axial stage only
        ezz = h["strain_zz"][a:]
        a1.plot(100 * ezz, h["eta"][a:], label=label)
        a2.plot(100 * ezz, 100 * h["strain_v"][a:], label=label)
    for path in marks:
        _, sig = strain_stress(path)
        a1.plot(100 * strain_zz_from(path, reference), eta_of(sig), "kD", ms=5)
    a1.set_xlabel(r"$\varepsilon_{zz}$ (%)"), a1.set_ylabel(r"$\eta = q/p$")
    a2.set_xlabel(r"$\varepsilon_{zz}$ (%)"), a2.set_ylabel(r"$\varepsilon_v$ (%), contraction > 0")
    if len(runs) > 1:
        a1.legend()
    fig.tight_layout()


def w2_zero(ax):
    """The W2 = 0 circle of a polar envelope plot (radius W2_normalized)."""
    ring = np.linspace(0, 2 * np.pi, 200)
    reference(*ax.plot(ring, np.zeros_like(ring), "r--", lw=1))


def polar_envelopes(fig, curves, title=None, pos=(1, 1, 1)):
    """Normalized W2 against theta (Fig. 4.3, 4.7, 4.31, 5.19, 5.26) in the
    subplot `pos` of fig; W2 = 0 dashed red. The radial origin is set below
    the lowest value so that negative values show."""
    ax = fig.add_subplot(*pos, projection="polar")
    lo = 0.0
    for label, path in curves:
        e, _ = envelope(path)
        t, w = np.asarray(e["theta"]), np.asarray(e["w2_normalized"])
        o = np.argsort(t)
        t, w = np.append(t[o], t[o][0]), np.append(w[o], w[o][0])
        ax.plot(np.radians(t), w, marker=".", label=label)
        lo = min(lo, float(w.min()))
    w2_zero(ax)
    ax.set_rorigin(min(-1.0, lo - 0.2))
    ax.set_title(title or r"$W_2 / (\|d\sigma\| \|d\varepsilon\|)$ against $\theta$", fontsize=10)
    if curves:
        ax.legend(loc="upper left", bbox_to_anchor=(1.05, 1.0), fontsize=8)
    return ax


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


# ---- internal stability of a grading: porenet's /grading (data-schema/README.md, "The /grading group"; thesis
# sec. 2.1.1). Each criterion: (key of its attributes, name, the attribute of its value).
CRITERIA = (("kezdi", "Kezdi D15c/d85f", "kezdi_ratio"),
            ("kenney_lau", "Kenney-Lau min H/F", "kenney_lau_min_h_over_f"),
            ("li_fannin", "Li-Fannin min H/min(F, 0.15)", "li_fannin_min_index"))
GRADING_HEADER = ["state", "criterion", "value", "threshold", "verdict", "thesis (source)"]
GRADING_ERODED_HEADER = ["state", "eroded (% of mass)", "criterion", "value", "threshold", "verdict", "thesis (source)"]


def grading(path):
    """The attributes of porenet's /grading of a file as a dict; None when the file is absent or has no /grading
    (a porenet output written before the group existed)."""
    if not path or not os.path.isfile(path):
        return None
    with h5py.File(path, "r") as f:
        g = f.get("grading")
        if not isinstance(g, h5py.Group):
            return None
        return {k: attr(g, k) for k in g.attrs}


def grading_threshold(g, key):
    """What a criterion's value must be for the grading to be stable (porenet's verdict rule)."""
    t = g.get(f"{key}_threshold")
    if key == "kezdi":
        return f"stable when <= {fmt(t, 'g')}"
    over = f"over F <= {fmt(g.get('kenney_lau_f_max'), 'g')}"
    if key == "kenney_lau":
        return f"stable when >= {fmt(t, 'g')} {over}" + (" (Cu > 3)" if g.get("kenney_lau_widely_graded") else "")
    return f"stable when >= {fmt(t, 'g')} {over}"


def cite(name):
    """A thesis value with where the thesis states it: 'stable ... (text sec. 5.2.1)'."""
    v = THESIS_VALUES[name]
    return f"{v.text} ({v.source})"


def grading_rows(states, thesis_of=None, eroded=False):
    """The rows of a table of the internal-stability criteria of states [(label, porenet file, eroded % or None)]:
    per state one row per criterion (value, threshold, verdict; thesis_of(label, key): the thesis column), with the
    eroded mass column when `eroded`. A state without /grading has one row `not computed`; none with one: the
    table is not computed. Returns (rows, {label: grading dict or None})."""
    found = {label: grading(p) for label, p, _ in states}
    if not any(found.values()):
        raise NotComputed("porenet's /grading of " + ", ".join(os.path.basename(p) for _, p, _ in states if p)
                          if states else "porenet's /grading of the samples")
    rows = []
    for label, p, lost in states:
        g = found[label]
        head = [label] + ([fmt(lost, ".3g")] if eroded else [])
        if g is None:
            why = "no /grading in " + os.path.basename(p) if p and os.path.isfile(p) else \
                (os.path.basename(p) if p else "its porenet file") + " absent"
            rows.append(head + ["all three", "not computed", why, "not computed", "-"])
            continue
        for key, name, value in CRITERIA:
            rows.append(head + [name, fmt(g.get(value), ".3g"), grading_threshold(g, key), g.get(f"{key}_verdict", "n/a"),
                                thesis_of(label, key) if thesis_of else "-"])
    return rows, found


# ---- stability maps (pipelines/stabmap.mk, data-schema/stabmap-v1.schema)
def stability_map(path):
    """The map of a sample as a dict: its root attributes and /points columns (arrays); None when absent."""
    if not path or not os.path.isfile(path):
        return None
    with h5py.File(path, "r") as f:
        m = {k: attr(f, k) for k in f.attrs}
        m["points"] = {k: f["points"][k][()] for k in f["points"]}
    return m


def stability_map_axes(fig, maps, extra=()):
    """Cone width (left) and W2n min (right) against eta of each map (label, path): open circles no cone, filled a
    cone, eta_c dotted and its bracket shaded in the map's colour; each map of `extra` (label, path: the eroded
    samples, one point each) as triangles. Returns {label: map dict} of the maps drawn."""
    drawn = {}
    for label, path in maps:
        m = stability_map(path)
        if m is not None:
            drawn[label] = m
    if not drawn:
        raise NotComputed(", ".join(p for _, p in maps) + " (make stability-map)")
    axes = (fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2))
    colours = ("tab:blue", "tab:green", "tab:purple")
    for (label, m), col in zip(drawn.items(), colours):
        p = m["points"]
        uns = p["unstable"].astype(bool)
        for ax, key in ((axes[0], "cone_width"), (axes[1], "w2n_min")):
            ax.plot(p["eta"], p[key], "-", color=col, lw=0.8, alpha=0.6)
            if (~uns).any():
                ax.plot(p["eta"][~uns], p[key][~uns], "o", mfc="none", color=col, label=f"{label}: stable")
            if uns.any():
                ax.plot(p["eta"][uns], p[key][uns], "o", color=col, label=f"{label}: unstable")
            if m.get("bracket_stable") is not None:
                reference(ax.axvspan(m["bracket_stable"], m["bracket_unstable"], color=col, alpha=0.15))
            if m.get("eta_c") is not None:
                reference(ax.axvline(m["eta_c"], color=col, ls=":", lw=1))
    for label, path in extra:
        x = stability_map(path)
        if x is None:
            continue
        q = x["points"]
        for ax, key in ((axes[0], "cone_width"), (axes[1], "w2n_min")):
            ax.plot(q["eta"], q[key], "^", ms=7, color="tab:orange", mfc="tab:orange" if q["unstable"].any() else "none",
                    label=label)
    for ax, ylabel in ((axes[0], "total cone width (deg)"), (axes[1], "min W2n of the search's probes")):
        ax.set_xlabel("stress ratio eta = q/p")
        ax.set_ylabel(ylabel)
    reference(axes[1].axhline(0.0, color="red", ls="--", lw=0.8))
    axes[0].legend(fontsize=6, loc="upper left")
    fig.subplots_adjust(wspace=0.35)
    return drawn


def stability_map_text(m):
    """eta_c with its bracket, as the report's headline shows it."""
    s = m.get("status")
    if s == "bracketed" or s == "open":
        return f"{m['eta_c']:g} (bracket [{m['bracket_stable']:g}, {m['bracket_unstable']:g}]" + \
            (", bisection stopped at its round limit)" if s == "open" else ")")
    if s == "below":
        return f"at or below {m['eta_c']:g} (a cone at the smallest eta visited)"
    return f"none up to eta = {m['eta_max']:g}"


def stability_map_cost_row(label, m):
    """A row of the cost table: sample, eta_c, etas visited (new states), bisection rounds, probes, seconds."""
    p = m["points"]
    return [label, stability_map_text(m), f"{len(p['eta'])} ({int(m['new_state_count'])})", f"{int(m['round_count'])}",
            f"{int(m['probe_count'])}", fmt(m["prepare_seconds"], ".0f"), fmt(m["search_seconds"], ".0f")]


STABILITY_MAP_COST_HEADER = ["sample", "eta_c (bracket)", "etas visited (new states)", "bisection rounds", "probes",
                             "new states: wall s", "cone searches: wall s"]
