#!/usr/bin/python3
"""Runs hexdual's benchmarks and writes the performance tables of docs/performance.md,
with the machine (CPU model, cores, RAM, kernel, compiler), the commit and the date at
the top, so that every number says where and when it was measured.

    tools/bench/perf_tables.py [--quick] [--build build] [--output FILE] [--runs N] [--only SECTIONS]

What it runs (each command is printed in the tables beside its numbers):
  * the Google Benchmark executables of tools/bench (build/tools/bench_*), with the
    filters and minimum times the performance page has always used: the kernel build,
    sheet and chord extraction (with and without classification, on grids and on a mesh
    refined by sheet insertion), the sheet union-find, the dual update against a rebuild,
    smoothing (bench_smooth: its four cases at their two sizes, one and two threads),
    2-refinement (refine_grid, and up to welded cells);
  * one-shot processes under /usr/bin/time: `hexdual refine` of the 64^3 and 128^3 grids
    with their centred blocks, and `hexdual smooth` of the quick start's pillowed terrain;
  * tools/bench/io_bench.py (reading and writing files in fresh processes, VTK's reader
    beside ours) and tools/bench/ascii_readers.py (the ASCII readers, meshio's, VTK's and
    Gmsh's beside ours, on 2.2 M-hex files).
Each Google Benchmark row is repeated --runs times (default 3) and reported as the median
with the range; each one-shot command likewise.

--quick runs one small case of every part (a few seconds each) to show that the script
works; its numbers are not for the documentation, so by default it writes
build/perf_tables_quick.md instead of docs/performance.md.

--only kernel,dual,update,smoothing,refinement,commands,files runs those sections alone
(the block then holds only them, and says so).

The output: FILE's text between the lines "<!-- perf_tables:begin -->" and
"<!-- perf_tables:end -->" is replaced by the tables (the rest of FILE is kept); a FILE
without those lines is written whole. Run it on an otherwise idle machine: the shared
2-core virtual machines drift by a third over minutes, and any other load shows in the
numbers (the load averages at the start and the end are printed with them).
"""
import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

SECTIONS = ["kernel", "dual", "update", "smoothing", "refinement", "commands", "files"]
BEGIN = "<!-- perf_tables:begin -->"
END = "<!-- perf_tables:end -->"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def log(msg):
    print("perf_tables: " + msg, file=sys.stderr, flush=True)


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


# ---- the machine ----

def first_match(path, key):
    try:
        with open(path) as f:
            for line in f:
                if line.startswith(key):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def cmake_cache(build, key):
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                if line.startswith(key + ":"):
                    return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return ""


def machine(build):
    cpu = first_match("/proc/cpuinfo", "model name")
    mem_kb = first_match("/proc/meminfo", "MemTotal").split()[0]
    mem = "%.1f GiB" % (int(mem_kb) / 2**20) if mem_kb.isdigit() else "unknown"
    osname = "unknown"
    try:
        with open("/etc/os-release") as f:
            for line in f:
                if line.startswith("PRETTY_NAME="):
                    osname = line.split("=", 1)[1].strip().strip('"')
    except OSError:
        pass
    cxx = cmake_cache(build, "CMAKE_CXX_COMPILER") or "c++"
    try:
        compiler = sh([cxx, "--version"]).splitlines()[0]
    except (OSError, subprocess.CalledProcessError):
        compiler = cxx
    try:
        commit = sh(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"]).strip()
        if sh(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"]).strip():
            commit += " (with uncommitted changes)"
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "ram": mem,
        "os": osname,
        "kernel": platform.system() + " " + platform.release(),
        "compiler": compiler,
        "build": "%s, HEXDUAL_WERROR=%s" % (cmake_cache(build, "CMAKE_BUILD_TYPE") or "?",
                                            cmake_cache(build, "HEXDUAL_WERROR") or "?"),
        "commit": commit,
    }


# ---- Google Benchmark ----

def to_ms(value, unit):
    return value * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]


