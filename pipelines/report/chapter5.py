"""Thesis chapter 5 (flow-induced collapse of the loose sample, erosion of the
widely graded sample, directional analysis of transport) from the files of
pipelines/chapter5.mk."""
import os
import re
from functools import cached_property

import h5py
import numpy as np

from common import (GRADING_ERODED_HEADER, STABILITY_MAP_COST_HEADER, stability_map as stability_map_of,
                    stability_map_axes, stability_map_cost_row, stability_map_text, cite, cone_text, envelope_rows, find, fmt, grading_rows, passing_size,
                    polar_envelopes, profile_deviation, psd_axes, triaxial_axes)
from h5util import attr, cones_of, dataset, envelope, files, history, number, run_attr, sorted_by
from ledger import Context, NotComputed, Registry, holds, reference, unknown, versus, worst
from thesis import VALUES, number as thesis_number, numbers as thesis_numbers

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


class Chapter5(Context):
    @cached_property
    def graded(self):
        return self.path("graded")

    @cached_property
    def chapter4(self):
        """Chapter 4's output directory at the same scale (its loose sample is chapter 5.1's)."""
        return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(self.dir))), "chapter4",
                            os.path.basename(os.path.abspath(self.dir)))

    @cached_property
    def loose_eta(self):
        p = self.path(".params", "CH5_LOOSE_ETA.param")
        return open(p).read().strip() if os.path.exists(p) else VALUES["ch5_flow_eta"]

    def param(self, name, default):
        """A scale parameter of the run (its stamp in .params/), else `default`."""
        p = self.path(".params", name + ".param")
        return open(p).read().strip() if os.path.exists(p) else default

    @cached_property
    def flows(self):
        """The coupled runs with extraction: [(eta, I, direction, path)] by eta, I, direction."""
        out = []
        for p in files(self.graded, "flow/eta*_I*_*.h5"):
            e, i, d = os.path.basename(p)[:-3].split("_", 2)
            try:
                out.append((float(e[3:]), float(i[1:]), d, p))
            except ValueError:
                continue
        return sorted(out, key=lambda r: (r[0], r[1], {"z": 0, "x": 1}.get(r[2], 2), r[2]))

    @cached_property
    def loose(self):
        return sorted(files(self.dir, "loose/flow_*.h5"))

    @cached_property
    def envs(self):
        return [(number("eta{}.h5", p), p) for p in sorted_by(files(self.dir, "envelope/eta*.h5"), "eta{}.h5")]

    @cached_property
    def transport_sweep(self):
        """The bounds of both networks at every flow eta with both files, and
        the coupled runs' effective D_short as points: (etas, {eta: (lower,
        upper)}, {eta: [(theta, D / r_mean, I, direction)]}, directions
        without a run, flow durations)."""
        d, g = self.dir, self.graded
        etas = sorted({number("eta{}_all.h5", p) for p in files(d, "sweep/eta*_all.h5")} &
                      {number("eta{}_nonfree.h5", p) for p in files(d, "sweep/eta*_nonfree.h5")})
        self.need([os.path.join(d, "sweep", f"eta{e:g}_{n}.h5") for e in etas for n in ("all", "nonfree")],
                  "sweep/eta*_all.h5 and sweep/eta*_nonfree.h5 (porenet, transport --sweep)")
        data = {e: (sweep_bound(os.path.join(d, "sweep", f"eta{e:g}_all.h5")),
                    sweep_bound(os.path.join(d, "sweep", f"eta{e:g}_nonfree.h5"))) for e in etas}
        points, absent, durations = {}, [], set()
        for e in etas:
            rm = data[e][0][3]
            have = set()
            for p in files(g, f"flow/eta{e:g}_I*_*.h5"):
                _, gi, dr = os.path.basename(p)[:-3].split("_", 2)
                v, dur = effective_short(p)
                if dr in FLOW_THETA and v is not None:
                    if dur is not None:
                        durations.add(f"{dur:.3g}")
                    points.setdefault(e, []).append((FLOW_THETA[dr], v / rm, f"{gi[1:]}", dr))
                    have.add(dr)
            absent += [f"eta = {e:g} along {dr}" for dr in ("x", "z") if dr not in have]
        return etas, data, points, absent, durations


reg = Registry(5, Chapter5)


@reg.figure("Fig. 5.1", size=(9, 3.6))
def fig5_1(c, fig):
    """triaxial response of the loose sample and the state studied under flow

    Chapter 4's drained triaxial test (stress ratio, left; volumetric strain, right); the diamond is the
    stabilized state at eta = {ch5_flow_eta} whose rattlers are removed before the flow (thesis: {ch5_rattlers_removed}
    of {ch4_particles} particles removed)."""
    tri = os.path.join(c.chapter4, "triaxial.h5")
    c.need([tri] if os.path.exists(tri) else [], "chapter4/<scale>/triaxial.h5 (make chapter4)")
    state = os.path.join(c.chapter4, "stable", f"eta{c.loose_eta}.h5")
    triaxial_axes(fig, [("loose sample", tri)], [state] if os.path.exists(state) else [])
    eroded = os.path.join(c.chapter4, "norattlers", f"eta{c.loose_eta}.h5")
    if os.path.exists(eroded):
        with h5py.File(eroded, "r") as f:
            removed, n = attr(f, "removed"), len(f["particles/radius"])
        if removed is not None:
            c.headline("rattlers removed from the studied state", f"{int(removed)} of {int(removed) + n}",
                       "{ch5_rattlers_removed} of {ch4_particles}",
                       verdict=versus(removed / (removed + n),
                                      thesis_number("ch5_rattlers_removed") / thesis_number("ch4_particles")))


@reg.figure("Fig. 5.3", "Fig. 5.8", size=(10, 3.6),
            notes={"Fig. 5.8": "as the kinetic energy against time; the thesis renders the particles"})
def fig5_3(c, fig):
    """flow-induced collapse of the loose sample

    Chapter 4's loose sample at eta = {ch5_flow_eta} without rattlers under a hydraulic gradient I =
    {ch5_loose_gradient}, vertical (z) and horizontal (x) flow: incremental strains (left) and kinetic energy bursts
    (right). Thesis: the sample, unstable in the sense of W2, collapses under the flow."""
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for p in c.need(c.loose, "loose/flow_*.h5 (erode, seep)"):
        h, _ = history(p)
        t = h["time"] - h["time"][0]
        lab = f"flow along {os.path.basename(p)[5:-3]}"
        a1.plot(t, h["strain_zz"] - h["strain_zz"][0], label=lab + r", $d\varepsilon_{zz}$")
        a1.plot(t, h["strain_v"] - h["strain_v"][0], "--", label=lab + r", $d\varepsilon_v$")
        a2.semilogy(t, np.maximum(h["kinetic_energy"], 1e-30), label=lab)
        dzz = float(np.max(np.abs(h["strain_zz"] - h["strain_zz"][0])))
        c.headline(f"largest |d eps_zz| of the flow along {os.path.basename(p)[5:-3]} (the collapse)",
                   fmt(100 * dzz, ".3g") + " %", "{ch5_collapse_strain}",
                   verdict=versus(100 * dzz, tuple(thesis_numbers("ch5_collapse_strain"))))
    a1.set_xlabel("t (s)"), a1.set_ylabel("incremental strain"), a1.legend(fontsize=7)
    a2.set_xlabel("t (s)"), a2.set_ylabel("kinetic energy (J)"), a2.legend(fontsize=7)
    fig.tight_layout()


