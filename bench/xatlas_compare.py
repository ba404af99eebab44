#!/usr/bin/env python3
"""lumel's chart layout against xatlas (PyPI `xatlas`) on the same triangles, in one run.

    cargo build --release -p lumel-cli
    python3 -m pip install xatlas numpy
    python3 bench/xatlas_compare.py --lumel target/release/lumel --out /tmp/atlasbench

For each input (builtin:cornell, builtin:cloister and the meshes of make_atlas_meshes.py, or the
--input list) the script

1. runs `lumel bench atlas --json --export-obj --export-uv` on it: lumel merges the input into one
   object, lays it out `--runs` times (median wall time of the layout alone, loading excluded)
   and writes the triangles it laid out as OBJ and its triangle footprints in texels;
2. reads that OBJ and runs xatlas on exactly those triangles: one `add_mesh`, `generate` timed
   alone (median of `--xatlas-runs`), texels_per_unit = 1 / lumel's texel size, resolution 0
   (one atlas sized to fit; lumel's pages are at most 2048), bilinear on, block align off, for
   each padding of `--xatlas-padding`;
3. counts covered texels of both layouts with the same code (`covered`, a numpy copy of
   `for_covered` in crates/lumel-atlas/src/layout.rs: a texel is covered when its open square
   overlaps a triangle, separating axes, f32 arithmetic as in Rust). Utilisation = covered ÷ page
   texels (xatlas: width × height × atlases), as `Atlas::utilisation`. lumel's own count is
   checked against this one;
4. measures the gutter: the fewest empty texels between covered texels of two different charts
   (Chebyshev), so the paddings can be compared by what they leave.

It prints a Markdown table and writes it with the raw numbers to OUT/results.{md,json}.
Wall and CPU time are medians over the runs. xatlas's CPU time is the process's (all threads:
its task scheduler may use every core); lumel's layout runs on one thread and its CPU time is
that thread's. On a shared machine CPU time is the steadier of the two.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
F32 = np.float32


def read_obj(path):
    """Positions and triangles of an OBJ of `v x y z` and `f a b c` lines (1-based)."""
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                f.append([int(c.split("/")[0]) - 1 for c in line.split()[1:4]])
    return np.array(v, dtype=np.float64).astype(F32), np.array(f, dtype=np.uint32)


def read_lumel_uv(path):
    """lumel's `write_uv` file: [(width, height, chart[n], corners[n, 3, 2] f32)] per page."""
    b = open(path, "rb").read()
    (pages,) = np.frombuffer(b, "<u4", 1, 0)
    off, out = 4, []
    for _ in range(pages):
        w, h, n = np.frombuffer(b, "<u4", 3, off)
        off += 12
        rec = np.frombuffer(b, np.dtype([("chart", "<u4"), ("p", "<f4", (6,))]), int(n), off)
        off += 28 * int(n)
        out.append((int(w), int(h), rec["chart"].astype(np.int64), rec["p"].reshape(-1, 3, 2).astype(F32)))
    return out


def covered(width, height, tris, chart, budget=1 << 23):
    """Conservative coverage of triangles `tris` [n, 3, 2] (f32 texel coordinates) on a
    width × height page, exactly as lumel's `for_covered` + `square_overlaps`.
    Returns (count of covered texels, label image: chart + 1 of the first chart covering each
    texel, 0 where none, number of texels covered by two different charts)."""
    tris = np.ascontiguousarray(tris, dtype=F32)
    label = np.zeros(width * height, dtype=np.int64)
    overlap = np.zeros(width * height, dtype=bool)
    lo, hi = tris.min(axis=1), tris.max(axis=1)
    ok = np.isfinite(lo).all(1) & np.isfinite(hi).all(1)
    x0 = np.floor(lo[:, 0]).astype(np.int64)
    y0 = np.floor(lo[:, 1]).astype(np.int64)
    x1 = np.ceil(hi[:, 0]).astype(np.int64) - 1
    y1 = np.ceil(hi[:, 1]).astype(np.int64) - 1
    nx = np.where(ok, np.maximum(x1 - x0 + 1, 0), 0)
    ny = np.where(ok, np.maximum(y1 - y0 + 1, 0), 0)
    cnt = nx * ny
    # Edge e: p = t[e], q = t[e+1], r = t[e+2]; side = (q - p) ⟂· (r - p), all in f32.
    edges = []
    for e in range(3):
        p, q, r = tris[:, e], tris[:, (e + 1) % 3], tris[:, (e + 2) % 3]
        d = q - p
        side = d[:, 0] * (r - p)[:, 1] - d[:, 1] * (r - p)[:, 0]
        edges.append((p, d, side))
    start = 0
    n = len(tris)
    while start < n:
        # A chunk of triangles whose boxes hold about `budget` texels (one big one alone).
        csum = np.cumsum(cnt[start:])
        end = start + max(1, int(np.searchsorted(csum, budget, side="right")))
        idx = np.arange(start, end)
        c = cnt[idx]
        total = int(c.sum())
        start = end
        if total == 0:
            continue
        t = np.repeat(idx, c)
        local = np.arange(total) - np.repeat(np.cumsum(c) - c, c)
        x = x0[t] + local % nx[t]
        y = y0[t] + local // nx[t]
        X, Y = x.astype(F32), y.astype(F32)
        X1, Y1 = X + F32(1), Y + F32(1)
        hit = ~((lo[t, 0] >= X1) | (hi[t, 0] <= X) | (lo[t, 1] >= Y1) | (hi[t, 1] <= Y))
        for p, d, side in edges:
            pt, dt, st = p[t], d[t], side[t]
            sep = st != F32(0)
            for cx, cy in ((X, Y), (X1, Y), (X, Y1), (X1, Y1)):
                s = (dt[:, 0] * (cy - pt[:, 1]) - dt[:, 1] * (cx - pt[:, 0])) * st
                sep &= s <= F32(0)
            hit &= ~sep
        inside = hit & (x >= 0) & (y >= 0) & (x < width) & (y < height)
        k = y[inside] * width + x[inside]
        ch = chart[t[inside]] + 1
        prev = label[k]
        overlap[k[(prev != 0) & (prev != ch)]] = True
        first = prev == 0
        label[k[first]] = ch[first]
        # Texels hit twice within this chunk by different charts.
        order = np.lexsort((ch, k))
        ks, cs = k[order], ch[order]
        dup = (ks[1:] == ks[:-1]) & (cs[1:] != cs[:-1])
        overlap[ks[1:][dup]] = True
    return int((label != 0).sum()), label.reshape(height, width), int(overlap.sum())