def gbench(build, exe, args):
    """Runs one benchmark executable; returns (command, {run_name: [run dicts]})."""
    path = os.path.join(build, "tools", exe)
    cmd = [path, "--benchmark_format=json"] + args
    shown = "build/tools/%s %s" % (exe, " ".join(args))
    log("running " + shown)
    out = sh(cmd, cwd=ROOT)
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        runs.setdefault(b["run_name"], []).append(b)
    return shown, runs


def spread(values, fmt):
    values = sorted(values)
    med = statistics.median(values)
    if len(values) == 1 or values[0] == values[-1]:
        return fmt % med
    return (fmt + " (" + fmt + "–" + fmt + ")") % (med, values[0], values[-1])


def col(runs, key, scale=1.0, fmt="%.2f"):
    vals = [r[key] * scale for r in runs if key in r]
    return spread(vals, fmt) if vals else ""


def wall_ms(runs, fmt="%.1f"):
    return spread([to_ms(r["real_time"], r["time_unit"]) for r in runs], fmt)


def cpu_ms(runs, fmt="%.1f"):
    return spread([to_ms(r["cpu_time"], r["time_unit"]) for r in runs], fmt)


def short(name):
    return re.sub(r"/(iterations|min_time|repeats):[^/]*", "", name)


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


# ---- one-shot processes ----

