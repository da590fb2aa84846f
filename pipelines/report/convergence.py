"""The convergence ladders (`make convergence`, pipelines/convergence.mk): the
headline numbers of the decisive experiments of chapters 3-5 against the
sample size N (and chapter 4's against F_unb), each rung the chapter's own
experiment in out/convergence/<scale>/n<N>_s<k>[_f<F>]/ (draw k: the
chapter's seed + k), with the thesis value as a line and the recorded
thesis-scale runs of pipelines/convergence/thesis_rung.tsv beside them.

The numbers are taken as the chapter reports take them: the chapter's own
table and figure functions run on the rung's directory (chapter3.samples,
chained_fraction and constriction_radius; chapter5.fig5_3's collapse
strain), or the attribute its report reads (sample void ratio, triaxial
peak, /@w2_normalized of a probe, /run@delayed_strain_zz of a stabilized
state).

Verdicts. The seed spread at N is the range (max - min) of the draws at the
nearest drawn rung N_d, scaled by sqrt(N_d / N) to N (the fluctuation of a
mean over N grains; a rung with its own draws uses its own range). A number
has stopped moving at N when every later change of the mean over draws, from
one rung to the next, lies within the spread at the smaller of the two; it
has converged at the scale's own N (the chapter's count) when it stopped
moving at or below it. It converges to the thesis value when the largest
rung agrees with it (within 15 %, or inside the thesis's range, or of the
thesis's sign); otherwise the report says whether the distance to it shrank
from the smallest rung to the largest."""
import math
import os
import re
from functools import cached_property

import h5py
import matplotlib.figure
import numpy as np

import chapter3
import chapter5
from common import fmt
from h5util import attr, history, run_attr
from ledger import Context, NotComputed, Registry, reference
from thesis import Item, VALUES, number as thesis_number, numbers as thesis_numbers

THESIS_RUNG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "convergence", "thesis_rung.tsv")
RUNG = re.compile(r"^n(\d+)_s(\d+)(?:_f([0-9.eE+-]+))?$")


class Rung:
    def __init__(self, root, name, scale):
        m = RUNG.match(name)
        self.name, self.n, self.draw, self.funb = name, int(m.group(1)), int(m.group(2)), m.group(3)
        self.dir, self.scale = os.path.join(root, name), scale

    def chapter(self, ch):
        return os.path.join(self.dir, f"chapter{ch}", self.scale)

    def param(self, ch, name):
        p = os.path.join(self.chapter(ch), ".params", name + ".param")
        return open(p).read().strip() if os.path.exists(p) else None

    def times(self):
        """experiment -> (wall s, files made, files) of time_<experiment>.tsv (convergence.mk)."""
        out = {}
        for x in ("ch4", "loose", "ch3"):
            p = os.path.join(self.dir, f"time_{x}.tsv")
            if os.path.exists(p):
                row = open(p).read().split("\n")[1].split("\t")
                out[x] = (float(row[1]), int(row[2]), int(row[3]))
        return out


def _quiet(fn, ctx, *args):
    """Runs a chapter's table or figure function on ctx; (its result, {headline quantity: text})."""
    out = fn(ctx, *args)
    return out, {q: o for q, o, *_ in ctx._heads}


def _float(text):
    m = re.match(r"\s*([-+0-9.eE]+)", str(text))
    try:
        return float(m.group(1)) if m else None
    except ValueError:
        return None


# Extractors: rung -> {series label: value}. Each reads what its chapter's report reads.
def ch4_sample(r):
    p = os.path.join(r.chapter(4), "sample.h5")
    if not os.path.exists(p):
        return {}
    with h5py.File(p, "r") as f:
        return {"sample": attr(f, "void_ratio")}


def ch4_peak(r):
    p = os.path.join(r.chapter(4), "triaxial.h5")
    return {"triaxial": float(np.max(history(p)[0]["eta"]))} if os.path.exists(p) else {}


def _probes(r):
    """(eta, theta, probe file) of the rung's chapter 4 probes."""
    out = []
    d = os.path.join(r.chapter(4), "probe")
    for e in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        if not re.fullmatch(r"eta[0-9.]+", e):
            continue
        for t in os.listdir(os.path.join(d, e)):
            m = re.fullmatch(r"theta([0-9.]+)\.h5", t)
            if m:
                out.append((float(e[3:]), float(m.group(1)), os.path.join(d, e, t)))
    return sorted(out)


