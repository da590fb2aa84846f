#!/usr/bin/env python3
"""HTML report of one chapter pipeline, opening with the reproduction ledger:
every figure and table of the thesis chapter in thesis order with its status
(drawn, partial with what is missing, empty, not computed, failed,
schematic, not reproduced yet, needs external data), a link to our figure
and its headline numbers against the thesis's; then the headline numbers
beside the thesis values with a verdict each (agree / differ and by how
much; the largest differences first above the table), the figures (SVG)
and tables drawn from the HDF5 files under out/<chapter>/<scale>/, and the
XDMF files for ParaView.

  report.py --chapter 4 --scale ci --dir out/chapter4/ci

Writes report.html, figures/*.svg (*.png: ParaView pictures) and ledger.json (the ledger's rows and each
figure function's status, for tests and scripts). A figure whose inputs do
not exist (a tool not yet built, a part not in the scale) is "not computed"
with the file it needs; one whose lookup finds nothing to plot is "empty";
one whose loading or drawing raises is shown as an error box and reported on
stderr, the rest of the report is still written and the exit status is 1 (a
report must not hide a broken result). Figure functions: chapter3.py,
chapter4.py, chapter5.py, outlook.py (chapter 6's outlook, sec. 6.2.1); the
thesis's figures and numbers: thesis.py."""
import argparse
import html
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "granular-lab"  # reproducible SVG ids
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chapter3  # noqa: E402
import chapter4  # noqa: E402
import chapter5  # noqa: E402
import cones  # noqa: E402
import convergence  # noqa: E402
import outlook  # noqa: E402
import ledger as lg  # noqa: E402

# 6: the outlook, sec. 6.2.1; cones: the cone search against chapter 4's fixed fan (make cones);
# convergence: the convergence ladders (make convergence)
REGISTRIES = {"3": chapter3.reg, "4": chapter4.reg, "5": chapter5.reg, "6": outlook.reg, "cones": cones.reg,
              "convergence": convergence.reg}
STYLE = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
         "figure{margin:2em 0}img{max-width:100%}figcaption{font-size:.92em;color:#333}"
         "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #aaa;padding:.25em .6em;text-align:left}"
         ".missing{color:#777}.error{color:#a00;border:1px solid #a00;padding:.5em}"
         ".empty{color:#850;border:1px solid #850;padding:.5em}"
         "tr.drawn td:nth-child(3){color:#060}tr.partial td:nth-child(3){color:#850}"
         "tr.failed td:nth-child(3),tr.empty td:nth-child(3){color:#a00}td.differ{color:#a00}td.agree{color:#060}")


def table_html(header, rows, attrs=""):
    e = html.escape
    h = [f"<table{attrs}><tr>" + "".join(f"<th>{e(str(c))}</th>" for c in header) + "</tr>"]
    h += ["<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>" for r in rows]
    return h + ["</table>"]


NO_THESIS = "not stated in the thesis"


def headline_table(heads):
    """The headline numbers: quantity, ours, the thesis's, the verdict (agree / differ and by how much), figure."""
    e = html.escape
    h = ["<table id='headlines'><tr>" + "".join(f"<th>{c}</th>" for c in
                                              ("quantity", "this run", "thesis", "agreement", "figure")) + "</tr>"]
    for q, o, t, ref, v in heads:
        word = lg.verdict_text(t, v)
        cls = {True: " class='agree'", False: " class='differ'"}.get(v.ok if v is not None else None, "")
        h.append(f"<tr><td>{e(str(q))}</td><td>{e(str(o))}</td><td>{e(t or NO_THESIS)}</td><td{cls}>{e(word)}</td>"
                 f"<td>{e(ref)}</td></tr>")
    return h + ["</table>"]


def agreement_summary(heads, top=5):
    """How many headline numbers agree with the thesis and how many differ, the largest differences named."""
    e = html.escape
    with_thesis = [(q, ref, v) for q, o, t, ref, v in heads if t]
    agree = sum(1 for *_, v in with_thesis if v is not None and v.ok)
    differ = sorted([(q, ref, v) for q, ref, v in with_thesis if v is not None and v.ok is False],
                    key=lambda x: -x[2].badness)
    other = len(with_thesis) - agree - len(differ)
    worst = "; ".join(f"{e(q)} ({e(v.text)}, {e(ref)})" for q, ref, v in differ[:top])
    return [f"<p id='agreement-summary'>Against the thesis: {agree} agree, {len(differ)} differ, {other} not"
            f" comparable; {len(heads) - len(with_thesis)} without a thesis value."
            + (f" Largest differences: {worst}." if differ else "") + "</p>"]


