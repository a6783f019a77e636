#!/usr/bin/python3
"""ASCII mesh readers side by side: hexdual's MEDIT (.mesh), VTK legacy (.vtk) and Gmsh
2.2 / 4.1 (.msh) readers against meshio's, VTK's (vtkUnstructuredGridReader, .vtk) and
Gmsh's own (its Python API, .msh and .mesh) on the same files in one run, then the
one-shot `hexdual info`, `check` and `dual` on the .mesh file.

    tools/bench/ascii_readers.py [--build build] [--compare OLD_BENCH_IO] [--n 130]
                                 [--runs 3] [--dir /tmp/hexdual-ascii-bench]
                                 [--readers hexdual,meshio,vtk,gmsh]

The files: `hexdual grid --box NxNxN` (130: 2,197,000 hexes, 2,248,091 vertices) over
[0.3,1.4] x [-1.7,-0.4] x [2.9,3.6], so that the coordinates are the 15-17 digit numbers
real meshes hold (a unit grid's are shorter), written as MEDIT, then converted to VTK
legacy ASCII, Gmsh 2.2 and Gmsh 4.1 ASCII; each carries the MEDIT references
(medit_ref, all zero) as its point and cell data.

Each reader runs --runs times, each time in a fresh process (page faults and all), the
files in the page cache (the first run of each is a warm-up and is not counted). The time
is the read alone, measured inside the process: hexdual's `bench_io read FILE`
(read_raw_mesh, before the kernel is built), `meshio.read`, `vtkUnstructuredGridReader.
Update()`, `gmsh.open`. MB/s is file bytes / median time (10^6 bytes). Wall time is what a
user waits; CPU time (user + system of the process during the read) is what one core
spends, which other load on a shared machine does not inflate: both are given. With
--compare, an older bench_io runs alternately with the new one (before / after in one run).
Prints Markdown tables.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

PY_READ = r"""
import sys, time, resource
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
f, which = sys.argv[1], sys.argv[2]
if which == "meshio":
    import meshio
    t, c = time.perf_counter(), cpu()
    m = meshio.read(f)
    t, c = time.perf_counter() - t, cpu() - c
    n = sum(len(b.data) for b in m.cells if b.type == "hexahedron")
elif which == "vtk":
    import vtk
    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(f)
    t, c = time.perf_counter(), cpu()
    r.Update()
    t, c = time.perf_counter() - t, cpu() - c
    n = r.GetOutput().GetNumberOfCells()
elif which == "gmsh":
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    t, c = time.perf_counter(), cpu()
    gmsh.open(f)
    t, c = time.perf_counter() - t, cpu() - c
    n = len(gmsh.model.mesh.getElementsByType(5)[0])
    gmsh.finalize()