@reg.figure("Fig. 5.5", size=(9, 3.6))
def fig5_5(c, fig):
    """probability densities of the fluid force components on the grains

    F_x, F_y and F_z on the particles at the first solve of each loose-sample flow (vertical and horizontal, I =
    {ch5_loose_gradient}), against the component over the mean force along the flow. Thesis: two functions
    describe the six pdfs, one along the flow and one across it, whose spread is not small against the mode."""
    axes = [fig.add_subplot(1, 2, k + 1) for k in range(2)]
    for p in c.need(c.loose, "loose/flow_*.h5 (seep)"):
        d = os.path.basename(p)[5:-3]
        axis = "xyz".index(d[-1])
        with h5py.File(p, "r") as f:
            edges, dens = dataset(f, "flow/force_statistics/edges"), dataset(f, "flow/force_statistics/density")
            mean = dataset(f, "flow/force_statistics/mean")
        if edges is None or dens is None or mean is None or not mean[axis]:
            continue
        scale = abs(float(mean[axis]))
        mid = 0.5 * (edges[1:] + edges[:-1]) / scale
        for k in range(3):
            along = k == axis
            axes[0 if along else 1].plot(mid, dens[:, k] * scale, label=f"flow along {d}: F_{'xyz'[k]}")
    axes[0].set_title("along the flow", fontsize=9)
    axes[1].set_title("across the flow", fontsize=9)
    for a in axes:
        a.set_xlabel("F / <F> along the flow"), a.set_ylabel("pdf"), a.legend(fontsize=7)
    fig.tight_layout()


@reg.figure("Fig. 5.6", size=(6.4, 4.2))
def fig5_6(c, fig):
    """normalized fluid force pdfs of the horizontal flow (our half)

    F_x / <F_x> (along the flow) and F_z / <F_x> (across it) on the grains at the first solve of the horizontal flow
    through the loose sample (I = {ch5_loose_gradient}): the forces rescaled by the mean force along the flow, as the
    thesis rescales them to compare with the velocity pdfs v / <v> of Beguin et al. (2012), which are not drawn (not in
    the thesis's data)."""
    ax = fig.add_subplot(1, 1, 1)
    loose = [p for p in c.loose if os.path.basename(p) == "flow_x.h5"]
    for p in c.need(loose, "loose/flow_x.h5 (seep, horizontal flow)"):
        with h5py.File(p, "r") as f:
            edges, dens = dataset(f, "flow/force_statistics/edges"), dataset(f, "flow/force_statistics/density")
            mean = dataset(f, "flow/force_statistics/mean")
        if edges is None or dens is None or mean is None or not mean[0]:
            continue
        scale = abs(float(mean[0]))
        mid = 0.5 * (edges[1:] + edges[:-1]) / scale
        for k, ls in ((0, "-"), (2, "--")):
            ax.plot(mid, dens[:, k] * scale, ls, color="C2", label=f"F_{'xz'[k // 2]} / <F_x>, horizontal flow")
    ax.set_xlabel("F / <F_x>"), ax.set_ylabel("pdf"), ax.legend(fontsize=7)


@reg.figure("Fig. 5.11", size=(10, 3.8))
def fig5_11(c, fig):
    """pore pressure against the linear profile during the loose sample's collapse

    Slab-averaged pore pressure of the coupled run (planes normal to the flow; the pressures of the last fluid
    update, transient part included) minus the linear p_macro = p0 (1 - x / l), over p0, with the slab standard
    deviations, at each saved time of the flows through the loose sample (seep --save-times: {times}); vertical flow
    left, horizontal right. Thesis: during the rise of the core pressure (Fig. 5.10) the pressure exceeds the linear
    profile in the core, less near the faces where it is imposed, its maximum further downstream for the vertical
    flow and further upstream for the horizontal one."""
    flows = []
    for p in c.loose:
        with h5py.File(p, "r") as f:
            if "flow/profile_series/mean" in f:
                flows.append(p)
    c.need(flows, "loose/flow_*.h5 with /flow/profile_series (seep --save-times)")
    order = sorted(flows, key=lambda p: {"flow_z.h5": 0, "flow_x.h5": 1}.get(os.path.basename(p), 2))
    times = set()
    for k, p in enumerate(order):
        ax = fig.add_subplot(1, len(order), k + 1)
        with h5py.File(p, "r") as f:
            t, m, sd = (f[f"flow/profile_series/{n}"][()] for n in ("time", "mean", "stddev"))
            lin, p0 = f["flow/profile/linear"][()], attr(f, "upstream_pressure")
        for j in range(len(t)):
            xi, dev, s = profile_deviation(lin, m[j], sd[j], p0)
            ax.errorbar(xi, dev, yerr=s, capsize=2, marker=".", label=f"t = {t[j]:g} s")
            times.add(f"{t[j]:g}")
        reference(ax.axhline(0, color="k", lw=0.8))
        d = os.path.basename(p)[5:-3]
        ax.set_title(f"flow along {d}", fontsize=9)
        ax.set_xlabel(rf"${d} / \ell_{d}$ from the upstream face")
        ax.set_ylabel(r"$(\bar p - p_{macro}) / p_0$"), ax.legend(fontsize=7)
    fig.tight_layout()
    return {"times": ", ".join(f"{v} s" for v in sorted(times, key=float))}


@reg.figure("Fig. 5.10")
def fig5_10(c, fig):
    """pore pressure in the core during the collapse

    Average pore pressure in the core of the sample against time for both flow directions."""
    ax = fig.add_subplot(1, 1, 1)
    for p in c.need(c.loose, "loose/flow_*.h5 (seep)"):
        with h5py.File(p, "r") as f:
            k = find(f, "history", "pressure")
            if k is not None:
                t = f["history/time"][()]
                ax.plot(t - t[0], f[k][()] / 1e3, label=os.path.basename(p)[:-3])
    ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("core pore pressure (kPa)"), ax.legend(fontsize=7)


def burst_onsets(h, n, threshold):
    """Run times (s) at which the mean kinetic energy per particle of a seep
    /history rises above threshold (J), and whether it starts above."""
    t, e = h["time"] - h["time"][0], np.asarray(h["kinetic_energy"], float) / n
    up = np.flatnonzero((e[1:] > threshold) & (e[:-1] <= threshold)) + 1
    return [float(t[k]) for k in up], bool(len(e) and e[0] > threshold)