def w2n_label(eta, theta):
    return f"eta = {eta:g}, theta = {theta:g} deg"


def ch4_w2n(r):
    out = {}
    for e, t, p in _probes(r):
        with h5py.File(p, "r") as f:
            out[w2n_label(e, t)] = attr(f, "w2_normalized")
    return out


CONE_THETA = float(thesis_number("micro_theta"))  # the thesis's unstable direction, 210.5 deg


def ch4_first_unstable(r):
    """The first eta of the rung's states whose probe along 210.5 deg has W2n < 0 (None: none is, or no such probe)."""
    at = sorted((e, p) for e, t, p in _probes(r) if abs(t - CONE_THETA) < 1e-6)
    if not at:
        return {}
    for e, p in at:
        with h5py.File(p, "r") as f:
            if attr(f, "w2_normalized") < 0:
                return {"first": e}
    return {"first": float("nan")}


def ch4_delayed(r):
    out = {}
    d = os.path.join(r.chapter(4), "stable")
    for n in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        m = re.fullmatch(r"eta([0-9.]+)\.h5", n)
        if m:
            with h5py.File(os.path.join(d, n), "r") as f:
                out[f"eta = {float(m.group(1)):g}"] = run_attr(f, "delayed_strain_zz")
    return out


def loose_collapse(r):
    d = r.chapter(5)
    if not os.path.isdir(os.path.join(d, "loose")):
        return {}
    ctx = chapter5.Chapter5(d)
    if not ctx.loose:
        return {}
    _, heads = _quiet(chapter5.fig5_3, ctx, matplotlib.figure.Figure())
    out = {}
    for q, o in heads.items():
        m = re.match(r"largest \|d eps_zz\| of the flow along (\S+) ", q)
        if m:
            out[f"flow along {m.group(1)}"] = _float(o)
    return out


def _ch3(r, fn, col):
    d = r.chapter(3)
    if not os.path.isdir(d):
        return {}
    try:
        out, _ = _quiet(fn, chapter3.Chapter3(d))
    except NotComputed:
        return {}
    rows = out[1] if isinstance(out, tuple) else out
    return {row[0]: _float(row[col]) for row in rows}


def ch3_void_ratio(r):
    return {f"target e = {k}": v for k, v in _ch3(r, chapter3.samples, 1).items()}


def ch3_chained(r):
    return {f"target e = {k}": v for k, v in _ch3(r, chapter3.chained_fraction, 1).items()}


def ch3_constriction(r):
    return {f"target e = {k.split('_strain')[0][1:]}": v for k, v in _ch3(r, chapter3.constriction_radius, 1).items()
            if k.endswith("_strain0")}


def ch3_thesis_void_ratio(label, targets):
    """The thesis's void ratio of the same rank (loose, medium, dense) as the scale's target in label."""
    t = float(label.split("= ")[1])
    order = sorted(targets, reverse=True)
    want = sorted(thesis_numbers("ch3_void_ratios"), reverse=True)
    k = min(range(len(order)), key=lambda i: abs(order[i] - t))
    return want[k] if k < len(want) else None


class Quantity:
    """A headline number of the ladder: key (thesis_rung.tsv's), title, unit, experiment, extractor (rung ->
    {series: value}), thesis(series) -> a number, a range (lo, hi), ('sign', +1/-1) or None, its text, the format
    of values, whether it is on the tolerance ladder (chapter 4's)."""

    def __init__(self, key, title, unit, experiment, extract, thesis=None, thesis_text="", spec=".3g",
                 scale=1.0, funb=False, zero=False):
        self.key, self.title, self.unit, self.experiment, self.extract = key, title, unit, experiment, extract
        self.thesis, self.thesis_text, self.spec, self.scale, self.funb, self.zero = (
            thesis or (lambda s, c: None), thesis_text, spec, scale, funb, zero)


def _w2n_thesis(series, c):
    """The thesis's sign of W2 along 210.5 deg: negative at its first cone (eta = 0.45) and above, positive below
    (4.2.2); along 30.5 deg positive (stable) everywhere it is shown."""
    m = re.match(r"eta = ([0-9.]+), theta = ([0-9.]+) deg", series)
    e, t = float(m.group(1)), float(m.group(2))
    if abs(t - CONE_THETA) < 1e-6:
        first = float(thesis_number("first_cone_eta"))
        if e < first - 1e-9:
            return ("sign", +1)
        if abs(e - first) < 1e-9:
            return ("sign", -1)
    if abs(t - 30.5) < 1e-6:
        return ("sign", +1)
    return None


