#!/usr/bin/env python3
"""HTML report of one chapter pipeline: the chapter's thesis figures
reproduced as SVG from the HDF5 files under out/<chapter>/<scale>/, each
with a caption naming the thesis figure and the thesis value where one is
stated, a table of headline numbers, and the XDMF files for ParaView.

  report.py --chapter 4 --scale ci --dir out/chapter4/ci

Figures whose input files do not exist (a tool not yet built, a part not in
the scale) are listed as "not computed" with the file they need; a figure
whose drawing fails is shown as an error box and reported on stderr, and the
exit status is then 1 (a report must not hide a broken result)."""
import argparse
import html
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.hashsalt"] = "granular-lab"  # reproducible SVG ids
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chapters  # noqa: E402


class Report:
    def __init__(self, chapter, scale, directory):
        self.chapter, self.scale, self.dir = chapter, scale, directory
        self.figdir = os.path.join(directory, "figures")
        os.makedirs(self.figdir, exist_ok=True)
        self.figures = []   # dicts: key, title, caption, svg | missing | error
        self.tables = []    # (title, header, rows)
        self.notes = []
        self.failed = 0

    def path(self, *parts):
        return os.path.join(self.dir, *parts)

    def figure(self, key, title, caption, needs, draw, size=(6.4, 4.2), polar=False):
        """needs: list of (files, what) where files is a list of existing
        inputs (empty when missing) and what names the tool/output. draw(fig)
        draws into a new figure."""
        missing = [what for files, what in needs if not files]
        entry = {"key": key, "title": title, "caption": caption}
        if missing:
            entry["missing"] = missing
            self.figures.append(entry)
            return
        fig = plt.figure(figsize=size)
        try:
            draw(fig)
            svg = os.path.join(self.figdir, key + ".svg")
            fig.savefig(svg + ".tmp", format="svg", bbox_inches="tight", metadata={"Date": None})
            os.replace(svg + ".tmp", svg)
            entry["svg"] = os.path.relpath(svg, self.dir)
        except Exception as e:  # shown in the report and counted as a failure
            entry["error"] = f"{type(e).__name__}: {e}"
            self.failed += 1
            print(f"report: chapter {self.chapter}: figure {key}: {entry['error']}", file=sys.stderr)
            traceback.print_exc(file=sys.stderr)
        finally:
            plt.close(fig)
        self.figures.append(entry)

    def table(self, title, header, rows):
        if rows:
            self.tables.append((title, header, rows))

    def write(self):
        out = os.path.join(self.dir, "report.html")
        e = html.escape
        h = [
            "<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
            f"<title>Chapter {self.chapter} ({e(self.scale)})</title>",
            "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
            "figure{margin:2em 0}img{max-width:100%}figcaption{font-size:.92em;color:#333}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #aaa;padding:.25em .6em;text-align:left}"
            ".missing{color:#777}.error{color:#a00;border:1px solid #a00;padding:.5em}</style></head><body>",
            f"<h1>Thesis chapter {self.chapter}: reproduction at scale <code>{e(self.scale)}</code></h1>",
            f"<p>Files in <code>{e(self.dir)}</code>. Numbers from small scales (ci, demo) are not"
            " expected to match the thesis values; <code>SCALE=thesis</code> uses the thesis parameters.</p>",
        ]
        for title, header, rows in self.tables:
            h.append(f"<h2>{e(title)}</h2><table><tr>" + "".join(f"<th>{e(c)}</th>" for c in header) + "</tr>")
            for r in rows:
                h.append("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>")
            h.append("</table>")
        h.append("<h2>Figures</h2>")
        for f in self.figures:
            h.append(f"<figure id='{e(f['key'])}'>")
            if "svg" in f:
                h.append(f"<img src='{e(f['svg'])}' alt='{e(f['title'])}'>")
            elif "error" in f:
                h.append(f"<div class='error'>could not draw: {e(f['error'])}</div>")
            else:
                h.append("<div class='missing'>not computed: needs " + e("; ".join(f["missing"])) + "</div>")
            h.append(f"<figcaption><b>{e(f['title'])}.</b> {e(f['caption'])}</figcaption></figure>")
        xmf = sorted(os.path.relpath(os.path.join(r, n), self.dir)
                     for r, _, ns in os.walk(self.dir) for n in ns if n.endswith(".xmf"))
        h.append("<h2>ParaView</h2><p>Open these XDMF files (each beside its HDF5 file) in ParaView to"
                 " see the particles, force chains and pore networks:</p><ul>")
        h += [f"<li><code>{e(x)}</code></li>" for x in xmf] or ["<li>none</li>"]
        h.append("</ul>")
        if self.notes:
            h.append("<h2>Notes</h2><ul>" + "".join(f"<li>{e(n)}</li>" for n in self.notes) + "</ul>")
        # After loading, the page states how many figures loaded (what the
        # headless-browser test of tests/pipelines/chapters_ci.sh reads).
        h.append("<p id='image-check'>checking figures...</p><script>window.addEventListener('load',function(){"
                 "var im=document.images,ok=0,bad=[];for(var i=0;i<im.length;i++){"
                 "if(im[i].complete&&im[i].naturalWidth>0)ok++;else bad.push(im[i].getAttribute('src'));}"
                 "var p=document.getElementById('image-check');p.setAttribute('data-loaded',ok);"
                 "p.setAttribute('data-failed',bad.length);"
                 "p.textContent=ok+' of '+im.length+' figures loaded'+(bad.length?'; failed: '+bad.join(', '):'');});</script>")
        h.append("</body></html>")
        with open(out + ".tmp", "w") as fh:
            fh.write("\n".join(h) + "\n")
        os.replace(out + ".tmp", out)
        if self.failed:  # older than any input: the next make redraws it
            os.utime(out, (0, 0))
        drawn = sum("svg" in f for f in self.figures)
        missing = sum("missing" in f for f in self.figures)
        print(f"{out}: {drawn} figures, {missing} not computed, {self.failed} failed")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--chapter", type=int, choices=(3, 4, 5), required=True)
    ap.add_argument("--scale", required=True)
    ap.add_argument("--dir", required=True, help="out/<chapter>/<scale>")
    a = ap.parse_args()
    if not os.path.isdir(a.dir):
        print(f"error: {a.dir}: no such directory", file=sys.stderr)
        return 1
    r = Report(a.chapter, a.scale, a.dir)
    {3: chapters.chapter3, 4: chapters.chapter4, 5: chapters.chapter5}[a.chapter](r)
    r.write()
    return 1 if r.failed else 0


if __name__ == "__main__":
    sys.exit(main())
