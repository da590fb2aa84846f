#!/usr/bin/env python3
"""Checks a convergence report (make convergence; pipelines/report/convergence.py).

  check_convergence.py out/convergence/<scale> RUNG...

RUNG...: the ladder's rungs (CONV_RUNGS). Every rung has its directory and a
time_<experiment>.tsv per experiment with a wall time and all of the
experiment's files made; every figure and table function of the report is
drawn; Table 1 has a column per N of the count ladder and a row for every
number of the experiments run, each with a value at every N and the three
verdicts; Table 2 a row per rung and experiment; Table 3 the recorded
thesis-scale runs. Prints one line per number: its values and verdicts."""
import html
import json
import os
import re
import sys


def fail(msg):
    print(f"FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def cells(page, key):
    t = page.split(f"<h3 id='{key}'>")[1].split("</table>")[0]
    return [[html.unescape(c) for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", r)] for r in re.findall(r"<tr>(.*?)</tr>", t)]


def main():
    d, rungs = sys.argv[1], sys.argv[2:]
    if not rungs:
        fail("no rung given")
    times = {}
    for r in rungs:
        if not os.path.isdir(os.path.join(d, r)):
            fail(f"no rung directory {r}")
        tsv = [n for n in os.listdir(os.path.join(d, r)) if n.startswith("time_") and n.endswith(".tsv")]
        if not tsv:
            fail(f"{r}: no time_<experiment>.tsv")
        for n in tsv:
            row = open(os.path.join(d, r, n)).read().split("\n")[1].split("\t")
            if not (float(row[1]) > 0 and row[2] == row[3] and int(row[3]) > 0):
                fail(f"{r}/{n}: {row}")
            times[(r, row[0])] = float(row[1])
    led = json.load(open(os.path.join(d, "ledger.json")))
    if led["chapter"] != "convergence":
        fail(f"ledger of chapter {led['chapter']}")
    ran = {x for _, x in times}
    # the figures of experiments not in the ladder are not computed; everything else is drawn
    for f in led["functions"]:
        want = "drawn"
        if f["name"].startswith("ch5_") and "loose" not in ran or f["name"].startswith("ch3_") and "ch3" not in ran:
            want = "not computed"
        if f["status"] != want:
            fail(f"{f['name']}: {f['status']} ({f['detail']}), expected {want}")
    page = open(os.path.join(d, "report.html")).read()
    head, *rows = cells(page, "numbers")
    ns = sorted({int(m.group(1)) for r in rungs for m in [re.match(r"n(\d+)_s\d+$", r)] if m})
    cols = [f"N = {n:,}" for n in ns]
    if head[2:2 + len(ns)] != cols:
        fail(f"Table 1 columns {head}, rungs at {cols}")
    prefixes = {"ch4": "chapter 4:", "loose": "chapter 5.1:", "ch3": "chapter 3:"}
    for x in ran:
        if not any(r[0].startswith(prefixes[x]) for r in rows):
            fail(f"Table 1: no number of {x}")
    for r in rows:
        vals = r[2:2 + len(ns)]
        if "-" in vals:
            fail(f"Table 1: {r[0]}, {r[1]}: no value at some N: {vals}")
        if not all(r[-3:]):
            fail(f"Table 1: {r[0]}, {r[1]}: a verdict missing")
        print(f"convergence: {r[0]} [{r[1]}]: {' | '.join(vals)}; stops moving: {r[-3]}; converged at the scale's N: "
              f"{r[-2]}; thesis: {r[-1]}")
    t2 = cells(page, "rungs")[1:]
    if sorted((r[0], r[5]) for r in t2) != sorted(times):
        fail(f"Table 2 rows {[(r[0], r[5]) for r in t2]}, rungs {sorted(times)}")
    if len(cells(page, "recorded")) < 2:
        fail("Table 3: no recorded thesis-scale run")
    print(f"convergence: {len(rungs)} rungs, {len(times)} experiments, {sum(times.values()):.0f} s of sub-makes")


if __name__ == "__main__":
    main()