def loose_series(flow, chains):
    """The chains series of a loose-sample flow over its saved states (run
    times from the start of the flow), with the burst onsets of the flow's
    history and its dense-saving settings."""
    h, a = history(flow)
    with h5py.File(flow, "r") as f:
        n = len(f["particles/radius"])
        t0 = run_attr(f, "seep_start_time")
    with h5py.File(chains, "r") as f:
        s = {k: f["series"][k][()] for k in f["series"]}
    t0 = float(t0) if t0 is not None else float(s["time"][0])
    threshold = a.get("burst_energy")
    onsets, above = burst_onsets(h, n, threshold) if threshold is not None and "kinetic_energy" in h else ([], False)
    return {"t": np.asarray(s["time"], float) - t0, "t0": t0, "s": s, "onsets": onsets, "above": above,
            "threshold": threshold, "every": a.get("burst_every"), "tail": a.get("burst_tail"),
            "duration": float(h["time"][-1] - h["time"][0]) if "time" in h and len(h["time"]) else None}


def loose_runs(c, what):
    """(direction, series) of every loose-sample flow with its chains file."""
    out = []
    for p in c.need([p for p in sorted(files(c.dir, "loose/chains_*.h5"))
                     if os.path.exists(c.path("loose", "flow_" + os.path.basename(p)[7:]))], what):
        d = os.path.basename(p)[7:-3]
        out.append((d, loose_series(c.path("loose", f"flow_{d}.h5"), p)))
    return out


def onset_lines(ax, run):
    """The burst onsets of a run as vertical solid lines (drawn whatever the data)."""
    for t in run["onsets"]:
        reference(ax.axvline(t, color="k", lw=0.8))


def burst_fields(runs):
    """Caption fields: the saved states and the burst detection of the runs."""
    def one(d, r):
        dense = f"every {r['every']:g} s inside the bursts" if r["every"] else "no dense saving"
        ons = ", ".join(f"{t:.4g}" for t in r["onsets"]) or "none"
        start = "; above the threshold from the start" if r["above"] else ""
        return f"flow along {d}: {len(r['t'])} states ({dense}), onsets at t = {ons} s{start}"
    thr = sorted({f"{r['threshold']:g}" for _, r in runs if r["threshold"] is not None})
    tails = sorted({f"{r['tail']:g}" for _, r in runs if r["every"] and r["tail"] is not None})
    return {"burst_note": (
        "States of the chains series: the state before the flow, the states seep saved (at CH5_LOOSE_SAVE_TIMES, and "
        f"every CH5_BURST_EVERY s while the mean kinetic energy per particle exceeds {', '.join(thr) or 'n/a'} J or did "
        f"within {', '.join(tails) or 'n/a'} s: seep --burst-every; thesis E_c* = {VALUES['burst_energy']}) and the "
        "final state; vertical solid lines: the burst onsets, where the mean kinetic energy per particle of the "
        "flow's history rises above that threshold. " + "; ".join(one(d, r) for d, r in runs) + ".")}


def panels(fig, runs):
    return [fig.add_subplot(1, len(runs), k + 1) for k in range(len(runs))]


@reg.figure("Fig. 5.9", size=(10, 3.6))
def fig5_9(c, fig):
    """contacts close to sliding during the collapse

    Fraction of contacts with sliding index I_p > 0.9 (eq. 4.6, the threshold of Sec. 4.2.4) against time for each
    flow direction. Thesis: the first burst lowers the fraction (a more resilient network), the second raises it
    before the collapse. {burst_note}"""
    runs = loose_runs(c, "loose/flow_*.h5 and loose/chains_*.h5 (seep --burst-every, chains)")
    for ax, (d, r) in zip(panels(fig, runs), runs):
        ax.plot(r["t"], 100 * r["s"]["sliding_fraction_0_9"], "o-", ms=3)
        onset_lines(ax, r)
        ax.set_title(f"flow along {d}", fontsize=9)
        ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel(r"$N_c(I_p > 0.9) / N_c^{tot}$ (%)")
    fig.tight_layout()
    return burst_fields(runs)


@reg.figure("Fig. 5.12", size=(10, 3.6))
def fig5_12(c, fig):
    """N_born and N_died during the collapse

    Chained particles born (solid) and died (dashed) against the chained particles of the state before the flow,
    against time, for each flow direction. Thesis: about {ch5_died_fraction} of the initial chained particles have
    died after the collapse, N_born and N_died rise together with the bursts, and N_born > N_died in the end. {burst_note}"""
    runs = loose_runs(c, "loose/flow_*.h5 and loose/chains_*.h5 (seep --burst-every, chains)")
    for ax, (d, r) in zip(panels(fig, runs), runs):
        s = r["s"]
        ax.plot(r["t"], s["n_born"], "o-", ms=3, label=r"$N_{born}$")
        ax.plot(r["t"], s["n_died"], "o--", ms=3, label=r"$N_{died}$")
        onset_lines(ax, r)
        ax.set_title(f"flow along {d}", fontsize=9)
        ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("chained particles"), ax.legend(fontsize=7)
        if len(s["n_chained"]) and s["n_chained"][0] > 0:
            died = 100 * float(s["n_died"][-1]) / float(s["n_chained"][0])
            c.headline(f"initial chained particles died at the end, flow along {d}", fmt(died, ".1f") + " %",
                       "about {ch5_died_fraction}", verdict=versus(died, thesis_number("ch5_died_fraction")))
    fig.tight_layout()
    return burst_fields(runs)

CAUSES = ("contact loss", "relative unloading", "misalignment")


@reg.figure("Fig. 5.14", size=(10, 3.6))
def fig5_14(c, fig):
    """causes of disappearance of the 3-particle groups

    For the 3-particle groups (straight paths of two links) present at time t that disappear later in the run, the
    fraction of each primary cause: contact loss (solid), relative unloading (densely dashed: a member's sigma_1
    below the chain threshold) and misalignment (dashed: a contact beyond theta_max of the principal directions, or
    folded). Thesis: misalignment and relative unloading dominate, contact loss matters little at first. {burst_note}"""
    runs = loose_runs(c, "loose/flow_*.h5 and loose/chains_*.h5 (seep --burst-every, chains)")
    for ax, (d, r) in zip(panels(fig, runs), runs):
        frac = np.asarray(r["s"]["future_cause_fraction"], float).reshape(len(r["t"]), 3)
        for k, ls in enumerate(("-", (0, (1, 1)), "--")):
            ax.plot(r["t"], frac[:, k], linestyle=ls, marker="o", ms=3, label=CAUSES[k])
        onset_lines(ax, r)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"flow along {d}: {int(np.sum(r['s']['disappeared']))} disappearances", fontsize=9)
        ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("fraction of the groups that will disappear")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return burst_fields(runs)


CONTACT_KINDS = (("n_cc", (0, (1, 1)), "cc"), ("n_nn", "--", "nn"), ("n_nc", "-", "nc"))  # thesis line styles


def loose_boxes(c, d, t0):
    """The control volumes of a loose-sample flow (loose/box_<d>_<k>.txt,
    pipelines/burst_box.py --flow, and their chains --box series
    loose/box_<d>_<k>.h5): [(k, box or None, note, run times, series)]."""
    out = []
    for txt in sorted(files(c.dir, f"loose/box_{d}_*.txt")):
        k = os.path.basename(txt)[len(f"box_{d}_"):-4]
        lines = open(txt).read().splitlines() or ["none: empty file"]
        if lines[0].startswith("none"):
            out.append((k, None, lines[0][len("none: "):], None, None))
            continue
        box = [float(v) for v in lines[0].split(",")]
        note = lines[1].lstrip("# ") if len(lines) > 1 else f"outburst {k}"
        with h5py.File(c.path("loose", f"box_{d}_{k}.h5"), "r") as f:
            s = {n: f["series"][n][()] for n in f["series"]}
        out.append((k, box, note, np.asarray(s["time"], float) - t0, s))
    return out