def status_text(status, note):
    return status + (f"{': ' if status == lg.NOT_RENDERED else '; '}{note}" if note else "")


def write(chapter, scale, directory, led):
    e = html.escape
    own = getattr(led.reg, "heading", None)  # a report of our own (cones): its title and introduction
    h = [
        "<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
        f"<title>{e(own[0]) if own else f'Chapter {chapter}'} ({e(scale)})</title>",
        f"<style>{STYLE}</style></head><body>",
        f"<h1>{e(own[0])} at scale <code>{e(scale)}</code></h1><p>{own[1]}</p>" if own else
        f"<h1>Thesis chapter {chapter}: reproduction at scale <code>{e(scale)}</code></h1>"
        f"<p>Files in <code>{e(directory)}</code>. Numbers from small scales (ci, demo) are not"
        " expected to match the thesis values; <code>SCALE=thesis</code> uses the thesis parameters.</p>",
    ]
    data = led.data_items()
    drawn = sum(s == lg.DRAWN for _, s in data)
    partial = sum(s == lg.PARTIAL for _, s in data)
    if own:
        h.append(f"<h2>Ledger</h2><p id='ledger-summary'>{drawn} drawn, {partial} partial of {len(data)}"
                 f" figures and tables of this report.</p>")
    else:
        h.append(f"<h2>Reproduction ledger</h2><p id='ledger-summary'>{drawn} drawn, {partial} partial of {len(data)}"
                 f" data figures and tables of the thesis chapter at this scale (partial: drawn, but without part of"
                 f" what the thesis's figure shows); {len(led.rows) - len(data)} schematic.</p>")
    h.append("<table id='ledger'><tr><th>thesis</th><th>what it shows</th><th>status</th><th>our figure</th>"
             "<th>ours (thesis)</th></tr>")
    for item, status, res, note in led.rows:
        # what the page shows: a figure always (its picture or why not), a table when made or failed
        links = ", ".join(f"<a href='#{e(r.artifact.key)}'>{e(r.artifact.key)}</a>" for r in res
                          if r.artifact.kind == "figure" or r.status in (lg.DRAWN, lg.FAILED) or item.id.startswith("Table"))
        heads = [f"{e(q)}: {e(str(o))} ({e(t)}; {e(lg.verdict_text(t, v))})" for q, o, t, ref, v in led.headlines()
                 if t and ref == item.id]
        h.append(f"<tr class='{e(status.replace(' ', '-'))}' data-status='{e(status)}'><td>{e(item.id)}</td>"
                 f"<td>{e(item.title)}</td><td>{e(status_text(status, note))}</td><td>{links}</td>"
                 f"<td>{'<br>'.join(heads)}</td></tr>")
    h.append("</table>")
    heads = led.headlines()
    if heads:
        h.append("<h2>Headline numbers</h2>")
        h += agreement_summary(heads)
        h += headline_table(heads)
    h.append("<h2>Figures and tables</h2>")
    for r in led.results.values():
        a, key, title = r.artifact, e(r.artifact.key), e(led.title(r.artifact))
        if a.kind == "table":
            main = any(i.startswith("Table") for i in a.ids)
            if r.status == lg.DRAWN:
                h.append(f"<h3 id='{key}'>{title}</h3>")
                h += table_html(r.header, r.rows)
            elif r.status == lg.FAILED:
                h.append(f"<h3 id='{key}'>{title}</h3><div class='error'>could not make the table: {e(r.detail)}</div>")
            elif main:  # a thesis table says why it is not there; a table of ours beside a figure is left out
                h.append(f"<h3 id='{key}'>{title}</h3><div class='{'missing' if r.status == lg.NOT_COMPUTED else 'empty'}'>"
                         f"{e(r.status)}: {e(r.detail)}</div>")
            continue
        h.append(f"<figure id='{key}'>")
        if r.shown:
            h.append(f"<img src='{e(r.picture)}' alt='{title}'>")
        elif r.status == lg.FAILED:
            h.append(f"<div class='error'>could not draw: {e(r.detail)}</div>")
        elif r.status == lg.EMPTY:
            h.append(f"<div class='empty'>empty: {e(r.detail)}</div>")
        elif r.status == lg.NOT_RENDERED:
            h.append(f"<div class='missing'>not rendered: {e(r.detail)}</div>")
        else:
            h.append(f"<div class='missing'>not computed: {e(r.detail)}</div>")
        lacks = "".join(f" <span class='missing'>Beside {e(i)}, missing: {e(m)}.</span>" for i, m in r.missing.items())
        h.append(f"<figcaption><b>{title}.</b> {e(r.caption)}{lacks}</figcaption></figure>")
    if not own:
        xmf = sorted(os.path.relpath(os.path.join(r, n), directory)
                     for r, _, ns in os.walk(directory) for n in ns if n.endswith(".xmf"))
        h.append("<h2>ParaView</h2><p>Open these XDMF files (each beside its HDF5 file) in ParaView to"
                 " see the particles, force chains and pore networks:</p><ul>")
        h += [f"<li><code>{e(x)}</code></li>" for x in xmf] or ["<li>none</li>"]
        h.append("</ul>")
    # After loading, the page states how many figures loaded (what the
    # headless-browser test of tests/pipelines/chapters_ci.sh reads).
    h.append("<p id='image-check'>checking figures...</p><script>window.addEventListener('load',function(){"
             "var im=document.images,ok=0,bad=[];for(var i=0;i<im.length;i++){"
             "if(im[i].complete&&im[i].naturalWidth>0)ok++;else bad.push(im[i].getAttribute('src'));}"
             "var p=document.getElementById('image-check');p.setAttribute('data-loaded',ok);"
             "p.setAttribute('data-failed',bad.length);"
             "p.textContent=ok+' of '+im.length+' figures loaded'+(bad.length?'; failed: '+bad.join(', '):'');});</script>")
    h.append("</body></html>")
    return "\n".join(h) + "\n", (drawn, partial), len(data)