def gutter(label, overlaps, max_r=12):
    """Fewest empty texels between covered texels of different charts (Chebyshev distance − 1);
    −1 when charts share a texel, `max_r` or more when none are closer."""
    if overlaps:
        return -1
    h, w = label.shape
    for r in range(1, max_r + 1):
        for dy in range(0, r + 1):
            for dx in range(-r, r + 1):
                if max(abs(dx), dy) != r or (dy == 0 and dx < 0):
                    continue
                a = label[0 : h - dy, max(0, -dx) : w - max(0, dx)]
                b = label[dy:h, max(0, dx) : w + min(0, dx)]
                if np.any((a != 0) & (b != 0) & (a != b)):
                    return r - 1
    return max_r


def run_lumel(lumel, spec, out, runs, padding, texel_size):
    cmd = [lumel, "bench", "atlas", "--json", "--runs", str(runs), "--padding", str(padding),
           "--export-obj", os.path.join(out, "in"), "--export-uv", os.path.join(out, "uv"), spec]
    if texel_size:
        cmd[3:3] = ["--texel-size", str(texel_size)]
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def run_xatlas(pos, tris, texel_size, padding, runs):
    import xatlas

    walls, cpus, atlas = [], [], None
    for _ in range(runs):
        a = xatlas.Atlas()
        a.add_mesh(pos, tris)
        co = xatlas.ChartOptions()
        po = xatlas.PackOptions()
        po.padding = padding
        po.texels_per_unit = float(1.0 / texel_size)
        po.resolution = 0
        po.bilinear = True
        po.blockAlign = False
        t0, c0 = time.perf_counter(), time.process_time()
        a.generate(co, po)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        atlas = a
    return atlas, walls, cpus


def xatlas_layout(a):
    """Per atlas (width, height, chart ids, triangles in texels) of a generated xatlas.Atlas."""
    vmap, idx, uv = a[0]
    atlas_of, chart_of = a.get_mesh_vertex_assignment(0)
    w, h = int(a.width), int(a.height)
    # The binding divides xatlas's texel coordinates by width / height in f32; undo it.
    texel = (uv.astype(np.float64) * np.array([w, h])).astype(F32)
    tri = texel[idx.astype(np.int64)]
    tri_atlas = atlas_of[idx[:, 0]].astype(np.int64)
    tri_chart = chart_of[idx[:, 0]].astype(np.int64)
    count = max(1, int(a.atlas_count))
    return [(w, h, tri_chart[tri_atlas == i], tri[tri_atlas == i]) for i in range(count)]


