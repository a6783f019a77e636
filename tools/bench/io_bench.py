#!/usr/bin/python3
"""Process-level benchmark of mesh reading and writing: the real `hexdual` commands, each
in a fresh process, on generated box grids of 10^5, 10^6 and 8*10^6 hexes, with VTK's own
XML reader timed side by side on the same files in the same run.

    tools/bench/io_bench.py [--hexdual build/tools/hexdual] [--compare OLD_HEXDUAL]
                            [--sizes 100k,1m,8m] [--runs 5] [--dir /tmp/hexdual-io-bench]

Every command runs --runs times; the table gives the minimum and the median wall time and
the median peak RSS (/usr/bin/time's "maximum resident set size"). With --compare, the old
binary's runs alternate with the new one's (the machine's speed drifts over minutes, so
interleaving keeps the comparison fair). VTK's reader runs in /usr/bin/python3 (Debian
python3-vtk9, installed with apt-get if missing); its time is the read alone, measured
inside the process around vtkXMLUnstructuredGridReader.Update() (the import excluded), and
its RSS is the whole process's. Prints a Markdown table.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

SIZES = {"100k": (50, 50, 40), "1m": (100, 100, 100), "8m": (200, 200, 200)}

VTK_READ = r"""
import sys, time
import vtk
r = vtk.vtkXMLUnstructuredGridReader() if sys.argv[1].endswith(".vtu") else vtk.vtkUnstructuredGridReader()
r.SetFileName(sys.argv[1])
t = time.perf_counter()
r.Update()
t = time.perf_counter() - t
g = r.GetOutput()
assert g.GetNumberOfCells() > 0
print("%.6f %d" % (t, g.GetNumberOfCells()))
"""


def have_vtk():
    return subprocess.run(["/usr/bin/python3", "-c", "import vtk"], capture_output=True).returncode == 0


def ensure_vtk():
    if have_vtk():
        return True
    print("io_bench: installing python3-vtk9 (Debian) for VTK's reader", file=sys.stderr)
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(sudo + ["apt-get", "update", "-q"], env=env)
    subprocess.run(sudo + ["apt-get", "install", "-y", "-q", "--no-install-recommends", "python3-vtk9"], env=env)
    return have_vtk()


def timed(cmd, cwd):
    """Runs cmd under /usr/bin/time; returns (wall seconds, peak RSS in MB, stdout, CPU seconds)."""
    fd, tf = tempfile.mkstemp()
    os.close(fd)
    try:
        p = subprocess.run(["/usr/bin/time", "-f", "%e %M %U %S", "-o", tf] + cmd, cwd=cwd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError("failed: %s\n%s" % (" ".join(cmd), p.stderr))
        wall, rss, user, system = open(tf).read().split()[-4:]
        timed.cpu = float(user) + float(system)
        return float(wall), int(rss) / 1024.0, p.stdout
    finally:
        os.remove(tf)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap.add_argument("--hexdual", default=os.path.join(root, "build", "tools", "hexdual"))
    ap.add_argument("--compare", help="an older hexdual binary, run alternately with the new one")
    ap.add_argument("--sizes", default="100k,1m,8m")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--dir", default=os.path.join(tempfile.gettempdir(), "hexdual-io-bench"))
    ap.add_argument("--no-vtk", action="store_true", help="skip VTK's reader")
    a = ap.parse_args()

    binaries = [("new", os.path.abspath(a.hexdual))]
    if a.compare:
        binaries.append(("old", os.path.abspath(a.compare)))
    vtk_ok = not a.no_vtk and ensure_vtk()
    if not a.no_vtk and not vtk_ok:
        print("io_bench: VTK is not available; its column is left out", file=sys.stderr)
    os.makedirs(a.dir, exist_ok=True)

    rows = []  # (size label, hexes, command, binary label, [wall], [rss])
    mesh_mb = {}  # the mesh's own bytes (kernel, points, attributes), from bench_io
    for size in a.sizes.split(","):
        nx, ny, nz = SIZES[size]
        hexes = nx * ny * nz
        d = os.path.join(a.dir, size)
        os.makedirs(d, exist_ok=True)
        g = os.path.join(d, "g.vtu")
        subprocess.run([binaries[0][1], "grid", "--box", "%dx%dx%d" % (nx, ny, nz), "--binary", "-o", g],
                       check=True, capture_output=True)
        subprocess.run([binaries[0][1], "convert", g, os.path.join(d, "g.vtk"), "--binary"], check=True,
                       capture_output=True)
        mb = os.path.getsize(g) / 1e6
        cmds = [
            ("info g.vtu", ["info", "g.vtu"]),
            ("convert g.vtu c.vtu --binary", ["convert", "g.vtu", "c.vtu", "--binary"]),
            ("convert g.vtu c.vtk --binary", ["convert", "g.vtu", "c.vtk", "--binary"]),
            ("info g.vtk (binary legacy)", ["info", "g.vtk"]),
            ("convert g.vtu c.msh --binary", ["convert", "g.vtu", "c.msh", "--binary"]),
            ("dual g.vtu", ["dual", "g.vtu"]),
        ]
        results = {}
        for r in range(a.runs):
            for name, args in cmds:
                for label, exe in binaries:
                    try:
                        w, m, _ = timed([exe, "--quiet"] + args if label == "new" else [exe] + args, d)
                    except RuntimeError as e:
                        print("io_bench: %s" % e, file=sys.stderr)
                        continue
                    results.setdefault((name, label), ([], [], []))
                    results[(name, label)][0].append(w)
                    results[(name, label)][1].append(m)
                    results[(name, label)][2].append(timed.cpu)
            bench_io = os.path.join(os.path.dirname(binaries[0][1]), "bench_io")
            if os.path.exists(bench_io):
                # hexdual's read alone, timed inside a fresh process as VTK's is below.
                for f in ("g.vtu", "g.vtk"):
                    w, m, out = timed([bench_io, "read", f], d)
                    key = ("read_raw_mesh %s (read alone; bench_io read)" % f, "new")
                    results.setdefault(key, ([], [], []))
                    results[key][0].append(float(out.split()[0]))
                    results[key][1].append(m)
                    mesh_mb[size] = int(out.split()[3]) / 2**20
            if vtk_ok:
                for f in ("g.vtu", "g.vtk"):
                    w, m, out = timed(["/usr/bin/python3", "-c", VTK_READ, f], d)
                    reader = "vtkXMLUnstructuredGridReader" if f.endswith(".vtu") else "vtkUnstructuredGridReader"
                    key = ("%s %s (read alone)" % (reader, f), "VTK 9")
                    results.setdefault(key, ([], [], []))
                    results[key][0].append(float(out.split()[0]))
                    results[key][1].append(m)
        for (name, label), (walls, rss, cpu) in results.items():
            rows.append((size, hexes, mb, name, label, walls, rss, cpu))
        for f in ("c.vtu", "c.vtk", "c.msh"):
            p = os.path.join(d, f)
            if os.path.exists(p):
                os.remove(p)

    # CPU time (user + system) is given for whole processes: on a shared machine it is
    # what wall time would be without the other load. The read-alone rows time the read
    # inside the process, so their CPU column is left empty.
    print("| size | command | binary | runs | min s | median s | ns/hex (median) | CPU s (median) | peak RSS MB (median) | B/hex |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for size, hexes, mb, name, label, walls, rss, cpu in rows:
        med = statistics.median(walls)
        mrss = statistics.median(rss)
        c = "%.3f" % statistics.median(cpu) if cpu else ""
        print("| %s (%d hexes, %.0f MB VTU) | `%s` | %s | %d | %.3f | %.3f | %.0f | %s | %.0f | %.0f |" %
              (size, hexes, mb, name, label, len(walls), min(walls), med, 1e9 * med / hexes, c, mrss, mrss * 2**20 / hexes))
    print()
    for size, m in mesh_mb.items():
        print("%s: the mesh itself (HexMesh::memory_bytes() + attributes) is %.0f MB" % (size, m))


if __name__ == "__main__":
    main()