@reg.figure("Fig. 5.15", size=(10, 6.6))
def fig5_15(c, fig):
    """contacts between chained and non-chained particles during the collapse

    N_cc (chained/chained, densely dashed), N_nn (non-chained/non-chained, dashed) and N_nc (non-chained/chained,
    solid) against time for each flow direction: over the whole sample (top) and in the control volumes around the
    initiation of the first and second outbursts of kinetic energy (bottom; contacts with their contact point in
    the box, b1 blue, b2 red; a dotted line of the box's colour at the state it was found in). An outburst starts where the mean kinetic energy per particle of the flow's history
    rises above the burst threshold; a rise within CH5_BURST_TAIL of the last sample above it belongs to the same
    outburst (seep saves densely through it), a later one is the next outburst; the run starting above the
    threshold is none. Each box (half-width CH5_LOOSE_BOX_HALF r_mean, pipelines/burst_box.py --flow) is centred
    on the most energetic spot of the first state saved during the outburst with 10 times the kinetic energy of
    the last state before it (else its most energetic state). Thesis: the burst before the collapse comes with a
    drop of N_nc (the deconfinement of the chains), first in the second control volume (N_nc^b2), then over the
    whole sample. {box_note} {burst_note}"""
    runs = loose_runs(c, "loose/flow_*.h5 and loose/chains_*.h5 (seep --burst-every, chains)")
    n = len(runs)
    notes = []
    for j, (d, r) in enumerate(runs):
        top, bottom = fig.add_subplot(2, n, j + 1), fig.add_subplot(2, n, n + j + 1)
        s = r["s"]
        for key, ls, lab in CONTACT_KINDS:
            top.plot(r["t"], s[key], linestyle=ls, marker="o", ms=3, label=f"$N_{{{lab}}}$")
        boxes = loose_boxes(c, d, r["t0"])
        drawn = []
        for k, box, note, t, bs in boxes:
            if box is None:
                if not (k != "1" and boxes[0][1] is None):  # no first outburst: no later one either
                    notes.append(f"flow along {d}: no control volume found for outburst {k}, {note}")
                continue
            col = {"1": "C0", "2": "C3"}.get(k, "C7")
            for key, ls, lab in CONTACT_KINDS:
                bottom.plot(t, bs["box_" + key], linestyle=ls, marker="o", ms=3, color=col,
                            label=f"$N_{{{lab}}}^{{b{k}}}$")
            init = re.search(r"initiation in .* \(t = ([-+.0-9e]+) s\)$", note)
            if init:  # the state the box was found in
                reference(bottom.axvline(float(init.group(1)), color=col, lw=0.8, linestyle=":"))
            size = " x ".join(f"{1e3 * (box[2 * a + 1] - box[2 * a]):.3g}" for a in range(3))
            notes.append(f"flow along {d}, control volume b{k}: {note}, box {size} mm")
            drawn.append(k)
        if not boxes:
            notes.append(f"flow along {d}: control volumes not computed (loose/box_{d}_<k>.txt, burst_box.py)")
        if not drawn:
            why = [note for _, box, note, _, _ in boxes if box is None][:1]
            why = "no outburst after the flow started" if why and "has 0 outbursts" in why[0] else \
                "see the caption" if boxes else "not computed"
            bottom.text(0.5, 0.5, f"no control volume found\n({why})", ha="center", va="center",
                        transform=bottom.transAxes, fontsize=8)
            bottom.set_xlim(top.get_xlim())
        for ax in (top, bottom):
            onset_lines(ax, r)
            ax.set_xlabel("t (s) since the flow started"), ax.set_ylabel("contacts")
        top.set_title(f"flow along {d}: whole sample", fontsize=9)
        bottom.set_title(f"flow along {d}: control volumes" + (f" b{', b'.join(drawn)}" if drawn else ""), fontsize=9)
        top.legend(fontsize=7)
        if drawn:
            bottom.legend(fontsize=6, ncol=len(drawn))
    fig.tight_layout()
    return {**burst_fields(runs), "box_note": "Control volumes: " + "; ".join(notes) + "."}


@reg.figure("Fig. 5.16", size=(10, 3.6))
def fig5_16(c, fig):
    """grain detachment events

    Left: the first time t at which grain i (its row in the state before the flow, which has no rattler) has no
    contact (Z_c = 0), for each flow direction; right: the number of grains detached so far. Detachment is seen
    only at the saved states, so t is the first saved state without a contact. Thesis: grains detach only after
    each burst, a consequence of the reorganization of the force chains. {burst_note}"""
    runs = loose_runs(c, "loose/flow_*.h5 and loose/chains_*.h5 (seep --burst-every, chains)")
    a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for k, (d, r) in enumerate(runs):
        td = np.asarray(r["s"]["detachment_time"], float) - r["t0"]
        i = np.flatnonzero(np.isfinite(td))
        a1.plot(td[i], i, ".", color=f"C{k}", ms=3, label=f"flow along {d}")
        a2.step(r["t"], [int(np.sum(td[i] <= t + 1e-12)) for t in r["t"]], where="post", color=f"C{k}",
                label=f"flow along {d}")
        for t in r["onsets"]:
            reference(a1.axvline(t, color=f"C{k}", lw=0.8))
        c.headline(f"grains detached during the flow along {d}", f"{len(i)} of {len(td)}")
    a1.set_xlim(0, max([r["duration"] or r["t"][-1] for _, r in runs]))
    a1.set_ylim(0, max(len(r["s"]["detachment_time"]) for _, r in runs))
    a1.set_xlabel("t (s) since the flow started"), a1.set_ylabel("grain index i"), a1.legend(fontsize=7)
    a2.set_xlabel("t (s) since the flow started"), a2.set_ylabel("detached grains"), a2.legend(fontsize=7)
    fig.tight_layout()
    return burst_fields(runs)


@reg.figure("Fig. 5.17")
def fig5_17(c, fig):
    """mass-passing particle size distribution of the widely graded sample

    Fraction of the solid mass in spheres of radius up to r against r / r_mean (thesis: r_max / r_min =
    {ch5_size_ratio}, Cu = d_60 / d_20 = {ch5_cu} by mass, r_mean = 0.2 mm). The thesis adds a picture of the
    sample: open graded/sample.xmf in ParaView."""
    sample = os.path.join(c.graded, "sample.h5")
    c.need([sample] if os.path.exists(sample) else [], "graded/sample.h5 (gen-sample)")
    psd_axes(fig, [("graded sample", sample)])
    with h5py.File(sample, "r") as f:
        r = np.asarray(f["particles/radius"][()], float)
    c.headline("graded sample: r_max / r_min", fmt(float(r.max() / r.min()), ".3g"), "{ch5_size_ratio}",
               verdict=versus(float(r.max() / r.min()), thesis_number("ch5_size_ratio"), tol=0.05))
    cu = passing_size(sample, 0.6) / passing_size(sample, 0.2)
    c.headline("graded sample: Cu = d_60 / d_20 by mass", fmt(cu, ".3g"), "{ch5_cu}",
               verdict=versus(cu, thesis_number("ch5_cu"), tol=0.05))