def measure(pages):
    """Covered texels, page texels and smallest gutter over the pages of one layout."""
    cov, texels, gut, over = 0, 0, None, 0
    for w, h, chart, tri in pages:
        c, label, o = covered(w, h, tri, chart)
        g = gutter(label, o)
        cov, texels, over = cov + c, texels + w * h, over + o
        gut = g if gut is None else min(gut, g)
    return cov, texels, gut, over


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(HERE, "..", "target"))
    ap.add_argument("--lumel", default=os.path.join(target, "release", "lumel"))
    ap.add_argument("--out", default="/tmp/atlasbench")
    ap.add_argument("--input", action="append", help="scene spec (default: builtins + generated meshes)")
    ap.add_argument("--runs", type=int, default=5, help="lumel layout runs per input (median)")
    ap.add_argument("--xatlas-runs", type=int, default=3, help="xatlas generate runs per input (median)")
    ap.add_argument("--padding", type=int, default=2, help="lumel padding")
    ap.add_argument("--xatlas-padding", default="2,1,0", help="comma-separated xatlas paddings")
    ap.add_argument("--texel-size", type=float, help="override (default: lumel's, area / 2^20 texels)")
    ap.add_argument("--statue-n", type=int, default=100)
    a = ap.parse_args()
    if not os.access(a.lumel, os.X_OK):
        sys.exit(f"{a.lumel}: no lumel binary; run `cargo build --release -p lumel-cli` or pass --lumel")
    os.makedirs(a.out, exist_ok=True)
    inputs = a.input
    if not inputs:
        gen = os.path.join(a.out, "gen")
        subprocess.run([sys.executable, os.path.join(HERE, "make_atlas_meshes.py"), gen,
                        "--statue-n", str(a.statue_n)], check=True)
        inputs = ["builtin:cornell", "builtin:cloister", os.path.join(gen, "machine.obj"),
                  os.path.join(gen, "statue.obj")]
    import xatlas

    cpus = len(os.sched_getaffinity(0))
    print(f"xatlas {xatlas.__version__}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
          f"{cpus} usable by this process; lumel: {a.lumel}; load {os.getloadavg()}")
    rows, raw = [], []
    head = ("| input | triangles | texel m | tool | padding | gutter | charts | pages | page texels "
            "| covered | utilisation | wall s | CPU s |")
    print(head)
    print("|" + " --- |" * 13, flush=True)
    for spec in inputs:
        lj = run_lumel(a.lumel, spec, a.out, a.runs, a.padding, a.texel_size)
        name, ts = lj["name"], lj["texel_size"]
        lpages = read_lumel_uv(os.path.join(a.out, "uv", f"{name}.lumel-uv.bin"))
        lcov, ltex, lgut, lover = measure(lpages)
        if lcov != lj["covered_texels"] or ltex != lj["page_texels"]:
            print(f"warning: {name}: numpy count {lcov}/{ltex} differs from lumel's "
                  f"{lj['covered_texels']}/{lj['page_texels']}", file=sys.stderr)
        entry = {"input": spec, "name": name, "triangles": lj["triangles"], "texel_size": ts,
                 "lumel": dict(lj, numpy_covered=lcov, gutter=lgut, overlap_texels=lover), "xatlas": []}
        label = spec if spec.startswith("builtin:") else os.path.basename(spec)
        row = [label, f"{lj['triangles']:,}", f"{ts:.5f}"]
        lcpu = lj.get("median_cpu_s")
        line = row + ["lumel", str(a.padding), str(lgut), str(lj["charts"]), str(lj["pages"]),
                      f"{ltex:,}", f"{lcov:,}", f"{lcov / ltex:.3f}", f"{lj['median_s']:.3f}",
                      "-" if lcpu is None else f"{lcpu:.3f}"]
        print("| " + " | ".join(line) + " |", flush=True)
        rows.append(line)
        pos, tris = read_obj(os.path.join(a.out, "in", f"{name}.obj"))
        assert len(tris) == lj["triangles"], (len(tris), lj["triangles"])
        for pad in [int(p) for p in a.xatlas_padding.split(",") if p != ""]:
            atlas, walls, cpus = run_xatlas(pos, tris, ts, pad, a.xatlas_runs)
            xpages = xatlas_layout(atlas)
            xcov, xtex, xgut, xover = measure(xpages)
            wall, cpu = statistics.median(walls), statistics.median(cpus)
            big = any(w > 2048 or h > 2048 for w, h, _, _ in xpages)
            entry["xatlas"].append({"padding": pad, "charts": int(atlas.chart_count), "atlases": len(xpages),
                                    "size": [int(atlas.width), int(atlas.height)], "page_texels": xtex,
                                    "covered_texels": xcov, "utilisation": xcov / xtex, "gutter": xgut,
                                    "overlap_texels": xover, "walls": walls, "cpus": cpus, "median_s": wall, "median_cpu_s": cpu,
                                    "own_utilisation": [float(atlas.get_utilization(i)) for i in range(len(xpages))],
                                    "over_2048": big})
            line = row + ["xatlas " + xatlas.__version__, str(pad), str(xgut), str(atlas.chart_count),
                          str(len(xpages)) + (" (>2048)" if big else ""), f"{xtex:,}", f"{xcov:,}",
                          f"{xcov / xtex:.3f}", f"{wall:.3f}", f"{cpu:.3f}"]
            print("| " + " | ".join(line) + " |", flush=True)
            rows.append(line)
        raw.append(entry)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(raw, f, indent=1)
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write(head + "\n|" + " --- |" * 13 + "\n")
        f.writelines("| " + " | ".join(r) + " |\n" for r in rows)
    print(f"load {os.getloadavg()}; wrote {a.out}/results.md and results.json")


if __name__ == "__main__":
    main()
