#!/usr/bin/python3
"""Runs hexdual's checks on every mesh of a folder and prints one verdict row each.

usage: tools/corpus.py DIR [--json] [--orient] [--hexdual PATH]

For each mesh file of DIR (.vtk .vtu .mesh .msh .ovm, sorted by name) it runs the CLI's
`info`, `quality`, `check` and `dual` with --json and prints: file, hexes, min and average
scaled Jacobian, inverted, degenerate, conforming (check's verdict: conforming, no invalid
hex, no collapsed edge), sheets, chords, side sets (the mesh's side sets, from `info`; 0
when the build has no reader that fills them) and the seconds the four commands took.
A file a command refuses gets a row with the error's first line instead (exit status 1 at
the end); `--orient` reads every file with --orient, so files that store cells mirrored
are checked after their repair (the row then says how many cells were flipped).
--json prints one JSON object {"rows": [...]} with the same columns as keys.
The CLI is --hexdual PATH, else $HEXDUAL, else build/tools/hexdual beside this script.
Exit status: 0 every mesh read, 1 some mesh refused, 2 bad usage.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time

MESH_EXTENSIONS = (".vtk", ".vtu", ".mesh", ".msh", ".ovm")
COLUMNS = ("file", "hexes", "min_sj", "avg_sj", "inverted", "degenerate", "conforming", "sheets", "chords",
           "side_sets", "flipped", "seconds")


def default_cli():
    if os.environ.get("HEXDUAL"):
        return os.environ["HEXDUAL"]
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "tools", "hexdual")


def run_json(cli, args):
    """Runs `hexdual ARGS --json`: (parsed stdout or None, stderr text, exit status)."""
    p = subprocess.run([cli, *args, "--json"], capture_output=True, text=True)
    try:
        out = json.loads(p.stdout) if p.stdout.strip() else None
    except json.JSONDecodeError:
        out = None
    return out, p.stderr, p.returncode


def verdict(cli, path, orient):
    """One row for the mesh file `path`."""
    row = dict.fromkeys(COLUMNS)
    row["file"] = os.path.basename(path)
    extra = ["--orient"] if orient else []
    start = time.monotonic()
    info, err, rc = run_json(cli, ["info", path, *extra])
    if rc != 0 or info is None:
        row["error"] = (err.strip().splitlines() or ["exit status %d" % rc])[0]
        row["seconds"] = round(time.monotonic() - start, 3)
        return row
    m = re.search(r"flipped (\d+) of", err)
    row["flipped"] = int(m.group(1)) if m else 0
    row["hexes"] = info["hexes"]
    row["side_sets"] = len(info.get("side_sets", []))
    quality, err_q, _ = run_json(cli, ["quality", path, *extra])
    if orient:
        # check judges the file as it is: with --orient it judges the repaired mesh.
        tmp = os.path.join(os.environ.get("TMPDIR", "/tmp"), "corpus_%d_%s.vtu" % (os.getpid(), row["file"]))
        subprocess.run([cli, "orient", path, "-o", tmp, "--allow-invalid"], capture_output=True)
        check, err_c, _ = run_json(cli, ["check", tmp])
        if os.path.exists(tmp):
            os.remove(tmp)
    else:
        check, err_c, _ = run_json(cli, ["check", path])
    dual, err_d, _ = run_json(cli, ["dual", path, *extra])
    for what, rec, err in (("quality", quality, err_q), ("check", check, err_c), ("dual", dual, err_d)):
        if rec is None:
            row["error"] = what + ": " + (err.strip().splitlines() or ["no report"])[0]
            row["seconds"] = round(time.monotonic() - start, 3)
            return row
    row["min_sj"], row["avg_sj"] = quality["min"], quality["ave"]
    row["inverted"], row["degenerate"] = quality["inverted"], quality["degenerate"]
    row["conforming"] = bool(check["conforming"] and check["inverted"] == 0 and check["degenerate"] == 0
                             and check["collapsed_edges"] == 0)
    row["sheets"], row["chords"] = dual["sheets"], dual["chords"]
    row["seconds"] = round(time.monotonic() - start, 3)
    return row


def table(rows):
    head = ("file", "hexes", "min SJ", "avg SJ", "inverted", "degenerate", "conforming", "sheets", "chords",
            "side sets", "flipped", "time s")
    lines = []
    for r in rows:
        if "error" in r:
            lines.append((r["file"], "refused: " + r["error"]))
            continue
        lines.append((r["file"], str(r["hexes"]), "%.4f" % r["min_sj"], "%.4f" % r["avg_sj"], str(r["inverted"]),
                      str(r["degenerate"]), "yes" if r["conforming"] else "NO", str(r["sheets"]), str(r["chords"]),
                      str(r["side_sets"]), str(r["flipped"]), "%.2f" % r["seconds"]))
    widths = [max(len(h), *(len(l[i]) for l in lines if len(l) > i)) if lines else len(h) for i, h in enumerate(head)]
    out = ["  ".join(h.ljust(w) for h, w in zip(head, widths))]
    for l in lines:
        if len(l) == 2:
            out.append(l[0].ljust(widths[0]) + "  " + l[1])
        else:
            out.append("  ".join(c.ljust(w) for c, w in zip(l, widths)))
    return "\n".join(out)


def main(argv):
    ap = argparse.ArgumentParser(prog="corpus.py", description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--orient", action="store_true")
    ap.add_argument("--hexdual", default=default_cli())
    a = ap.parse_args(argv)
    if not os.path.isdir(a.dir):
        print("corpus.py: %s: not a folder" % a.dir, file=sys.stderr)
        return 2
    if not os.access(a.hexdual, os.X_OK):
        print("corpus.py: %s: no hexdual executable there (--hexdual PATH or $HEXDUAL)" % a.hexdual, file=sys.stderr)
        return 2
    files = sorted(f for f in os.listdir(a.dir) if f.lower().endswith(MESH_EXTENSIONS))
    rows = [verdict(a.hexdual, os.path.join(a.dir, f), a.orient) for f in files]
    if a.json:
        print(json.dumps({"rows": rows}))
    else:
        print(table(rows))
    return 1 if any("error" in r for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