@reg.figure("Fig. 5.18", size=(9, 3.6))
def fig5_18(c, fig):
    """drained triaxial test of the widely graded sample

    Stress ratio and volumetric strain against axial strain (thesis: {ch5_particles} spheres, r_max/r_min =
    {ch5_size_ratio}, Cu = {ch5_cu}, e = {ch5_void_ratio}, {ch5_axial_strain} axial strain); diamonds: the
    stabilized states."""
    tri = os.path.join(c.graded, "triaxial.h5")
    c.need([tri] if os.path.exists(tri) else [], "graded/triaxial.h5 (gen-sample, triaxial)")
    triaxial_axes(fig, [("widely graded", tri)], sorted_by(files(c.graded, "stable/eta*.h5"), "eta{}.h5"))
    sample = os.path.join(c.graded, "sample.h5")
    if os.path.exists(sample):
        with h5py.File(sample, "r") as f:
            c.headline("void ratio of the graded sample", fmt(attr(f, "void_ratio"), ".3f"), "{ch5_void_ratio}",
                       verdict=versus(attr(f, "void_ratio"), thesis_number("ch5_void_ratio"), tol=0.05))


@reg.figure("Fig. 5.19", size=(6.4, 5))
def fig5_19(c, fig):
    """circular second-order work of the graded sample

    Normalized W2 of {probe_magnitude} probes ({ch5_probe_rate} in the thesis, {ch5_probe_steps} steps) for each
    stress ratio; red dashed: W2 = 0."""
    c.need([p for _, p in c.envs], "envelope/eta*.h5 (probe, w2env)")
    polar_envelopes(fig, [(f"eta = {v:g}", p) for v, p in c.envs])


@reg.table("Fig. 5.19", header=["eta", "min W2 normalized", "cone (W2 < 0)", "unstable", "E_h", "E_v", "nu"])
def directional_analyses_before_flow(c):
    """Directional analyses before flow"""
    c.need([p for _, p in c.envs], "envelope/eta*.h5 (probe, w2env)")
    rows, first = envelope_rows(c.envs, lambda v: f"{v:g}")
    c.headline("first eta with a cone (graded)", fmt(first[0], "g") if first else "none", "{ch5_first_cone_eta}",
               verdict=versus(first[0], thesis_number("ch5_first_cone_eta")) if first else
               holds(False, f"no cone up to eta = {max(v for v, _ in c.envs):g}"))
    return rows


def eroded_maps(c):
    """(label, map file) of the eroded samples (stabmap/after_<run>/map.h5: one point each, at the flow's eta)."""
    out = []
    for p in sorted(files(c.dir, "stabmap/after_*/map.h5")):
        run = os.path.basename(os.path.dirname(p))[len("after_"):]
        m = re.fullmatch(r"eta([^_]+)_I([^_]+)_(\w+)", run)
        out.append((f"eroded, eta {m.group(1)}, I = {m.group(2)}, {m.group(3)}" if m else run, p))
    return out


@reg.figure("Fig. 5.19", size=(10, 4))
def stability_map(c, fig):
    """stability map of the graded sample, before and after erosion (beyond the thesis)

    The cone search (cones.mk) at the chapter's stabilized states and at new ones on the same triaxial path up to
    eta = {ours_max}, the stress ratio eta_c of the first cone (W2n < 0) bisected to {ours_tol} (dotted, its
    bracket shaded; open circles: no cone, filled: a cone); triangles: the eroded samples re-stabilized after each
    flow (graded/after/), searched at the flow's eta only: no triaxial path continues from an eroded state (that
    would take a triaxial test that starts from a stabilized anisotropic state, pipelines/README.md, "Stability
    maps"). Thesis: {ch5_first_cone_eta}."""
    m = stability_map_axes(fig, [("graded", c.path("stabmap", "graded", "map.h5"))], extra=eroded_maps(c))["graded"]
    thesis_eta = thesis_number("ch5_first_cone_eta")
    lo, hi = m.get("bracket_stable"), m.get("bracket_unstable")
    c.headline("eta_c of the first cone, bisected (graded)", stability_map_text(m), "{ch5_first_cone_eta}",
               verdict=(holds(lo < thesis_eta <= hi, f"the thesis's {thesis_eta:g} "
                              + ("in" if lo < thesis_eta <= hi else "outside") + " the bracket")
                        if m["status"] in ("bracketed", "open") else versus(hi, thesis_eta) if hi is not None
                        else holds(m["eta_max"] < thesis_eta, f"no cone up to eta = {m['eta_max']:g}")))
    return {"ours_tol": f"{m['tolerance']:g}", "ours_max": f"{m['eta_max']:g}"}


@reg.table("Fig. 5.19", header=STABILITY_MAP_COST_HEADER)
def stability_map_cost(c):
    """Stability maps of the graded sample and of the eroded samples: eta_c and the cost

    As chapter 4's table: the stress ratios visited (new states), bisection rounds, probes, wall seconds of the new
    states' preparation and of the cone searches; an eroded sample has one point, the chapter's state."""
    rows = []
    for label, p in [("graded", c.path("stabmap", "graded", "map.h5"))] + eroded_maps(c):
        m = stability_map_of(p)
        if m is not None:
            rows.append(stability_map_cost_row(label, m))
    if not rows:
        raise NotComputed("stabmap/graded/map.h5 (make stability-map)")
    return rows


def radii_of(path):
    with h5py.File(path, "r") as f:
        return np.asarray(f["particles/radius"][()], float)


def sample_mass(path):
    """Solid mass of a state file (kg)."""
    with h5py.File(path, "r") as f:
        r = np.asarray(f["particles/radius"][()], float)
        rho = float(f["material/density"][()])
    return float(np.sum(4 / 3 * np.pi * r ** 3) * rho)


def max_strain(h):
    """Largest incremental principal strain of a run's history since its first row."""
    ks = [k for k in ("strain_xx", "strain_yy", "strain_zz") if k in h]
    return max(float(np.max(np.abs(h[k] - h[k][0]))) for k in ks) if ks else None


def eroded_of(c, e, flow):
    """The mass a coupled run with extraction eroded (kg: seep's /run@eroded_mass, else the last row of its
    /history/eroded_mass; None without either) and its percentage of the mass of the run's start state
    graded/stable/eta<e>.h5 (None without it)."""
    with h5py.File(flow, "r") as f:
        eroded = run_attr(f, "eroded_mass")
        if eroded is None and "history/eroded_mass" in f and len(f["history/eroded_mass"]):
            eroded = float(f["history/eroded_mass"][-1])
    start = c.path("graded", "stable", f"eta{e:g}.h5")
    return eroded, (100 * float(eroded) / sample_mass(start) if eroded is not None and os.path.exists(start) else None)


