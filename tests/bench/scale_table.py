#!/usr/bin/env python3
"""The cost curves of `make bench-scale` (tests/bench/bench_scale.mk).

    scale_table.py RESULTS --table OUT.md --plot OUT.svg [--lammps LAMMPS]
        RESULTS: the lines of scale-bench (key=value fields, one packing and
        measure per line; '#' lines are comments and skip notes). Writes a
        Markdown table per measure and a log-log figure of the cost per call
        (or per step) against N with the O(N) line through the smallest
        DEM point. LAMMPS: the lines of `make bench-scale-lammps` (the same
        form, measure=lammps), tabled beside our one-thread DEM figures.

    scale_table.py --fits PACKING.h5 --results RESULTS --budget-gb G
        Exit 0 when the PFV flow is predicted to fit G GB on PACKING (fewer
        than two flow results so far: yes); otherwise print why and exit 1.
        Also no when the analysis and factorization are predicted to take
        more than --budget-s seconds. The predictions are power laws through
        the two largest sizes measured.
"""
import argparse
import math
import sys


def parse(path):
    rows, notes = [], []
    for line in open(path):
        line = line.strip()
        if not line:
            continue
        if line.startswith('#'):
            notes.append(line[1:].strip())
            continue
        row = {}
        for tok in line.split():
            k, _, v = tok.partition('=')
            try:
                row[k] = float(v)
            except ValueError:
                row[k] = v
        rows.append(row)
    return rows, notes


def power_law(points, n):
    """Value at n of the power law through the last two (n, value) points; its exponent."""
    (n0, v0), (n1, v1) = points[-2], points[-1]
    b = math.log(v1 / v0) / math.log(n1 / n0)
    return v1 * (n / n1) ** b, b


def fits(args):
    import h5py
    with h5py.File(args.fits, 'r') as f:
        n = f['/particles/radius'].shape[0]
    rows, _ = parse(args.results) if args.results else ([], [])
    flow = sorted((r['n'], r['pfv_rss_gb']) for r in rows
                  if r.get('measure') == 'flow' and r.get('label') == 'loose')
    if len(flow) < 2:
        return 0
    gb, b = power_law(flow, n)
    fac = sorted((r['n'], r['pfv_analysis_s'] + r['pfv_factorization_s']) for r in rows
                 if r.get('measure') == 'flow' and r.get('label') == 'loose')
    secs, bs = power_law(fac, n)
    sizes = f"N = {int(flow[-2][0])}, {int(flow[-1][0])}"
    if gb > args.budget_gb:
        print(f"N = {n}: predicted peak memory {gb:.1f} GB (power law N^{b:.2f} through {sizes}) "
              f"exceeds the budget of {args.budget_gb:g} GB")
        return 1
    if secs > args.budget_s:
        print(f"N = {n}: predicted analysis + factorization {secs:.0f} s (power law N^{bs:.2f} through {sizes}) "
              f"exceeds the budget of {args.budget_s:g} s; memory predicted {gb:.1f} GB")
        return 1
    return 0


def by(rows, measure, label):
    return sorted((r for r in rows if r.get('measure') == measure and r.get('label') == label), key=lambda r: r['n'])


def fmt(v, digits=3):
    if v is None:
        return '-'
    if isinstance(v, str):
        return v
    if v == 0:
        return '0'
    if abs(v) >= 1000 or abs(v) < 0.001:
        return f'{v:.3g}'
    return f'{v:.{digits}g}'