def replace(path, content):
    with open(path + ".tmp", "w") as fh:
        fh.write(content)
    os.replace(path + ".tmp", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--chapter", choices=list(REGISTRIES), required=True)
    ap.add_argument("--scale", required=True)
    ap.add_argument("--dir", required=True, help="out/<chapter>/<scale>: the report's directory")
    ap.add_argument("--inputs", help="the directory of the files the report reads, when not --dir"
                    " (cones: out/chapter4/<scale>)")
    a = ap.parse_args()
    for d in (a.dir, a.inputs):
        if d is not None and not os.path.isdir(d):
            print(f"error: {d}: no such directory", file=sys.stderr)
            return 1
    if a.inputs is not None:
        REGISTRIES[a.chapter].inputs = a.inputs
    figdir = os.path.join(a.dir, "figures")
    os.makedirs(figdir, exist_ok=True)
    led = lg.Ledger(REGISTRIES[a.chapter], a.dir, figdir)
    led.run(plt)
    page, (drawn, partial), ndata = write(a.chapter, a.scale, a.dir, led)
    out = os.path.join(a.dir, "report.html")
    replace(os.path.join(a.dir, "ledger.json"), json.dumps(dict(led.json(), scale=a.scale), indent=1) + "\n")
    replace(out, page)
    failed = led.failed()
    if failed:  # older than any input: the next make redraws it
        os.utime(out, (0, 0))
    n = led.counts()
    figs = sum(r.shown and r.artifact.kind == "figure" for r in led.results.values())
    tables = sum(r.shown and r.artifact.kind == "table" for r in led.results.values())
    print(f"{out}: {figs} figures, {tables} tables, {n.get(lg.EMPTY, 0)} empty, "
          f"{n.get(lg.NOT_COMPUTED, 0)} not computed, {failed} failed, {n.get(lg.NOT_RENDERED, 0)} not rendered; "
          f"ledger: {drawn} drawn, {partial} partial of {ndata} "
          + ("figures and tables of the report" if getattr(led.reg, "heading", None) else
             "data figures and tables of the thesis chapter"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