@reg.table("Table 5.1", header=["eta", "I", "flow", "p0 (Pa)", "duration (s)", "extracted", "eroded (mg)",
                                "eroded (% of mass)", "max |d eps|", "cone before", "cone after", "restabilized"])
def table5_1(c):
    """The DEM/PFV runs with extraction of the graded sample: parameters and results

    Thesis: eta = 0.7 at I = 0.1 and eta = 0.9 at I = 0.1 and 1, each along z and x; eroded mass {ch5_eroded_fraction}
    of the particles' mass, more along z, at I = 1 and at eta = 0.9; incremental strains {ch5_flow_strain}; after the
    flow no cone remains ({ch5_restabilized})."""
    c.need([p for *_, p in c.flows], "graded/flow/eta*_I*_*.h5 (seep --extract)")
    rows = []
    for e, i, d, p in c.flows:
        key = os.path.basename(p)[:-3]
        h, _ = history(p)
        with h5py.File(p, "r") as f:
            p0, t, t0 = attr(f, "upstream_pressure"), attr(f, "time"), run_attr(f, "seep_start_time")
            ext = dataset(f, "tracking/extracted")
            eroded, frac = eroded_of(c, e, p)
        cones = []
        for env in (c.path("envelope", f"eta{e:g}.h5"), c.path("envelope", f"after_{key}.h5")):
            cones.append(cones_of(*envelope(env)) if os.path.exists(env) else None)
        before, after = cones
        restab = ("n/a" if after is None else "no (a cone remains)" if after else
                  "yes (the cone is gone)" if before else "stable before and after" if before is not None else "stable after")
        rows.append([f"{e:g}", f"{i:g}", d, fmt(p0), fmt(float(t) - float(t0) if t is not None and t0 is not None else None),
                     f"{int(np.sum(ext))} of {len(ext)}" if ext is not None else "n/a",
                     fmt(eroded * 1e6 if eroded is not None else None), fmt(frac),
                     fmt(max_strain(h)), cone_text(before) if before is not None else "n/a",
                     cone_text(after) if after is not None else "n/a", restab])
        if frac is not None:
            c.headline(f"eroded mass fraction, {key}", fmt(frac) + " % of the mass", "{ch5_eroded_fraction}",
                       verdict=versus(frac, tuple(thesis_numbers("ch5_eroded_fraction"))))
        # the thesis: the flow removes the cone of the unstable sample
        c.headline(f"restabilized by the flow, {key}", restab, "{ch5_restabilized}",
                   verdict=unknown("no directional analysis after the flow") if after is None else
                   unknown("no cone before the flow: nothing to restabilize") if not before else
                   holds(not after, "a cone remains"))
    return rows


@reg.figure("Fig. 5.22", size=(10, 4.2))
def fig5_22(c, fig):
    """shortest travel distances of all the particles in the coupled runs

    D_short = |x(t_f) - x(t_0)| (eq. 3.18) of every particle of the graded sample at eta = {eta} under I = {gradient}
    (seep /tracking) against its radius, vertical flow (left) and horizontal (right); red diamonds: particles
    extracted at the downstream wall; blue line: the mean D_short of the run per radius bin. Predictions of the
    transport model (3.3.3, mean D_short per radius): solid black, PFV pressure map on the network of all particles
    (Fig. 5.23a); dashed, linear pressure on all particles (5.23b); dot-dashed, linear pressure on the non-free
    particles (5.23c). Thesis (eta = 0.9, I = 0.1): the clouds of extracted and other particles superimpose; some
    particles travel {ch5_travel_max}, the mean is {ch5_travel_mean}; the two linear-pressure networks bound the
    coupled runs' mean."""
    e, i = c.param("CH5_TRAVEL_ETA", "0.9"), c.param("CH5_TRAVEL_GRADIENT", "0.1")
    runs = [(d, p) for fe, fi, d, p in c.flows if f"{fe:g}" == f"{float(e):g}" and f"{fi:g}" == f"{float(i):g}"]
    c.need([p for _, p in runs], f"graded/flow/eta{e}_I{i}_<z|x>.h5 (seep --extract)")
    runs.sort(key=lambda r: {"z": 0, "x": 1}.get(r[0], 2))
    for k, (d, p) in enumerate(runs):
        ax = fig.add_subplot(1, len(runs), k + 1)
        with h5py.File(p, "r") as f:
            r, ds = f["tracking/radius"][()], f["tracking/d_short"][()]
            ext = dataset(f, "tracking/extracted")
        ext = np.zeros(len(r), bool) if ext is None else np.asarray(ext, bool)
        rm = float(np.mean(r))
        ax.plot(r[~ext] / rm, ds[~ext] / rm, "x", color="C0", ms=3, alpha=0.6, label="not extracted")
        ax.plot(r[ext] / rm, ds[ext] / rm, "D", color="r", ms=4, label=f"extracted ({int(ext.sum())})")
        bins = np.quantile(r / rm, np.linspace(0, 1, 11))
        k_of = np.clip(np.digitize(r / rm, bins) - 1, 0, len(bins) - 2)
        mids = [np.mean((r / rm)[k_of == b]) for b in range(len(bins) - 1) if np.any(k_of == b)]
        means = [np.mean((ds / rm)[k_of == b]) for b in range(len(bins) - 1) if np.any(k_of == b)]
        ax.plot(mids, means, "-", color="b", lw=1.5, label="mean per radius bin")
        for name, ls, lab in ((f"pfv_{d}", "k-", "model, PFV pressure, all particles"),
                              (f"linear_{d}_all", "k--", "model, linear pressure, all particles"),
                              (f"linear_{d}_nonfree", "k-.", "model, linear pressure, non-free particles")):
            tp = c.path("travel", name + ".h5")
            if os.path.exists(tp):
                with h5py.File(tp, "r") as f:
                    trm = float(attr(f, "r_mean") or rm)
                    ax.plot(f["mean/radius"][()] / trm, f["mean/d_short"][()] / trm, ls, lw=1, label=lab)
        ax.set_title(f"flow along {d}", fontsize=9)
        ax.set_xlabel(r"$r / r_{mean}$"), ax.set_ylabel(r"$D^{short} / r_{mean}$"), ax.legend(fontsize=6)
        c.headline(f"D_short mean, max (r_mean), eta = {e}, I = {i}, along {d}",
                   f"{fmt(float(np.mean(ds)) / rm)}, {fmt(float(np.max(ds)) / rm)}", "{ch5_travel_mean}, {ch5_travel_max}",
                   verdict=worst(versus(float(np.mean(ds)) / rm, (None, thesis_number("ch5_travel_mean"))),
                                 versus(float(np.max(ds)) / rm, thesis_number("ch5_travel_max"), tol=0.25)))
    fig.tight_layout()
    return {"eta": e, "gradient": i}


