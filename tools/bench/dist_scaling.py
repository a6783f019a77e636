#!/usr/bin/python3
"""Strong and weak scaling of the distributed refinement (`mpirun -np N hexdual refine
... -o OUT.pvtu`, dist/): per rank count, the wall time of the whole mpirun, the report's
phases (plan, partition, instantiate, check, write), the output hexes per second per rank, every
rank's peak resident set (at the end and after each phase) and the bytes it passed to MPI itself (the distributed check's
faces included), the faces matched across ranks, and the octants p4est shipped. Measure on a quiet machine (the script prints the load average first).

    tools/bench/dist_scaling.py [--build build] [--ranks 1,2,4] [--side 128] [--weak-side 64] [--out DIR]
                                [--levels L] [--margin M] [--no-weak]

Strong: --grid S^3 with the centred box from M to S-M-1 (default M = S/4: (S/2)^3 cells),
every rank count. --levels L refines every box L times (a box spec is the region its
input cells cover, at every level). Weak: per rank count
N, a grid of N slabs of W^3 (W x W x N*W cells) with a centred box of (W/2)^3 cells per
slab along z, so each rank has about the same work. Ranks above the cores are
oversubscribed (--oversubscribe): their times then measure sharing, not scaling.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time


def run(build, ranks, grid, regions, out, levels=1):
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), os.path.join(build, "tools", "hexdual"), "refine", "--grid", grid]
    for r in regions:
        cmd += ["--region", r]
    if levels > 1:
        cmd += ["--levels", str(levels)]
    cmd += ["-o", out, "--binary", "--json"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit("failed: " + " ".join(cmd) + "\n" + p.stdout + p.stderr)
    rep = json.loads(p.stdout.strip().splitlines()[-1])
    return " ".join(cmd), wall, rep


def row(kind, ranks, cmd, wall, rep):
    s = rep["seconds"]
    hexes = rep["hexes_per_rank"]
    per_rank = max(hexes) / max(s["instantiate"], 1e-9)
    rss = max(rep["peak_rss_bytes"])
    after = rep["peak_rss_after"]
    phases = " / ".join(f"{max(after[k]) / 2**20:.0f}" for k in ("input", "plan", "partition", "piece"))
    print(f"| {kind} | {ranks} | {rep['hexes']:,} | {wall:.2f} | {s['total']:.2f} | {s['plan']:.2f} | {s['partition']:.2f} | "
          f"{s['instantiate']:.2f} | {s['check']:.2f} | {s['write']:.2f} | {per_rank / 1e6:.2f} | {rss / 2**20:.0f} | "
          f"{rss / max(hexes):.0f} | {max(rep['bytes_sent']):,} | {max(rep['shared_faces']):,} | "
          f"{rep['shipped_octants']:,} | {phases} |")
    print(f"|  `{cmd}` |" + " |" * 16, file=sys.stderr)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--ranks", default="1,2,4")
    ap.add_argument("--side", type=int, default=128)
    ap.add_argument("--weak-side", type=int, default=64)
    ap.add_argument("--out", default=None)
    ap.add_argument("--levels", type=int, default=1)
    ap.add_argument("--margin", type=int, default=None, help="the strong box's distance from the grid's faces (default side/4)")
    ap.add_argument("--no-weak", action="store_true", help="the strong runs only")
    a = ap.parse_args()
    ranks = [int(x) for x in a.ranks.split(",")]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print("| run | ranks | hexes | wall s (mpirun) | total s | plan s | partition s | instantiate s | check s | write s | "
          "M hexes/s per rank (instantiate) | peak RSS MiB (max rank) | B per output hex (max rank) | "
          "bytes sent by hexdual (max rank) | faces matched across ranks (max rank) | octants shipped by p4est | "
          "peak RSS MiB after input / plan / partition / piece (max rank) |")
    print("|" + "---|" * 17)
    with tempfile.TemporaryDirectory(dir=a.out) as d:
        S = a.side
        h = a.side // 4 if a.margin is None else a.margin
        for n in ranks:
            cmd, wall, rep = run(a.build, n, f"{S}x{S}x{S}", [f"box:{h}-{S - h - 1},{h}-{S - h - 1},{h}-{S - h - 1}"],
                                 os.path.join(d, f"strong{n}.pvtu"), a.levels)
            row("strong", n, cmd, wall, rep)
        if a.no_weak:
            return
        W, q = a.weak_side, a.weak_side // 4
        for n in ranks:
            boxes = [f"box:{q}-{W - q - 1},{q}-{W - q - 1},{k * W + q}-{k * W + W - q - 1}" for k in range(n)]
            cmd, wall, rep = run(a.build, n, f"{W}x{W}x{n * W}", boxes, os.path.join(d, f"weak{n}.pvtu"), a.levels)
            row("weak", n, cmd, wall, rep)


if __name__ == "__main__":
    main()
