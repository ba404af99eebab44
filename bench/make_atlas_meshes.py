#!/usr/bin/env python3
"""Generates the two synthetic meshes of the atlas benchmark (BENCHMARKS.md, "Atlas layout vs
xatlas") as OBJ files: positions and triangles only, every position written once.

    python3 bench/make_atlas_meshes.py OUT_DIR [--statue-n 100]

statue.obj   a cube-sphere (6 x n x n quads, 12 n^2 triangles; n = 100 gives 120,000) stretched
             to 1.7 m tall and displaced by a sum of random-direction waves: curved everywhere,
             so both tools make many charts.
machine.obj  an architectural / mechanical kit: a floor slab, a 6 x 4 grid of columns (48-sided
             cylinders in 8 stacked rings with box plinths and capitals), beams, and runs of thin
             pipes (32-sided), about 30,000 triangles.

Deterministic (fixed seed); needs numpy only.
"""
import argparse
import os

import numpy as np


def write_obj(path, positions, triangles, name):
    positions = np.asarray(positions, dtype=np.float32)
    triangles = np.asarray(triangles, dtype=np.int64)
    # One entry per distinct position (exact float32 equality), so both tools see one topology.
    uniq, inverse = np.unique(positions, axis=0, return_inverse=True)
    tris = inverse.reshape(-1)[triangles]
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    tris = tris[keep]
    with open(path, "w") as f:
        f.write(f"# {name}: {len(uniq)} vertices, {len(tris)} triangles\no {name}\n")
        # repr of a float32 widened to float64 round-trips through a float32 parse.
        f.write("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in uniq))
        f.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris))
    return len(tris)


def statue(n, seed=7):
    """Cube-sphere of 6 n^2 quads, displaced along the radius."""
    rng = np.random.default_rng(seed)
    s = np.linspace(-1.0, 1.0, n + 1)
    u, v = np.meshgrid(s, s, indexing="ij")
    faces = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            p = np.zeros((n + 1, n + 1, 3))
            p[..., axis] = sign
            p[..., (axis + 1) % 3] = u * sign  # keep every face's winding outward
            p[..., (axis + 2) % 3] = v
            faces.append(p.reshape(-1, 3))
    dirs = np.concatenate(faces)
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    # Radial displacement: waves of several frequencies in random directions.
    r = np.ones(len(dirs))
    for freq, amp in [(2, 0.12), (3, 0.08), (5, 0.05), (9, 0.03), (15, 0.015), (23, 0.008)]:
        for _ in range(3):
            k = rng.normal(size=3)
            k /= np.linalg.norm(k)
            r += amp * np.sin(freq * dirs @ k + rng.uniform(0, 2 * np.pi))
    pos = dirs * r[:, None] * np.array([0.5, 0.85, 0.45])
    pos[:, 1] += 0.85
    tris = []
    per_face = (n + 1) * (n + 1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).reshape(-1)
    b, c, d = a + (n + 1), a + (n + 1) + 1, a + 1
    for f in range(6):
        o = f * per_face
        tris.append(np.stack([a + o, b + o, c + o], 1))
        tris.append(np.stack([a + o, c + o, d + o], 1))
    return pos, np.concatenate(tris)


class Builder:
    def __init__(self):
        self.pos, self.tris = [], []
        self.count = 0

    def add(self, pos, tris):
        self.pos.append(np.asarray(pos, dtype=np.float64))
        self.tris.append(np.asarray(tris, dtype=np.int64) + self.count)
        self.count += len(pos)

    def box(self, lo, hi):
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        c = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
        p = lo + c * (hi - lo)
        # corners indexed x*4 + y*2 + z; outward-wound quads
        quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        t = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
        self.add(p, t)

    def cylinder(self, base, axis, radius, length, segments, rings):
        """Capped cylinder from `base` along unit `axis` (0, 1 or 2)."""
        ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
        h = np.linspace(0, length, rings + 1)
        a1, a2 = (axis + 1) % 3, (axis + 2) % 3
        ring = np.zeros((rings + 1, segments, 3))
        ring[..., axis] = h[:, None]
        ring[..., a1] = radius * np.cos(ang)[None, :]
        ring[..., a2] = radius * np.sin(ang)[None, :]
        p = ring.reshape(-1, 3)
        centres = np.zeros((2, 3))
        centres[1, axis] = length
        p = np.concatenate([p, centres]) + np.asarray(base, float)
        t = []
        for r in range(rings):
            for s in range(segments):
                a, b = r * segments + s, r * segments + (s + 1) % segments
                t += [(a, b, b + segments), (a, b + segments, a + segments)]
        c0, c1 = len(p) - 2, len(p) - 1
        top = rings * segments
        for s in range(segments):
            t.append((c0, (s + 1) % segments, s))
            t.append((c1, top + s, top + (s + 1) % segments))
        self.add(p, t)


def machine():
    m = Builder()
    m.box((-1, -0.3, -1), (21, 0, 13))  # floor slab
    for i in range(6):
        for j in range(4):
            x, z = 2 + 3.4 * i, 2 + 3 * j
            m.box((x - 0.45, 0, z - 0.45), (x + 0.45, 0.4, z + 0.45))  # plinth
            m.cylinder((x, 0.4, z), 1, 0.3, 3.6, 48, 8)  # shaft
            m.box((x - 0.5, 4.0, z - 0.5), (x + 0.5, 4.35, z + 0.5))  # capital
    for j in range(4):  # beams along x
        z = 2 + 3 * j
        m.box((1.4, 4.35, z - 0.25), (19.6, 4.85, z + 0.25))
    for i in range(6):  # beams along z
        x = 2 + 3.4 * i
        m.box((x - 0.2, 4.85, 1.4), (x + 0.2, 5.2, 11.6))
    for k in range(8):  # pipe runs along x under the beams
        z = 1.0 + 1.5 * k
        m.cylinder((0.5, 3.2 + 0.25 * (k % 3), z), 0, 0.09, 20.0, 32, 40)
    for k in range(12):  # small boxes: valves, brackets
        x = 1 + 1.6 * k
        m.box((x, 3.0, 0.7), (x + 0.3, 3.6, 1.3))
    return np.concatenate(m.pos), np.concatenate(m.tris)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--statue-n", type=int, default=100, help="quads per cube face side (12 n^2 triangles)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for name, (p, t) in [("statue", statue(a.statue_n)), ("machine", machine())]:
        path = os.path.join(a.out, f"{name}.obj")
        n = write_obj(path, p, t, name)
        print(f"wrote {path}: {n} triangles")


if __name__ == "__main__":
    main()