QUANTITIES = [
    Quantity("ch4_void_ratio", "chapter 4: void ratio of the sample at 20 kPa", "", "ch4", ch4_sample,
             lambda s, c: float(thesis_number("ch4_void_ratio")), "{ch4_void_ratio}", funb=True),
    Quantity("ch4_peak_eta", "chapter 4: peak stress ratio of the triaxial test", "", "ch4", ch4_peak, funb=True),
    Quantity("ch4_w2n", "chapter 4: normalized second-order work of the 5 kPa probe", "", "ch4", ch4_w2n,
             _w2n_thesis, "{first_cone_eta} is the first eta with a cone, {first_cone_direction}",
             spec=".3g", funb=True, zero=True),
    Quantity("ch4_first_unstable_eta", "chapter 4: first eta of the ladder's states unstable along 210.5 deg", "",
             "ch4", ch4_first_unstable, lambda s, c: float(thesis_number("first_cone_eta")), "{first_cone_eta}",
             spec="g", funb=True),
    Quantity("ch4_delayed_strain_zz", "chapter 4: delayed axial strain of the stabilization", "", "ch4",
             ch4_delayed, spec=".2e", funb=True, zero=True),
    Quantity("ch5_collapse_strain", "chapter 5.1: |d eps_zz| of the loose sample under I = 0.1", "%", "loose",
             loose_collapse, lambda s, c: tuple(thesis_numbers("ch5_collapse_strain")), "{ch5_collapse_strain}"),
    Quantity("ch3_void_ratio", "chapter 3: void ratios after preparation", "", "ch3", ch3_void_ratio,
             lambda s, c: ch3_thesis_void_ratio(s, c.ch3_targets), "{ch3_void_ratios}"),
    Quantity("ch3_chained_fraction", "chapter 3: chained fraction at the isotropic state", "%", "ch3", ch3_chained,
             lambda s, c: tuple(thesis_numbers("chained_fraction")), "{chained_fraction}", spec=".1f"),
    Quantity("ch3_constriction_mode", "chapter 3: constriction mode at the isotropic state", "r_mean", "ch3",
             ch3_constriction, lambda s, c: float(thesis_number("constriction_mode")), "{constriction_mode}"),
]


def read_thesis_rung(path=THESIS_RUNG):
    """The recorded thesis-scale runs: [{quantity, series, n, value, funb, command, date, commit, wall, note}]."""
    if not os.path.exists(path):
        return []
    lines = [ln for ln in open(path).read().split("\n") if ln.strip() and not ln.startswith("#")]
    head = lines[0].split("\t")
    rows = [dict(zip(head, ln.split("\t"))) for ln in lines[1:]]
    for r in rows:
        r["n"], r["value"] = int(r["n"]), float(r["value"])
    return rows


class Convergence(Context):
    @cached_property
    def scale(self):
        return os.path.basename(os.path.abspath(self.dir))

    def param(self, name):
        p = self.path(".params", name + ".param")
        return open(p).read().split() if os.path.exists(p) else None

    @cached_property
    def rungs(self):
        """The ladder's rungs (CONV_RUNGS), those with a directory."""
        names = self.param("CONV_RUNGS")
        if names is None:
            names = [n for n in os.listdir(self.dir) if RUNG.match(n)] if os.path.isdir(self.dir) else []
        rungs = [Rung(self.dir, n, self.scale) for n in names if RUNG.match(n) and os.path.isdir(self.path(n))]
        return sorted(rungs, key=lambda r: (r.funb is not None, r.n, r.draw, float(r.funb or 0)))

    @cached_property
    def ch3_targets(self):
        return sorted({float(s.split("= ")[1]) for r in self.rungs for s in ch3_void_ratio(r)})

    @cached_property
    def own_n(self):
        """The scale's own count of each experiment (the chapters' CH3_COUNT, CH4_COUNT)."""
        out = {}
        for x, name in (("ch4", "CH4_COUNT"), ("loose", "CH4_COUNT"), ("ch3", "CH3_COUNT")):
            p = self.param("CONV_OWN_" + name)
            out[x] = int(p[0]) if p else None
        return out

    @cached_property
    def values(self):
        """quantity key -> series -> [(rung, value)]."""
        out = {}
        for q in QUANTITIES:
            s = {}
            for r in self.rungs:
                for label, v in q.extract(r).items():
                    if v is not None:
                        s.setdefault(label, []).append((r, float(v) * q.scale))
            out[q.key] = s
        return out

    @cached_property
    def recorded(self):
        return read_thesis_rung()

    def own_funb(self, rung):
        """A rung's chapter 4 F_unb: its tolerance rung's F, else the probes' (CH4_PROBE_FUNB of the rung)."""
        return float(rung.funb) if rung.funb else _float(rung.param(4, "CH4_PROBE_FUNB") or "nan")