@reg.figure("Fig. 5.24")
def fig5_24(c, fig):
    """eroded mass against time

    Mass of the particles extracted at the downstream wall (prediction/correction rule of 5.2.3) for every (eta, I,
    direction) of the scale (thesis: eta in {ch5_flow_etas}, I in {ch5_gradients}, flow along z and x)."""
    flows = c.need(sorted(files(c.graded, "flow/*.h5")), "graded/flow/*.h5 (seep)")
    ax = fig.add_subplot(1, 1, 1)
    for p in flows:
        with h5py.File(p, "r") as f:
            if "history/eroded_mass" in f:
                ax.plot(f["history/time"][()] - f["history/time"][0], f["history/eroded_mass"][()] * 1e6,
                        label=os.path.basename(p)[:-3])
    ax.set_xlabel("t (s)"), ax.set_ylabel("eroded mass (mg)"), ax.legend(fontsize=7)
    for p in flows:
        with h5py.File(p, "r") as f:
            if "history/eroded_mass" in f and len(f["history/eroded_mass"]):
                c.headline(f"eroded mass, {os.path.basename(p)[:-3]}", fmt(float(f["history/eroded_mass"][-1]) * 1e6) + " mg")


@reg.figure("Fig. 5.25", size=(7.5, 5))
def fig5_25(c, fig):
    """directional analysis of the bounds of the shortest mean travel distance

    Lower (dashed: pore network of all particles, Fig. 5.23b) and upper (solid: network of the non-free particles
    only, porenet --exclude-free, Fig. 5.23c) bounds of the shortest mean travel distance D_short (eq. 3.16, in
    r_mean) of a particle of radius r = {radius} r_mean (r_min of the scale's sample) against the flow direction
    theta in the (e_x, e_z) plane, linear pressure map (transport --sweep, theta = 360 k / N), for the stabilized
    graded samples at {etas}. Points: effective mean shortest travel distance of all particles (eq. 3.18, seep
    /tracking/d_short) of the coupled DEM/PFV runs at theta = 0 (flow along x) and 90 deg (along z); one marker per
    eta (round, then diamond), filled for the smallest gradient{shown}{durations}. {absent}Thesis (r =
    {sweep_radius}, eta in {ch5_flow_etas}, {sweep_directions} directions): the polar plots of both bounds are nearly
    isotropic, while the coupled runs transport more along z; the simplified model is too rough to capture that
    anisotropy."""
    etas, data, points, absent, durations = c.transport_sweep
    marks = "oDs^v"
    ax = fig.add_subplot(1, 1, 1, projection="polar")
    for i, e in enumerate(etas):
        col = f"C{i}"
        for (t, v, _, _), ls, lab in ((data[e][0], "--", "lower bound (all particles)"),
                                       (data[e][1], "-", "upper bound (non-free particles)")):
            o = np.argsort(t)
            ax.plot(np.radians(np.append(t[o], t[o][0] + 360)), np.append(v[o], v[o][0]), ls, color=col,
                    marker=".", label=f"eta = {e:g}, {lab}")
        pts = sorted(points.get(e, []))
        for t, v, gi, dr in pts:
            first = float(gi) == min(float(q[2]) for q in pts)
            ax.plot([np.radians(t)], [v], marks[i % len(marks)], color=col, ms=7, mfc=col if first else "white",
                    label=f"eta = {e:g}, DEM/PFV I = {gi} along {dr}")
    ax.set_rlim(0, None)
    ax.set_title(r"$\bar D^{short} / r_{mean}$ against $\theta$ ($\theta = 0$: $e_x$, 90: $e_z$)", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.0), fontsize=7)
    shown = "; ".join(f"eta = {e:g}: " + ", ".join(f"I = {gi} along {dr} {v:.3g}" for t, v, gi, dr in sorted(points[e]))
                      for e in etas if e in points)
    radius = sorted({f"{b[2]:g}" for pair in data.values() for b in pair})
    return {
        "radius": ", ".join(radius) or "n/a",
        "etas": ", ".join(f"eta = {e:g}" for e in etas) or "the flow stress ratios",
        "shown": f" ({shown})" if shown else "",
        "durations": (f"; flow duration {', '.join(sorted(durations))} s (thesis {VALUES['ch5_flow_duration']}): the "
                      "bounds are complete paths, so a run too short for the particles to finish their paths puts its "
                      "points inside the lower bound" if durations else ""),
        "absent": f"No coupled run at this scale for {', '.join(absent)}: no point there. " if absent else "",
    }


@reg.table("Fig. 5.25", header=["eta", "r / r_mean", "lower bound min-max", "lower max/min", "upper bound min-max",
                                "upper max/min", "DEM/PFV along x (smallest I)", "DEM/PFV along z (smallest I)"])
def transport_anisotropy(c):
    """Directional analysis of transport (Fig. 5.25), D_short in r_mean"""
    etas, data, points, _, _ = c.transport_sweep
    rows = []
    for e in etas:
        (tl, lo, rr, rm), (tu, up, _, _) = data[e]
        eff = {dr: v for t, v, gi, dr in sorted(points.get(e, []), key=lambda q: float(q[2]), reverse=True)}
        rows.append([f"{e:g}", f"{rr:g}", f"{lo.min():.3g}-{lo.max():.3g}", fmt(ratio(lo)), f"{up.min():.3g}-{up.max():.3g}",
                     fmt(ratio(up)), fmt(eff.get("x")), fmt(eff.get("z"))])
        c.headline(f"D_short bound anisotropy max/min (lower, upper), eta = {e:g}", f"{fmt(ratio(lo))}, {fmt(ratio(up))}",
                   "{transport_anisotropy}", verdict=worst(versus(ratio(lo), 1.0), versus(ratio(up), 1.0)))
    return rows


@reg.figure("Fig. 5.26", size=(6.4, 5))
def fig5_26(c, fig):
    """second-order work before and after the internal flow

    Directional analyses of the graded sample before the flow and after the flow with erosion, re-stabilized dry."""
    curves = []
    for p in c.need(sorted(files(c.dir, "envelope/after_*.h5")), "envelope/after_*.h5 (seep, probe, w2env)"):
        key = os.path.basename(p)[6:-3]
        before = c.path("envelope", key.split("_")[0] + ".h5")
        if os.path.exists(before) and ("before " + key.split("_")[0], before) not in curves:
            curves.append(("before " + key.split("_")[0], before))
        curves.append(("after " + key, p))
    polar_envelopes(fig, curves)


# ParaView pictures (pipelines/report/render.py, rendered by chapter5.mk into
# pictures/).

def _loose_chains(c):
    return files(c.dir, "loose/chains_*.h5")


@reg.picture("Fig. 5.4")
def fig5_4(c):
    """the loose sample by coordination number before and after the flows (ParaView)

    Particles of the loose sample without rattlers coloured by their coordination number Z_c (walls included)
    before the flow and at the end of each coupled flow (blue Z_c < 3, white Z_c = 3, red Z_c > 3, as Fig. 3.19).
    ParaView: loose/chains_<d>.xmf, first and last time step, colour by coordination. Thesis: the sample
    collapses along z whatever the flow direction."""
    c.need(_loose_chains(c), "loose/chains_*.h5 (seep, chains)")
    return c.rendered("pictures/fig5_4.png", "render.py coordination")