def table(rows, notes):
    labels = sorted({r['label'] for r in rows}, key=lambda s: (s != 'loose', s))
    out = []
    out.append('DEM, walls fixed (us per particle-step: wall time; cpu: process CPU time; '
               'refresh: share of the 1-thread step in pair-list rebuilds and refreshes; '
               'B/particle: resident memory added by the state as read and by the engine)\n')
    out.append('| packing | N | steps | load | 1 thread us | cpu us | 2 threads us | speed-up | refresh | '
               'state B/particle | engine B/particle | contacts/particle | 2 threads identical |')
    out.append('|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    for lab in labels:
        for r in by(rows, 'dem', lab):
            t1, t2 = r.get('t1_us'), r.get('t2_us')
            out.append('| ' + ' | '.join([
                lab, f"{int(r['n']):,}", fmt(r.get('dem_steps')), fmt(r.get('load')), fmt(t1), fmt(r.get('t1_cpu_us')),
                fmt(t2), fmt(t1 / t2 if t1 and t2 else None), fmt(r.get('t1_neighbor_share')),
                fmt(r.get('state_bytes_per_particle')), fmt(r.get('engine_bytes_per_particle')),
                fmt(r.get('contacts_per_particle')), 'yes' if r.get('threads_identical') == 1 else 'NO']) + ' |')
    out.append('')
    out.append('State file (write_state, then read_state of the written file; MB/s of file size)\n')
    out.append('| packing | N | load | file MB | write s | write MB/s | read s | read MB/s |')
    out.append('|---|---|---|---|---|---|---|---|')
    for lab in labels:
        for r in by(rows, 'io', lab):
            mb = r['io_file_mb']
            out.append('| ' + ' | '.join([lab, f"{int(r['n']):,}", fmt(r.get('load')), fmt(mb), fmt(r['io_write_s']),
                                          fmt(mb / r['io_write_s']), fmt(r['io_read_s']),
                                          fmt(mb / r['io_read_s'])]) + ' |')
    out.append('')
    out.append('porenet (1 thread; us per particle in brackets)\n')
    out.append('| packing | N | load | cells | triangulation s | pores + constrictions s | core network s | peak GB |')
    out.append('|---|---|---|---|---|---|---|---|')
    for lab in labels:
        for r in by(rows, 'porenet', lab):
            n = r['n']
            per = lambda k: f"{fmt(r[k])} ({fmt(1e6 * r[k] / n)})"
            out.append('| ' + ' | '.join([lab, f"{int(n):,}", fmt(r.get('load')), f"{int(r['pn_cells']):,}",
                                          per('pn_triangulation_s'), per('pn_pores_constrictions_s'),
                                          per('pn_select_s'), fmt(r['pn_rss_gb'])]) + ' |')
    out.append('')
    out.append('PFV flow (1 thread; coupled step: seep with a solve every step, no re-triangulation)\n')
    out.append('| packing | N | load | unknowns | L nonzeros | triangulation s | geometry s | assembly s | '
               'analysis s | factorization s | solve s | coupled step s (DEM part) | peak GB |')
    out.append('|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    for lab in labels:
        for r in by(rows, 'flow', lab):
            out.append('| ' + ' | '.join([lab, f"{int(r['n']):,}", fmt(r.get('load')), f"{int(r['pfv_unknowns']):,}",
                                          fmt(r['pfv_factor_nnz']), fmt(r['pfv_triangulation_s']),
                                          fmt(r['pfv_geometry_s']), fmt(r['pfv_assembly_s']),
                                          fmt(r['pfv_analysis_s']), fmt(r['pfv_factorization_s']),
                                          fmt(r['pfv_solve_s']),
                                          f"{fmt(r['pfv_coupled_step_s'])} ({fmt(r['pfv_coupled_dem_s'])})",
                                          fmt(r['pfv_rss_gb'])]) + ' |')
    prep = [r for lab in labels for m in ('prepare', 'stabilize') for r in by(rows, m, lab)]
    if prep:
        out.append('')
        out.append('Preparation of the gap-graded bases (1 thread): gen-sample to 20 kPa and F_unb 1.5e-2, '
                   'then stabilize at 20 kPa to F_unb 1e-4; the us per particle-step of the whole run\n')
        out.append('| packing | N | stage | wall s | steps | us per particle-step |')
        out.append('|---|---|---|---|---|---|')
        for r in prep:
            per = 1e6 * r['wall_s'] / (r['n'] * r['steps']) if r.get('steps') else None
            out.append('| ' + ' | '.join([r['label'], f"{int(r['n']):,}", r['measure'], fmt(r['wall_s']),
                                          fmt(r.get('steps')), fmt(per)]) + ' |')
    skips = [n for n in notes if 'skipped' in n]
    if skips:
        out.append('')
        out += [f'* {n}' for n in skips]
    # Growth exponents between the smallest and the largest size of each cost.
    out.append('')
    out.append('Growth: exponent b of cost ~ N^b between the smallest and largest N measured (1 = O(N))\n')
    out.append('| packing | cost | b |')
    out.append('|---|---|---|')
    for lab in labels:
        for measure, key in COSTS:
            pts = [(r['n'], cost_of(r, key)) for r in by(rows, measure, lab) if cost_of(r, key)]
            if len(pts) >= 2:
                (n0, c0), (n1, c1) = pts[0], pts[-1]
                out.append(f'| {lab} | {NAMES[key]} | {math.log(c1 / c0) / math.log(n1 / n0):.2f} |')
    return '\n'.join(out) + '\n'


def lammps_table(rows, lammps, notes):
    """LAMMPS against our one-thread DEM step on the same packings. A packing
    that comes apart in LAMMPS (its uniform stiffness is not our law: fewer
    than 80 % of our contacts) is not a comparable workload and says so."""
    ours = {(r['label'], r['n']): r for r in rows if r.get('measure') == 'dem'}
    labels = sorted({r['label'] for r in lammps}, key=lambda s: (s != 'loose', s))
    out = ['LAMMPS pair gran/hooke/history, 1 MPI rank, on the same packings '
           f"({'; '.join(notes) if notes else 'make bench-scale-lammps'})\n",
           '| packing | N | LAMMPS us | ours, 1 thread us | LAMMPS / ours | contacts/particle, LAMMPS / ours | '
           'comparable |',
           '|---|---|---|---|---|---|---|']
    for lab in labels:
        for r in by(lammps, 'lammps', lab):
            o = ours.get((lab, r['n']), {})
            us, c = o.get('t1_us'), o.get('contacts_per_particle')
            same = c is None or r['lmp_contacts'] >= 0.8 * c
            out.append('| ' + ' | '.join([
                lab, f"{int(r['n']):,}", fmt(r['lmp_us']), fmt(us), fmt(r['lmp_us'] / us if us else None, 2),
                f"{fmt(r['lmp_contacts'])} / {fmt(c)}",
                'yes' if same else 'no: the packing comes apart in LAMMPS']) + ' |')
    return '\n'.join(out) + '\n'


COSTS = [('dem', 't1_step'), ('dem', 't1_cpu_step'), ('dem', 't2_step'), ('porenet', 'pn_triangulation_s'),
         ('porenet', 'pn_pores_constrictions_s'), ('flow', 'pfv_triangulation_s'), ('flow', 'pfv_assembly_s'),
         ('flow', 'pfv_analysis_s'), ('flow', 'pfv_factorization_s'), ('flow', 'pfv_solve_s'),
         ('flow', 'pfv_coupled_step_s')]
NAMES = {'t1_step': 'DEM step, 1 thread', 't1_cpu_step': 'DEM step, 1 thread, CPU time', 't2_step': 'DEM step, 2 threads',
         'pn_triangulation_s': 'porenet triangulation', 'pn_pores_constrictions_s': 'porenet pores + constrictions',
         'pfv_triangulation_s': 'PFV triangulation', 'pfv_assembly_s': 'PFV assembly',
         'pfv_analysis_s': 'CHOLMOD analysis', 'pfv_factorization_s': 'CHOLMOD factorization',
         'pfv_solve_s': 'PFV solve', 'pfv_coupled_step_s': 'coupled step'}


def cost_of(r, key):
    if key in ('t1_step', 't2_step', 't1_cpu_step'):
        us = r.get('t1_cpu_us' if key == 't1_cpu_step' else key[:2] + '_us')
        return us * 1e-6 * r['n'] if us else None
    return r.get(key)


def plot(rows, path):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 6))
    markers = {'loose': 'o', 'graded': 's'}
    for lab in sorted({r['label'] for r in rows}):
        for i, (measure, key) in enumerate(COSTS):
            pts = [(r['n'], cost_of(r, key)) for r in by(rows, measure, lab) if cost_of(r, key)]
            if not pts:
                continue
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=markers.get(lab, 'x'), color=f'C{i}',
                    linestyle='-' if lab == 'loose' else ':', label=f'{NAMES[key]} ({lab})')
    dem = by(rows, 'dem', 'loose') or by(rows, 'dem', rows[0]['label'])
    if dem:
        n0, c0 = dem[0]['n'], cost_of(dem[0], 't1_step')
        ns = [min(r['n'] for r in rows), max(r['n'] for r in rows)]
        ax.plot(ns, [c0 * n / n0 for n in ns], 'k--', linewidth=1, label='O(N) through the 1-thread DEM step')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('particles N')
    ax.set_ylabel('wall time per call or per step (s)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title('granular-lab cost against N (make bench-scale)')
    fig.tight_layout()
    fig.savefig(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('results', nargs='?')
    ap.add_argument('--table')
    ap.add_argument('--plot')
    ap.add_argument('--fits')
    ap.add_argument('--results', dest='results_opt')
    ap.add_argument('--budget-gb', type=float, default=16.0)
    ap.add_argument('--budget-s', type=float, default=600.0)
    ap.add_argument('--lammps')
    args = ap.parse_args()
    if args.fits:
        args.results = args.results_opt
        return fits(args)
    rows, notes = parse(args.results)
    text = table(rows, notes)
    if args.lammps:
        lammps, lnotes = parse(args.lammps)
        text += '\n' + lammps_table(rows, lammps, lnotes)
    if args.table:
        open(args.table, 'w').write(text)
    else:
        sys.stdout.write(text)
    if args.plot:
        plot(rows, args.plot)
    return 0


if __name__ == '__main__':
    sys.exit(main())