def ladder(points):
    """[(N, [values of the draws])] of the count ladder (draw rungs grouped; tolerance rungs left out)."""
    by_n = {}
    for r, v in points:
        if r.funb is None and math.isfinite(v):
            by_n.setdefault(r.n, []).append(v)
    return sorted(by_n.items())


def spreads(lad):
    """The seed spread at each rung of a ladder (module docstring): its own range with two draws or more, else the
    nearest drawn rung's range scaled by sqrt(N_d / N); None when no rung has two draws."""
    drawn = [(n, max(v) - min(v)) for n, v in lad if len(v) > 1]
    out = []
    for n, v in lad:
        if len(v) > 1:
            out.append(max(v) - min(v))
        elif drawn:
            nd, s = min(drawn, key=lambda d: abs(math.log(d[0] / n)))
            out.append(s * math.sqrt(nd / n))
        else:
            out.append(None)
    return out


def stops_moving(lad):
    """(N at which the mean stops moving, or a reason) for a ladder [(N, values)]."""
    if len(lad) < 2:
        return None, "one rung"
    sp = spreads(lad)
    if all(s is None for s in sp):
        return None, "no seed spread (one draw per rung)"
    means = [float(np.mean(v)) for _, v in lad]
    moved = [abs(means[i] - means[i - 1]) > sp[i - 1] for i in range(1, len(lad))]
    if moved[-1]:
        return None, f"still moving at N = {lad[-1][0]:,}"
    j = len(moved)
    while j > 0 and not moved[j - 1]:
        j -= 1
    return lad[j][0], f"N = {lad[j][0]:,}"


def agrees(value, thesis):
    """Whether a value agrees with a thesis value (number within 15 %, range, sign); None without one."""
    if thesis is None or value is None or not math.isfinite(value):
        return None
    if isinstance(thesis, tuple) and thesis and thesis[0] == "sign":
        return value * thesis[1] > 0
    if isinstance(thesis, tuple):
        return thesis[0] <= value <= thesis[1]
    return abs(value / thesis - 1) <= 0.15 if thesis else value == 0


def distance(value, thesis):
    if isinstance(thesis, tuple) and thesis and thesis[0] == "sign":
        return max(0.0, -value * thesis[1])
    if isinstance(thesis, tuple):
        return max(thesis[0] - value, 0.0, value - thesis[1])
    return abs(value - thesis)


def thesis_verdict(lad, thesis):
    """Converges to the thesis value: agreement at the largest rung, else whether the distance shrank."""
    if thesis is None:
        return "no thesis value"
    if not lad:
        return "no value"
    means = [float(np.mean(v)) for _, v in lad]
    if agrees(means[-1], thesis):
        k = len(means)
        while k > 0 and agrees(means[k - 1], thesis):
            k -= 1
        return f"agrees from N = {lad[k][0]:,}"
    d0, d1 = distance(means[0], thesis), distance(means[-1], thesis)
    s0 = spreads(lad)[0] or 0.0
    if len(lad) > 1 and d0 - d1 > s0:  # closer by more than the first rung's seed spread
        return f"differs at N = {lad[-1][0]:,}; moving towards it (distance {d0:.4g} -> {d1:.4g})"
    return f"differs at N = {lad[-1][0]:,}" + (f"; not moving towards it (distance {d0:.4g} -> {d1:.4g})"
                                              if len(lad) > 1 else "")


def thesis_text(t):
    if t is None:
        return "-"
    if isinstance(t, tuple) and t and t[0] == "sign":
        return "W2n > 0 (stable)" if t[1] > 0 else "W2n < 0 (a cone)"
    if isinstance(t, tuple):
        return f"{t[0]:g}-{t[1]:g}"
    return f"{t:g}"