def timed(cmd, cwd, runs):
    """Runs cmd `runs` times under /usr/bin/time; returns lists of wall, user, sys, RSS MB."""
    wall, user, sys_, rss = [], [], [], []
    for _ in range(runs):
        fd, tfile = tempfile.mkstemp()
        os.close(fd)
        try:
            subprocess.run(["/usr/bin/time", "-o", tfile, "-f", "%e %U %S %M"] + cmd, cwd=cwd, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(tfile) as f:
                e, u, s, m = f.read().split()[-4:]
        finally:
            os.unlink(tfile)
        wall.append(float(e))
        user.append(float(u))
        sys_.append(float(s))
        rss.append(float(m) / 1024.0)
    return wall, user, sys_, rss


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="one small case of each part (to check the script)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--output", help="default: docs/performance.md (build/perf_tables_quick.md with --quick)")
    ap.add_argument("--runs", type=int, default=3, help="repetitions of each row (default 3)")
    ap.add_argument("--only", help="comma-separated sections: " + ",".join(SECTIONS))
    a = ap.parse_args()
    only = set(a.only.split(",")) if a.only else set(SECTIONS)
    if not only <= set(SECTIONS):
        sys.exit("perf_tables: --only: unknown section(s) %s (known: %s)" % (",".join(sorted(only - set(SECTIONS))),
                                                                           ",".join(SECTIONS)))
    # The one-shot commands run in a scratch directory: a relative --build must not move with them.
    a.build = os.path.abspath(a.build)
    quick = a.quick
    runs = 1 if quick else max(1, a.runs)
    output = a.output or (os.path.join(a.build, "perf_tables_quick.md") if quick
                          else os.path.join(ROOT, "docs", "performance.md"))
    hd = os.path.join(a.build, "tools", "hexdual")
    for exe in ["hexdual", "bench_core", "bench_dual", "bench_dual_update", "bench_smooth", "bench_refine"]:
        if not os.access(os.path.join(a.build, "tools", exe), os.X_OK):
            sys.exit("perf_tables: %s/tools/%s is missing: build it first (cmake --build %s)" % (a.build, exe, a.build))
    if not os.access("/usr/bin/time", os.X_OK):
        sys.exit("perf_tables: /usr/bin/time is missing (Debian: apt-get install time)")

    started = datetime.datetime.now(datetime.timezone.utc)
    load0 = os.getloadavg()
    m = machine(a.build)
    rep = ["--benchmark_repetitions=%d" % runs] if runs > 1 else []
    sections = []

    # Kernel build.
    if "kernel" in only:
        cmd, r = gbench(a.build, "bench_core", ["--benchmark_filter=BM_BuildKernel/%s" % ("60" if quick else "")] + rep)
        rows = [[short(n), col(v, "hexes", 1, "%.0f"), wall_ms(v), col(v, "hexes/s", 1e-6), col(v, "topo_B/hex", 1, "%.0f"),
                 col(v, "B/hex", 1, "%.0f")] for n, v in r.items()]
        sections.append("### The kernel\n\nBuilding a `HexMesh` from a box grid's cell list (half-faces, faces, edges, "
                        "vertex → hex CSR). M hexes/s is per CPU second (Google Benchmark's rate); B/hex the "
                        "structure's own arrays, topology and incidences without and with the points. `%s`\n\n" % cmd +
                        table(["row", "hexes", "wall ms", "M hexes/s", "topo B/hex", "B/hex"], rows))

    # Sheets and chords.
    if "dual" in only:
        if quick:
            dual_runs = [("BM_Extract/100", "0.01")]
        else:
            dual_runs = [("BM_Extract/100", "3"), ("BM_Extract/200", "8"), ("BM_ExtractRefined", "3"),
                         ("BM_ExtractAndClassify/", "8"), ("BM_ExtractAndClassifyRefined", "3"), ("SheetUnion", None)]
        rows, cmds = [], []
        for flt, mt in dual_runs:
            args = ["--benchmark_filter=" + flt] + (["--benchmark_min_time=" + mt] if mt else []) + rep
            cmd, r = gbench(a.build, "bench_dual", args)
            cmds.append("`%s`" % cmd)
            rows += [[short(n), col(v, "hexes", 1, "%.0f"), wall_ms(v), col(v, "hexes/s", 1e-6)] for n, v in r.items()]
        sections.append("### Sheets and chords\n\n`compute_dual` without (`BM_Extract`) and with (`BM_ExtractAndClassify`) "
                        "the classification, on n³ grids and on an 80³ grid refined by sheet insertion (`Refined`); "
                        "the sheet union-find alone, ours against `boost::disjoint_sets` (`SheetUnion`). "
                        "Commands: " + ", ".join(cmds) + "\n\n" +
                        table(["row", "hexes", "wall ms", "M hexes/s"], rows))

    # The dual update.
    if "update" in only:
        args = (["--benchmark_filter=BM_(Update|Rebuild)/edit:0/classify:1", "--benchmark_min_time=0.01"] if quick
                else ["--benchmark_min_time=3"]) + rep
        cmd, r = gbench(a.build, "bench_dual_update", args)
        rows = [[short(n), col(v, "hexes", 1, "%.0f"), col(v, "recomputed", 1, "%.0f"), wall_ms(v)] for n, v in r.items()]
        sections.append("### The dual after an edit: `update_dual` against `compute_dual`\n\n100³ grid; edit 0: a 2³ block "
                        "pillowed, 1: that pillow sheet extracted, 2: a grid sheet diced; classify 0/1. `%s`\n\n" % cmd +
                        table(["row", "hexes", "sheets recomputed", "wall ms"], rows))

    # Smoothing.
    if "smoothing" in only:
        # Each benchmark is one smooth() call (a fresh copy of the input each repetition):
        # the first repetition in a process meets fresh memory, the others reuse it.
        flt = "BM_Smooth/case:0/size:0/threads:1/rounds:1/" if quick else "BM_Smooth/.*rounds:1/"
        args = ["--benchmark_filter=" + flt] + rep
        cmd, r = gbench(a.build, "bench_smooth", args)
        if not quick:
            cmd10, r10 = gbench(a.build, "bench_smooth", ["--benchmark_filter=BM_Smooth/.*size:0/.*rounds:10/"] + rep)
            cmd += "`, `" + cmd10
            r.update(r10)
        names = {"0": "perturbed grid", "1": "ball", "2": "pillowed grid", "3": "rockerarm split"}
        rows = []
        for n, v in r.items():
            case = re.search(r"case:(\d)", n).group(1)
            rows.append([short(n).replace("BM_Smooth/", "").replace("/real_time", ""), names.get(case, case), col(v, "hexes", 1, "%.0f"),
                         re.search(r"threads:(\d+)", n).group(1), wall_ms(v), cpu_ms(v), col(v, "hex-it/s", 1e-6),
                         col(v, "min0", 1, "%.4f") + " → " + col(v, "min1", 1, "%.4f"),
                         col(v, "ave0", 1, "%.4f") + " → " + col(v, "ave1", 1, "%.4f")])
        sections.append("### Smoothing\n\n`smooth()` (core/smooth.hpp) on `bench_smooth`'s cases (tools/bench/"
                        "bench_smooth.cpp: a perturbed grid, a ball, a grid with its central block pillowed) at "
                        "about 10⁵ (size 0) and 2·10⁶ (size 1) hexes, and a curved CAD part (the published "
                        "rockerarm.mesh split 1-to-8 once, 84,800 hexes, size 0, or twice, 678,400, size 1), one round and the closing phase (and the "
                        "default 10 rounds at 10⁵); M hex-it/s is hexes times rounds over the wall time; CPU ms "
                        "is the calling thread's (with two threads, its share). `%s`\n\n" % cmd +
                        table(["row", "case", "hexes", "threads", "wall ms", "CPU ms", "M hex-it/s", "min", "ave"], rows))

    # Refinement.
    if "refinement" in only:
        flt = "CentredBlockToCells/64" if quick else "CentredBlock/(64|128)/1|CentredBlock1T|ToCells"
        args = ["--benchmark_counters_tabular=true", "--benchmark_filter=" + flt] + (["--benchmark_repetitions=%d" % runs] if runs > 1 else [])
        cmd, r = gbench(a.build, "bench_refine", args)
        rows = [[short(n), col(v, "out_hexes", 1, "%.0f"), wall_ms(v), col(v, "out_hexes/s", 1e-6), col(v, "user_s", 1, "%.3f"),
                 col(v, "sys_s", 1, "%.3f"), col(v, "peak_MiB", 1, "%.0f")] for n, v in r.items()]
        sections.append("### 2-refinement\n\n`refine_grid` (`BM_RefineCentredBlock*`: lattice view, closure, planning of the "
                        "six family orders, instantiation, the result's kernel, the dual/ checks, the quality tables; "
                        "`1T` on one thread) and the refinement proper up to welded cells (`*ToCells`, one thread, "
                        "after one untimed run). M out hexes/s per CPU second. `%s`\n\n" % cmd +
                        table(["row", "output hexes", "wall ms", "M out hexes/s", "user s", "system s", "peak MiB"], rows))

    # One-shot commands.
    if "commands" in only:
        work = tempfile.mkdtemp(prefix="hexdual-perf-")
        try:
            rows = []
            cases = [(32, "8-23")] if quick else [(64, "16-47"), (128, "32-95")]
            for n, b in cases:
                c = [hd, "refine", "--grid", "%dx%dx%d" % (n, n, n), "--region", "box:%s,%s,%s" % (b, b, b),
                     "-o", os.path.join(work, "r.vtu"), "--binary", "--quiet"]
                log("timing " + " ".join(c))
                w, u, s, rss = timed(c, work, runs)
                rows.append(["`hexdual refine --grid %d³ --region box:%s,%s,%s -o r.vtu --binary --quiet`" % (n, b, b, b),
                             spread(w, "%.2f"), spread(u, "%.2f"), spread(s, "%.2f"), spread(rss, "%.0f")])
            dem = os.path.join(ROOT, "tools", "examples", "jacksboro_fault_dem.asc")
            terrain = os.path.join(work, "jacksboro.vtu")
            pillowed = os.path.join(work, "jacksboro_pillowed.vtu")
            sh([hd, "grid", "--dem", dem, "--columns", "40x34", "--layers", "10", "-o", terrain])
            cells = ",".join(str(i + 40 * (j + 34 * k)) for k in (1, 2) for j in (10, 11) for i in (10, 11))
            sh([hd, "pillow", terrain, "--cells", cells, "-o", pillowed])
            c = [hd, "smooth", pillowed, "-o", os.path.join(work, "s.vtu")]
            log("timing " + " ".join(c))
            w, u, s, rss = timed(c, work, runs)
            rows.append(["`hexdual smooth` of the quick start's pillowed terrain (13,624 hexes, 10 rounds)",
                         spread(w, "%.2f"), spread(u, "%.2f"), spread(s, "%.2f"), spread(rss, "%.0f")])
        finally:
            shutil.rmtree(work, ignore_errors=True)
        sections.append("### One-shot commands\n\nEach a fresh process under `/usr/bin/time` (%d run%s): grid generation, "
                        "the work, the checks and the quality tables, the binary VTU written.\n\n" % (runs, "" if runs == 1 else "s") +
                        table(["command", "wall s", "user s", "system s", "peak RSS MB"], rows))

    # Files.
    if "files" in only:
        io_runs = [["--sizes", "100k", "--runs", "1", "--no-vtk"]] if quick else \
            [["--sizes", "100k,1m", "--runs", "7"], ["--sizes", "8m", "--runs", "3"]]
        parts = []
        for args in io_runs:
            c = [sys.executable, os.path.join(ROOT, "tools", "bench", "io_bench.py"), "--hexdual", hd] + args
            log("running tools/bench/io_bench.py " + " ".join(args))
            parts.append("`tools/bench/io_bench.py %s`\n\n%s" % (" ".join(args), sh(c, cwd=ROOT).strip()))
        # ASCII readers against meshio's, VTK's and Gmsh's on the same 2.2 M-hex files.
        ascii_args = ["--n", "20", "--runs", "1", "--readers", "hexdual"] if quick else ["--runs", "3"]
        c = [sys.executable, os.path.join(ROOT, "tools", "bench", "ascii_readers.py"), "--build", a.build] + ascii_args
        log("running tools/bench/ascii_readers.py " + " ".join(ascii_args))
        parts.append("ASCII readers, hexdual's against meshio's, VTK's and Gmsh's: `tools/bench/ascii_readers.py %s`\n\n%s" %
                     (" ".join(ascii_args), sh(c, cwd=ROOT).strip()))
        sections.append("### Reading and writing files\n\nFresh processes on box grids written by `hexdual grid --box "
                        "--binary`; VTK 9.1's reader timed in the same run.\n\n" + "\n\n".join(parts))

    load1 = os.getloadavg()
    ended = datetime.datetime.now(datetime.timezone.utc)
    head = ["## Tables generated by `tools/bench/perf_tables.py%s%s`" % (" --quick" if quick else "",
                                                                      " --only " + a.only if a.only else ""), "",
            "| | |", "|---|---|",
            "| date | %s – %s UTC |" % (started.strftime("%Y-%m-%d %H:%M"), ended.strftime("%H:%M")),
            "| CPU | %s, %d cores |" % (m["cpu"], m["cores"]),
            "| RAM | %s |" % m["ram"],
            "| system | %s, %s |" % (m["os"], m["kernel"]),
            "| compiler | %s |" % m["compiler"],
            "| build | %s, commit %s |" % (m["build"], m["commit"]),
            "| load average (1, 5, 15 min) | start %.2f %.2f %.2f, end %.2f %.2f %.2f |" % (load0 + load1),
            ""]
    if quick:
        head += ["**Quick mode: one small case of each part, to check the script. Not for the documentation.**", ""]
    if only != set(SECTIONS):
        head += ["Sections run: %s (`--only`); the others are not in this block." %
                 ", ".join(x for x in SECTIONS if x in only), ""]
    block = "\n".join(head) + "\n" + "\n\n".join(sections) + "\n"

    text = None
    if os.path.exists(output):
        with open(output) as f:
            text = f.read()
    if text is not None and BEGIN in text and END in text:
        i, j = text.index(BEGIN) + len(BEGIN), text.index(END)
        text = text[:i] + "\n" + block + text[j:]
    else:
        text = BEGIN + "\n" + block + END + "\n"
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    with open(output + ".tmp", "w") as f:
        f.write(text)
    os.replace(output + ".tmp", output)
    log("wrote " + output)


if __name__ == "__main__":
    main()