print("%.6f %d %.6f" % (t, n, c))
"""

# (reader, label, file kinds it reads)
READERS = [("hexdual", "hexdual (bench_io read)", {"mesh", "vtk", "msh22", "msh41"}),
           ("meshio", "meshio 7 (meshio.read)", {"mesh", "vtk", "msh22", "msh41"}),
           ("vtk", "VTK 9 (vtkUnstructuredGridReader)", {"vtk"}),
           ("gmsh", "Gmsh 4.8 (gmsh.open)", {"mesh", "msh22", "msh41"})]


def python_has(module):
    return subprocess.run(["/usr/bin/python3", "-c", "import " + module], capture_output=True).returncode == 0


def run_time(cmd, cwd):
    """Wall and CPU seconds (user + system) of a whole process, from /usr/bin/time."""
    fd, tf = tempfile.mkstemp()
    os.close(fd)
    try:
        p = subprocess.run(["/usr/bin/time", "-f", "%e %U %S", "-o", tf] + cmd, cwd=cwd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError("failed: %s\n%s" % (" ".join(cmd), p.stderr))
        wall, user, system = open(tf).read().split()[-3:]
        return float(wall), float(user) + float(system)
    finally:
        os.remove(tf)


def read_once(reader, exe, path, hexes):
    """(wall s, CPU s) of one read in a fresh process; checks the hex count."""
    if reader == "hexdual":
        out = subprocess.run([exe, "read", path], capture_output=True, text=True, check=True).stdout.split()
        wall, n, cpu = float(out[0]), int(out[2]), float(out[4])
    else:
        out = subprocess.run(["/usr/bin/python3", "-c", PY_READ, path, reader], capture_output=True, text=True,
                             check=True).stdout.split()
        wall, n, cpu = float(out[0]), int(out[1]), float(out[2])
    if n != hexes:
        raise RuntimeError("%s read %d hexes from %s, expected %d" % (reader, n, path, hexes))
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--compare", help="an older bench_io binary, run alternately with the new one")
    ap.add_argument("--n", type=int, default=130, help="grid cells per side (default 130: 2.2 M hexes)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--dir", default=os.path.join(tempfile.gettempdir(), "hexdual-ascii-bench"))
    ap.add_argument("--readers", default="hexdual,meshio,vtk,gmsh")
    a = ap.parse_args()
    hd = os.path.join(os.path.abspath(a.build), "tools", "hexdual")  # the commands run in --dir
    bench_io = os.path.join(os.path.abspath(a.build), "tools", "bench_io")
    wanted = set(a.readers.split(","))
    os.makedirs(a.dir, exist_ok=True)

    n = a.n
    hexes = n ** 3
    files = {"mesh": "g.mesh", "vtk": "g.vtk", "msh22": "g22.msh", "msh41": "g41.msh"}
    paths = {k: os.path.join(a.dir, v) for k, v in files.items()}
    grid = os.path.join(a.dir, "g.vtu")
    subprocess.run([hd, "--quiet", "grid", "--box", "%dx%dx%d" % (n, n, n), "--origin", "0.3,-1.7,2.9",
                    "--extent", "1.1,1.3,0.7", "--binary", "-o", grid], check=True, capture_output=True)
    subprocess.run([hd, "--quiet", "convert", grid, paths["mesh"]], check=True, capture_output=True)  # drops ijk
    subprocess.run([hd, "--quiet", "convert", paths["mesh"], paths["vtk"]], check=True, capture_output=True)
    subprocess.run([hd, "--quiet", "convert", paths["mesh"], paths["msh22"], "--format", "msh2"], check=True,
                   capture_output=True)
    subprocess.run([hd, "--quiet", "convert", paths["mesh"], paths["msh41"], "--format", "msh4"], check=True,
                   capture_output=True)
    os.remove(grid)

    readers = []
    for key, label, kinds in READERS:
        if key not in wanted:
            continue
        if key == "hexdual":
            readers.append((key, "new", label + (" new" if a.compare else ""), kinds, bench_io))
            if a.compare:
                readers.append((key, "old", label + " old", kinds, os.path.abspath(a.compare)))
        elif python_has({"meshio": "meshio", "vtk": "vtk", "gmsh": "gmsh"}[key]):
            readers.append((key, key, label, kinds, None))
        else:
            print("ascii_readers: %s is not installed (Debian: python3-%s); its rows are left out" %
                  (key, {"meshio": "meshio", "vtk": "vtk9", "gmsh": "gmsh"}[key]), file=sys.stderr)

    results = {}  # (kind, reader label) -> ([wall], [cpu])
    for kind, path in paths.items():
        for run in range(a.runs + 1):  # run 0 warms the page cache and is dropped
            for key, _, label, kinds, exe in readers:  # interleaved: drift hits all alike
                if kind not in kinds:
                    continue
                try:
                    wall, cpu = read_once(key, exe, path, hexes)
                except (RuntimeError, subprocess.CalledProcessError) as e:
                    print("ascii_readers: %s on %s: %s" % (label, files[kind], e), file=sys.stderr)
                    continue
                if run > 0:
                    r = results.setdefault((kind, label), ([], []))
                    r[0].append(wall)
                    r[1].append(cpu)

    print("%d hexes (a %d^3 grid), %d runs each, files in the page cache.\n" % (hexes, n, a.runs))
    print("| file | MB | reader | median wall s | MB/s (wall) | median CPU s | MB/s (CPU) | min wall s |")
    print("|---|---|---|---|---|---|---|---|")
    for kind, path in paths.items():
        mb = os.path.getsize(path) / 1e6
        for key, _, label, kinds, exe in readers:
            if (kind, label) not in results:
                continue
            walls, cpus = results[(kind, label)]
            w, c = statistics.median(walls), statistics.median(cpus)
            rate = lambda t: "%.0f" % (mb / t) if t > 0 else "–"  # a tiny file can read in under a clock tick
            print("| %s | %.1f | %s | %.2f | %s | %.2f | %s | %.2f |" %
                  (files[kind], mb, label, w, rate(w), c, rate(c), min(walls)))

    # Whole commands on the MEDIT file: read, kernel, and each command's own work.
    print("\n| command (fresh process, %s) | median wall s | median CPU s |" % files["mesh"])
    print("|---|---|---|")
    for cmd in (["info"], ["check"], ["dual"]):
        walls, cpus = [], []
        for run in range(a.runs):
            w, c = run_time([hd, "--quiet"] + cmd + [files["mesh"]], a.dir)
            walls.append(w)
            cpus.append(c)
        print("| `hexdual %s %s` | %.2f | %.2f |" % (" ".join(cmd), files["mesh"], statistics.median(walls),
                                                   statistics.median(cpus)))


if __name__ == "__main__":
    main()