FIGURES = ([Item(f"Fig. {k + 1}", q.title + " against N", "data", None) for k, q in enumerate(QUANTITIES)]
           + [Item(f"Fig. {len(QUANTITIES) + 1}", "chapter 4's numbers against F_unb", "data", None),
              Item("Table 1", "every number per rung: stops moving at N, converged at the scale's N, converges to "
                   "the thesis value", "data", None),
              Item("Table 2", "the rungs: count, draw, seeds, tolerance, wall time per experiment", "data", None),
              Item("Table 3", "the recorded thesis-scale runs (not recomputed): command, date, commit, wall time",
                   "data", None)])
HEADING = ("Convergence ladders",
           "The decisive experiments of chapters 3-5 at a ladder of sample sizes N (several draws of the random"
           " packing at the small rungs: their spread is the error bar of one packing) and chapter 4's at a ladder"
           " of tolerances F_unb; each rung the chapter's own experiment (<code>make convergence</code>,"
           " pipelines/convergence.mk) with only the count, the seed and the tolerance changed. Thesis values as"
           " lines; the recorded thesis-scale runs (pipelines/convergence/thesis_rung.tsv, the thesis's N, size and"
           " F_unb 1e-5: not recomputed, and not at this scale's rates and tolerances) as stars. Verdicts:"
           " pipelines/report/convergence.py.")

reg = Registry("convergence", Convergence, figures=FIGURES)
reg.heading = HEADING


def draw_quantity(c, fig, q):
    series = c.values[q.key]
    c.need([r.dir for s in series.values() for r, _ in s], f"the ladder's {q.experiment} rungs (make convergence)")
    ax = fig.add_subplot(1, 1, 1)
    rec = [r for r in c.recorded if r["quantity"] == q.key]
    for k, (label, pts) in enumerate(sorted(series.items())):
        col = f"C{k % 10}"
        lad = ladder(pts)
        ns = [n for n, _ in lad]
        for n, v in lad:
            ax.plot([n] * len(v), v, "o", color=col, ms=4, alpha=0.6)
            if len(v) > 1:
                ax.vlines(n, min(v), max(v), color=col, lw=2, alpha=0.5)
        ax.plot(ns, [np.mean(v) for _, v in lad], "-", color=col, label=label)
        # draws where the number is undefined (no state unstable): crosses along the top
        none = [r.n for r, v in pts if r.funb is None and not math.isfinite(v)]
        if none:
            ax.plot(none, [0.97] * len(none), "x", color=col, ms=7, transform=ax.get_xaxis_transform(),
                    label=f"{label}: none")
        t = q.thesis(label, c)
        if isinstance(t, tuple) and t and t[0] != "sign":
            reference(ax.axhspan(t[0], t[1], color=col, alpha=0.12))
        elif t is not None and not isinstance(t, tuple):
            reference(ax.axhline(t, color=col, ls="--", lw=1))
        for r in rec:
            if r["series"] == label:
                ax.plot([r["n"]], [r["value"]], "*", color=col, ms=11, mec="k", mew=0.5)
    if rec:
        ax.plot([], [], "*", color="0.5", ms=11, mec="k", mew=0.5, label="recorded thesis-scale run")
    if q.zero:
        reference(ax.axhline(0, color="r", ls=":", lw=1))
    ax.set_xscale("log")
    ax.set_xlabel("N (particles)")
    ax.set_ylabel(q.title.split(": ", 1)[1] + (f" ({q.unit})" if q.unit else ""))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.grid(alpha=0.3)


def _make_figure(q, idx):
    def fn(c, fig):
        draw_quantity(c, fig, q)
    fn.__name__ = q.key
    fn.__doc__ = (f"{q.title} against N\n\nThe draws of each rung as points, their range as a bar, the mean over"
                  f" draws as the line; dashed or shaded: the thesis value ({q.thesis_text or 'none stated'});"
                  " stars: the recorded thesis-scale runs." + (" Dotted red: zero." if q.zero else ""))
    reg.figure(f"Fig. {idx}")(fn)


for _k, _q in enumerate(QUANTITIES):
    _make_figure(_q, _k + 1)