@reg.picture("Fig. 5.8")
def fig5_8(c):
    """the particles by kinetic energy over each flow (ParaView)

    Particles coloured by their kinetic energy (log scale) at up to six saved states of each coupled flow (one row
    per flow direction, time from the flow's start), those above E_c* = 1e-8 J opaque (their count in each
    title), with the control volumes of Fig. 5.15 outlined (b1 blue, b2 red; none without an outburst).
    ParaView: loose/chains_<d>.xmf, colour by kinetic_energy (log), Threshold kinetic_energy >= 1e-8; the boxes
    of loose/box_<d>_<k>.txt (Sources > Box). Thesis: two bursts of kinetic energy before the collapse
    (E_c* = 1e-6 J for the second, vertical burst)."""
    c.need(_loose_chains(c), "loose/chains_*.h5 (seep, chains)")
    return c.rendered("pictures/fig5_8.png", "render.py kinetic")


@reg.picture("Fig. 5.13")
def fig5_13(c):
    """force chains before the collapse (ParaView)

    The force chains of the loose sample before the flow as tubes through the centres of consecutive members,
    coloured by sigma_1; the other particles transparent. ParaView: loose/chains_<d>.xmf, block chain_links,
    Tube."""
    c.need(_loose_chains(c), "loose/chains_*.h5 (seep, chains)")
    return c.rendered("pictures/fig5_13.png", "render.py chains")


@reg.picture("Fig. 5.17")
def fig5_17_picture(c):
    """the graded sample (ParaView)

    The widely graded sample after preparation, spheres coloured by r / r_mean. ParaView: graded/sample.xmf."""
    c.need([p for p in [c.path("graded", "sample.h5")] if os.path.exists(p)], "graded/sample.h5 (gen-sample)")
    return c.rendered("pictures/fig5_17.png", "render.py radius")


@reg.picture("Fig. 5.23")
def fig5_23(c):
    """the pore networks of all and of the non-free particles (ParaView)

    The constrictions of the pore network built from all particles (thesis (a) with the PFV pressure map, (b) with
    the linear map: the same network) and from the non-free particles only (c), as cylinders between the pore
    centres (radius half the constriction's), lighter for larger, at the first stress ratio of the flows; the
    pressure maps are not drawn. ParaView: porenet/eta<v>_all.xmf and porenet/eta<v>_nonfree.xmf, grid
    constrictions, Tube. Thesis: without the free particles, fewer and larger pores and constrictions."""
    c.need(files(c.dir, "porenet/eta*_nonfree.h5"), "porenet/eta*_nonfree.h5 (porenet --exclude-free)")
    return c.rendered("pictures/fig5_23.png", "render.py constrictions")


@reg.table("Fig. 5.1", header=GRADING_ERODED_HEADER)
def internal_stability_loose(c):
    """Internal stability of the loose sample's grading (5.1) before and after each flow

    porenet's /grading (thesis sec. 2.1.1: Kezdi {kezdi_rule}, Kenney and Lau {kenney_lau_rule}; Li and Fannin 2008)
    of chapter 4's sample without rattlers at the studied eta (chapter 4's grading/norattlers/eta<v>.h5). The flows
    of 5.1 extract no particle: a flow whose state has the same radii has the same criteria. The thesis assesses
    none of its samples one by one: {psd_internal_stability}."""
    net = os.path.join(c.chapter4, "grading", "norattlers", f"eta{c.loose_eta}.h5")
    state = os.path.join(c.chapter4, "norattlers", f"eta{c.loose_eta}.h5")
    c.need([net] if os.path.exists(net) else [],
           f"chapter 4's grading/norattlers/eta{c.loose_eta}.h5 (erode --remove-rattlers, porenet)")
    before = f"eta = {c.loose_eta}, rattlers removed, before the flows"
    states = [(before, net, 0.0)]
    r0 = np.sort(radii_of(state)) if os.path.exists(state) else None
    for p in c.loose:
        d = os.path.basename(p)[len("flow_"):-3]
        r = np.sort(radii_of(p))
        same = r0 is not None and len(r) == len(r0) and np.array_equal(r, r0)
        lost = 100 * (1 - float(np.sum(r ** 3)) / float(np.sum(r0 ** 3))) if r0 is not None and len(r0) else None
        # the same radii: the criteria of the state before; else not computed (no porenet of that state)
        states.append((f"after the flow along {d}" + (" (the same radii)" if same else ""), net if same else None, lost))
    rows, _ = grading_rows(states, lambda label, key: "not assessed" + (
        "; " + cite("psd_internal_stability") if label == before and key == "kezdi" else ""), eroded=True)
    return rows


@reg.table("Fig. 5.24", header=GRADING_ERODED_HEADER)
def internal_stability_graded(c):
    """Internal stability of the graded sample's grading before and after each flow, beside its eroded mass

    porenet's /grading (thesis sec. 2.1.1: Kezdi {kezdi_rule}, Kenney and Lau {kenney_lau_rule}; Li and Fannin 2008)
    before each flow (the pore network of its start state, porenet/eta<v>_all.h5) and after it (the eroded sample,
    grading/graded/flow/<run>.h5), with the mass the flow eroded (% of its start state's; Table 5.1). Thesis:
    {ch5_internal_stability} (sec. 5.2.1), eroded {ch5_eroded_fraction}."""
    etas = sorted({e for e, *_ in c.flows} | {number("eta{}_all.h5", p) for p in files(c.dir, "porenet/eta*_all.h5")}
                  - {None})
    states = []
    for e in etas:
        states.append((f"eta = {e:g}, before the flows", c.path("porenet", f"eta{e:g}_all.h5"), 0.0))
        for fe, i, d, p in c.flows:
            if fe == e:
                key = os.path.basename(p)[:-3]
                states.append((f"after {key} (I = {i:g} along {d})", c.path("grading", "graded", "flow", key + ".h5"),
                               eroded_of(c, e, p)[1]))
    c.need([p for _, p, _ in states if os.path.exists(p)],
           "porenet/eta*_all.h5, grading/graded/flow/*.h5 (porenet before and after seep --extract)")
    befores = {label for label, *_ in states if label.endswith("before the flows")}
    thesis_of = lambda label, key: (cite("ch5_internal_stability") if label in befores and key != "li_fannin"
                                    else "not assessed")
    rows, found = grading_rows(states, thesis_of, eroded=True)
    g = next((found[label] for label, *_ in states if label in befores and found[label]), None)
    if g is not None:  # every state before a flow has the sample's radii: its verdicts once
        for key, name, value in (("kezdi", "Kezdi", "kezdi_ratio"), ("kenney_lau", "Kenney-Lau", "kenney_lau_min_h_over_f")):
            c.headline(f"graded sample before the flows: {name}", f"{fmt(g.get(value), '.3g')} ({g.get(key + '_verdict')})",
                       "{ch5_internal_stability}",
                       verdict=holds(g.get(key + "_verdict") == "stable", "internally unstable by this criterion"))
    for label, *_ in states:
        if label not in befores and found[label]:
            c.headline(f"internal stability {label}", found[label].get("verdict"))
    return rows