@reg.figure(f"Fig. {len(QUANTITIES) + 1}", size=(11, 7))
def tolerance(c, fig):
    """chapter 4's numbers against F_unb

    The tolerance ladder of chapter 4 (every F_unb of the sample, the triaxial test, the stabilization and the
    probes set to F) at one N and draw 0; the scale's own tolerance is the rung n<N>_s0. Stars: the recorded
    thesis-scale runs (F_unb 1e-5, 10,000 spheres). Dotted red: zero."""
    qs = [q for q in QUANTITIES if q.funb]
    funb_rungs = [r for r in c.rungs if r.funb]
    c.need([r.dir for r in funb_rungs], "the tolerance rungs n<N>_s0_f<F> (CONV_FUNBS, make convergence)")
    n = funb_rungs[0].n
    rungs = [r for r in c.rungs if r.n == n and r.draw == 0]
    for k, q in enumerate(qs):
        ax = fig.add_subplot(2, (len(qs) + 1) // 2, k + 1)
        series = c.values[q.key]
        for j, (label, pts) in enumerate(sorted(series.items())):
            p = sorted((c.own_funb(r), v) for r, v in pts if r in rungs and math.isfinite(v))
            if p:
                ax.plot([f for f, _ in p], [v for _, v in p], "o-", color=f"C{j % 10}", label=label, ms=4)
            none = [c.own_funb(r) for r, v in pts if r in rungs and not math.isfinite(v)]
            if none:  # undefined at that tolerance (no state unstable): crosses along the top
                ax.plot(none, [0.97] * len(none), "x", color=f"C{j % 10}", ms=7, transform=ax.get_xaxis_transform(),
                        label=f"{label}: none")
            for r in c.recorded:
                if r["quantity"] == q.key and r["series"] == label:
                    ax.plot([float(r["funb"])], [r["value"]], "*", color=f"C{j % 10}", ms=10, mec="k", mew=0.5)
        if q.zero:
            reference(ax.axhline(0, color="r", ls=":", lw=1))
        ax.set_xscale("log")
        ax.invert_xaxis()
        ax.set_xlabel("F_unb")
        ax.set_title(q.title.split(": ", 1)[1], fontsize=8)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    fig.suptitle(f"N = {n:,}, draw 0", fontsize=9)
    fig.tight_layout()


def _cell(lad, n, spec, pts=()):
    v = dict(lad).get(n)
    if not v:  # a rung whose number is undefined (no state unstable along 210.5 deg): none
        return "none" if any(r.n == n and r.funb is None for r, _ in pts) else "-"
    s = format(float(np.mean(v)), spec)
    s += f" ({format(min(v), spec)} to {format(max(v), spec)}, {len(v)} draws)" if len(v) > 1 else ""
    undefined = sum(1 for r, x in pts if r.n == n and r.funb is None and not math.isfinite(x))
    return s + (f"; none in {undefined} more draw{'s' if undefined > 1 else ''}" if undefined else "")


@reg.table("Table 1")
def numbers(c):
    """Every number per rung

    Per number and series: the mean over the draws of each rung of the count ladder (with the range over the
    draws), the tolerance ladder's values, the recorded thesis-scale run, the thesis value; whether it stopped
    moving (every later change within the seed spread) and at which N, whether it had converged at the scale's
    own N, and whether it converges to the thesis value (module docstring of pipelines/report/convergence.py)."""
    c.need([r.dir for r in c.rungs], "the ladder's rungs (make convergence)")
    ns = sorted({r.n for r in c.rungs if r.funb is None})
    # the tolerance ladder: its rungs and the rung n<N>_s0 at the scale's own tolerance
    tol = [r for r in c.rungs if r.funb]
    tol += [r for r in c.rungs if tol and r.funb is None and r.n == tol[0].n and r.draw == 0]
    fr = sorted({c.own_funb(r) for r in tol}, reverse=True)
    head = (["number", "series"] + [f"N = {n:,}" for n in ns] + [f"F_unb {f:g}" for f in fr]
            + ["recorded thesis-scale run", "thesis", "stops moving at", "converged at the scale's N",
               "converges to the thesis value"])
    rows, tally = [], dict(n=0, stopped=0, thesis=0, agree=0)
    for q in QUANTITIES:
        own = c.own_n.get(q.experiment)
        for label, pts in sorted(c.values[q.key].items()):
            lad = ladder(pts)
            n_stop, why = stops_moving(lad)
            t = q.thesis(label, c)
            # rungs where the number is undefined in every draw (no state unstable): a change of its own
            undefined = sorted({r.n for r, v in pts if r.funb is None} - {n for n, _ in lad})
            if undefined and not lad:  # none at every rung: it does not move
                n_stop, why = undefined[0], f"none at every N (N = {undefined[0]:,})"
            elif undefined and undefined[-1] > lad[0][0]:
                n_stop, why = None, "still moving: none at N = " + ", ".join(f"{n:,}" for n in undefined)
            rec = [r for r in c.recorded if r["quantity"] == q.key and r["series"] == label]
            recs = "; ".join(f"{format(r['value'], q.spec)} (N = {r['n']:,}, F_unb {r['funb']}, {r['date']})"
                             for r in rec) or "-"
            ftol = []
            for f in fr:
                v = [x for r, x in pts if r in tol and c.own_funb(r) == f]
                ftol.append(("none" if not math.isfinite(v[0]) else format(v[0], q.spec)) if v else "-")
            if n_stop is None:
                conv = "no" if why.startswith("still") else "not known: " + why
            elif own is None:
                conv = "not known (the scale's N not recorded)"
            else:
                conv = "yes" if n_stop <= own else f"no (stops at N = {n_stop:,} > {own:,})"
            tv = thesis_verdict(lad, t)
            if undefined and t is not None and (not lad or undefined[-1] > lad[-1][0]):
                tv = f"differs at N = {undefined[-1]:,} (none)"
            if rec and t is not None:
                tv += "; the recorded run " + ("agrees" if agrees(rec[0]["value"], t) else "differs")
            rows.append([q.title.split(": ", 1)[0] + ": " + q.title.split(": ", 1)[1]
                         + (f" ({q.unit})" if q.unit else ""), label]
                        + [_cell(lad, n, q.spec, pts) for n in ns] + ftol
                        + [recs, thesis_text(t), why, conv, tv])
            tally["n"] += 1
            tally["stopped"] += conv == "yes"
            if t is not None:
                tally["thesis"] += 1
                tally["agree"] += tv.startswith("agrees")
    c.headline("numbers converged at the scale's N (stopped moving at or below it)",
               f"{tally['stopped']} of {tally['n']}")
    c.headline("numbers agreeing with the thesis value at the largest rung", f"{tally['agree']} of {tally['thesis']}")
    return head, rows


@reg.table("Table 2", header=["rung", "N", "draw", "seeds (ch3, ch4)", "F_unb (ch4)", "experiment", "wall (s)",
                              "files made / files"])
def rungs(c):
    """The rungs

    Each rung's directory, its count, draw, the seeds of chapters 3 and 4 (the chapter's seed + draw), chapter 4's
    tolerance and, per experiment, the wall time of its sub-make when it last made files
    (time_<experiment>.tsv, written by convergence.mk on a machine shared with other jobs) and how many of the
    experiment's files it made then."""
    rows = []
    for r in c.need(c.rungs, "the ladder's rungs (make convergence)"):
        seeds = f"{r.param(3, 'CH3_SEED') or '-'}, {r.param(4, 'CH4_SEED') or '-'}"
        for x, (wall, made, n) in sorted(r.times().items()):
            rows.append([r.name, f"{r.n:,}", r.draw, seeds, fmt(c.own_funb(r), "g"), x, f"{wall:.1f}", f"{made} / {n}"])
    tot = sum(w for r in c.rungs for w, _, _ in r.times().values())
    c.headline("wall time of the ladder's sub-makes (s, as last recorded)", f"{tot:.0f}")
    return rows


@reg.table("Table 3", header=["number", "series", "N", "F_unb", "value", "command", "date", "commit", "wall", "note"])
def recorded(c):
    """The recorded thesis-scale runs

    Runs made outside the pipeline at the thesis's N, size and tolerance (pipelines/README.md, "At the thesis
    scale"), as committed in pipelines/convergence/thesis_rung.tsv: read, not recomputed."""
    rows = c.recorded
    if not rows:
        raise NotComputed("pipelines/convergence/thesis_rung.tsv")
    return [[r["quantity"], r["series"], f"{r['n']:,}", r["funb"], f"{r['value']:g}", r["command"], r["date"],
             r["commit"], r["wall"], r.get("note", "")] for r in rows]
