#!/usr/bin/env python3
"""Independent reference render of a lumel scene (the Cornell box) with Mitsuba 3.

The scene comes from lumel itself, exactly as lumel loads it (vertices, normals,
reflectances, emission, lights, camera), through the `dump_scene` example:

    cargo run --release -p lumel-io --example dump_scene -- builtin:cornell cornell.json

This script builds the same scene in Mitsuba 3 (`scalar_rgb`) and writes linear radiance
(cd/m², the units of lumel's HDR target) as an RGB OpenEXR:

* ``--mode gi`` (the reference): the emissive meshes are one-sided diffuse area emitters of
  radiance = the material's `emissive` (the Cornell light: LIGHT_LUMINANCE, white, facing
  down); lumel's punctual lights (the 4×4 grid standing in for the area light) are left out.
  Unidirectional path tracer, next-event estimation, `--max-depth` 64, Russian roulette from
  depth 5 (unbiased).
* ``--mode gi-lights`` (the reference for a scene lit by its own punctual lights, such as a
  Blender export): as ``gi``, every bounce, with the scene's plain point lights as Mitsuba point
  emitters of the same intensity (candela) beside its emissive meshes.
* ``--mode direct-points`` (the sanity check of geometry, camera and units against lumel's
  current direct-only bake): lumel's punctual lights as Mitsuba point emitters of the same
  intensity (candela), one bounce (max_depth 2), plus the emissive meshes seen directly
  (max_depth 1 render of the emitters) and not lighting anything — what lumel shows today.

Conventions checked: lumel is right-handed, y up; a camera looks along `forward` with `up`;
Mitsuba's `look_at(origin, target, up)` with `fov_axis='y'` gives the same view (image x to
the camera's right, row 0 at the top in both). Mitsuba's `diffuse` albedo is lumel's base
colour ρ (BRDF ρ/π, as lumel's L = ρ·E/π); both are linear RGB. Each triangle is wound so its
geometric normal is lumel's normal (the lit side: Mitsuba's diffuse BSDF and area emitter are
one-sided, like lumel's baker). Pixels are box-filtered (the mean radiance over the pixel).

Noise: the samples are rendered in `--passes` independent passes; the 8-bit PSNR between the
mean of the even and the odd passes (tone-mapped as lumel does, at the reference exposure) is
printed, and the final image's own noise is 6 dB lower than that split (half the variance
of each half, against each other: four times lower).

Usage (from the repository root):

    python3 -m pip install mitsuba numpy
    python3 tools/mitsuba_cornell.py --out crates/lumel-cli/tests/reference/cornell-mitsuba.exr
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def dump_scene(spec, path):
    cmd = ["cargo", "run", "--release", "-q", "-p", "lumel-io", "--example", "dump_scene", "--", spec, path]
    subprocess.run(cmd, check=True, cwd=REPO)


def write_ply(path, positions, normals, indices):
    """Binary little-endian PLY: one vertex per triangle corner, winding fixed to the normal."""
    p = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    tri = np.asarray(indices, dtype=np.int64).reshape(-1, 3).copy()
    g = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    shading = n[tri].sum(axis=1)
    flip = (g * shading).sum(axis=1) < 0.0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    verts = p[tri.reshape(-1)].astype("<f4")
    faces = np.arange(len(verts), dtype="<i4").reshape(-1, 3)
    with open(path, "wb") as f:
        f.write(
            (
                "ply\nformat binary_little_endian 1.0\n"
                f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
                f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
            ).encode()
        )
        rec = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
        rec["n"] = 3
        rec["i"] = faces
        f.write(verts.tobytes())
        f.write(rec.tobytes())
    return int(flip.sum())


def rgb(v):
    return {"type": "rgb", "value": [float(c) for c in v[:3]]}


def build_scene(mi, dump, tmp, args, part):
    """part: 'gi' | 'points' (point lights, one bounce) | 'emitters' (emitters seen directly)."""
    cam = dump["cameras"][args.camera]
    pos = np.array(cam["position"], dtype=np.float64)
    fwd = np.array(cam["forward"], dtype=np.float64)
    sensor = {
        "type": "perspective",
        "fov_axis": "y",
        "fov": math.degrees(cam["yfov"]),
        "near_clip": cam["znear"],
        "far_clip": cam["zfar"],
        "to_world": mi.ScalarTransform4f().look_at(
            origin=pos.tolist(), target=(pos + fwd).tolist(), up=cam["up"]
        ),
        "film": {
            "type": "hdrfilm",
            "width": args.width,
            "height": args.height,
            "rfilter": {"type": "box"},
            "pixel_format": "rgb",
            "component_format": "float32",
        },
        "sampler": {"type": "independent", "sample_count": args.spp},
    }
    if part in ("gi", "gi-lights"):
        integrator = {"type": "path", "max_depth": args.max_depth, "rr_depth": args.rr_depth}
    elif part == "points":
        integrator = {"type": "path", "max_depth": 2}
    else:
        integrator = {"type": "path", "max_depth": 1}
    scene = {"type": "scene", "integrator": integrator, "sensor": sensor}
    flipped = 0
    for i, m in enumerate(dump["meshes"]):
        mat = dump["materials"][m["material"]]
        if mat["textured"]:
            sys.exit(f"mesh {m['name']}: textured materials are not supported by this script")
        path = os.path.join(tmp, f"mesh{i}.ply")
        flipped += write_ply(path, m["positions"], m["normals"], m["indices"])
        emissive = np.array(mat["emissive"], dtype=np.float64)
        shape = {
            "type": "ply",
            "filename": path,
            "face_normals": True,
            "bsdf": {"type": "diffuse", "reflectance": rgb(mat["base_color"])},
        }
        if mat["double_sided"]:
            shape["bsdf"] = {"type": "twosided", "bsdf": shape["bsdf"]}
        if emissive.max() > 0.0 and part in ("gi", "gi-lights", "emitters"):
            shape["emitter"] = {"type": "area", "radiance": rgb(emissive)}
        scene[f"mesh{i}_{m['name']}"] = shape
    if part in ("points", "gi-lights"):
        for j, l in enumerate(dump["lights"]):
            if l["kind"] != "point" or l["range"] is not None or l["radius"] > 0.0:
                sys.exit(f"light {l['name']}: only plain point lights are emulated ({args.mode} mode)")
            c = np.array(l["color"], dtype=np.float64) * l["intensity"]
            scene[f"light{j}"] = {"type": "point", "position": l["position"], "intensity": rgb(c)}
    elif part == "gi" and args.verbose:
        print(f"  (the scene's {len(dump['lights'])} punctual lights are left out: emissive meshes light it)")
    return mi.load_dict(scene), flipped


# --- lumel's display pipeline (crates/lumel-render/src/color.rs), for the noise estimate --------


def pbr_neutral(c):
    start = 0.8 - 0.04
    desat = 0.15
    x = c.min(axis=-1, keepdims=True)
    offset = np.where(x < 0.08, x - 6.25 * x * x, 0.04)
    c = c - offset
    peak = c.max(axis=-1, keepdims=True)
    d = 1.0 - start
    new_peak = 1.0 - d * d / (peak + d - start)
    safe = np.where(peak > 0, peak, 1.0)
    s = c * (new_peak / safe)
    g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0)
    s = s * (1.0 - g) + new_peak * g
    return np.where(peak < start, c, s)


def srgb8(radiance, exposure):
    v = np.clip(pbr_neutral(np.maximum(radiance * exposure, 0.0)), 0.0, 1.0)
    e = np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1.0 / 2.4) - 0.055)
    return np.round(np.clip(e, 0.0, 1.0) * 255.0)


def reference_exposure(radiance):
    """The compare harness's default (lumel compare): middle grey / median lit luminance."""
    y = radiance @ np.array([0.2126, 0.7152, 0.0722])
    y = y[np.isfinite(y) & (y > 0)]
    return 0.18 / float(np.median(y)) if y.size else 1.0


def psnr8(a, b):
    mse = float(np.mean((a - b) ** 2))
    return math.inf if mse == 0 else 10.0 * math.log10(255.0**2 / mse)


def render_passes(mi, scene, passes, spp, seed0, label):
    sums = [None, None]
    t0 = time.time()
    for k in range(passes):
        img = np.array(mi.render(scene, spp=spp, seed=seed0 + k), dtype=np.float64)[..., :3]
        h = k % 2
        sums[h] = img if sums[h] is None else sums[h] + img
        el = time.time() - t0
        print(f"  {label}: pass {k + 1}/{passes} ({spp} spp) {el:.0f} s", flush=True)
    halves = [s / max(1, (passes + 1 - h) // 2) for h, s in enumerate(sums) if s is not None]
    total = sum(s for s in sums if s is not None) / passes
    return total, halves, time.time() - t0


def write_exr(mi, path, img, half):
    bmp = mi.Bitmap(np.ascontiguousarray(img.astype(np.float32)), pixel_format=mi.Bitmap.PixelFormat.RGB)
    if half:
        bmp = bmp.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float16, srgb_gamma=False)
    tmp = path + ".tmp.exr"
    bmp.write(tmp)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default="builtin:cornell", help="lumel scene spec (dumped with dump_scene)")
    ap.add_argument("--scene-json", help="use this dump_scene JSON instead of running cargo")
    ap.add_argument("--camera", type=int, default=0)
    ap.add_argument("--mode", choices=["gi", "gi-lights", "direct-points"], default="gi")
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--spp", type=int, default=512, help="samples per pixel per pass")
    ap.add_argument("--passes", type=int, default=16, help="independent passes (total spp = spp × passes)")
    ap.add_argument("--max-depth", type=int, default=64)
    ap.add_argument("--rr-depth", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--threads", type=int, default=0, help="render threads, at least 2 (0: all cores; 1 hung here)"
    )
    ap.add_argument("--float32", action="store_true", help="write f32 instead of half floats")
    ap.add_argument("--out", required=True, help="output .exr (linear radiance, cd/m²)")
    ap.add_argument("--verbose", "-v", action="store_true")
    args = ap.parse_args()
    args.width, args.height = (int(s) for s in args.size.lower().split("x"))
    if args.threads == 1:
        # Mitsuba 3.9.1 scalar_rgb with a one-thread Dr.Jit pool stalled in mi.render here.
        ap.error("--threads 1: use 2 or more (a one-thread pool stalls Mitsuba's scalar renderer)")

    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    if args.threads:
        import drjit as dr

        dr.set_thread_count(args.threads)

    with tempfile.TemporaryDirectory() as tmp:
        json_path = args.scene_json
        if not json_path:
            json_path = os.path.join(tmp, "scene.json")
            dump_scene(args.scene, json_path)
        with open(json_path) as f:
            dump = json.load(f)
        print(
            f"mitsuba {mi.__version__} scalar_rgb, {dump['scene']}: {len(dump['meshes'])} meshes, "
            f"{sum(len(m['indices']) // 3 for m in dump['meshes'])} triangles, mode {args.mode}, "
            f"{args.width}x{args.height}, {args.spp}×{args.passes} spp",
            flush=True,
        )
        t0, cpu0 = time.time(), time.process_time()
        if args.mode in ("gi", "gi-lights"):
            scene, flipped = build_scene(mi, dump, tmp, args, args.mode)
            img, halves, _ = render_passes(mi, scene, args.passes, args.spp, args.seed, args.mode)
        else:
            scene, flipped = build_scene(mi, dump, tmp, args, "points")
            img, halves, _ = render_passes(mi, scene, args.passes, args.spp, args.seed, "point lights")
            # The emitters seen directly: the same pixel samples' coverage, noise-free enough.
            scene_e, _ = build_scene(mi, dump, tmp, args, "emitters")
            img_e, halves_e, _ = render_passes(mi, scene_e, args.passes, args.spp, args.seed + 1000, "emitters")
            img = img + img_e
            halves = [a + b for a, b in zip(halves, halves_e)]
        seconds, cpu_seconds = time.time() - t0, time.process_time() - cpu0
    if flipped:
        print(f"  {flipped} triangles re-wound so their geometric normal is lumel's normal")

    write_exr(mi, args.out, img, half=not args.float32)
    back = np.array(mi.Bitmap(args.out), dtype=np.float64)[..., :3]
    k = reference_exposure(back)
    y = img @ np.array([0.2126, 0.7152, 0.0722])
    threads = args.threads or os.cpu_count()
    print(
        f"wrote {args.out} ({os.path.getsize(args.out)} bytes): {seconds:.0f} s wall, "
        f"{cpu_seconds:.0f} s CPU ({threads} threads)"
    )
    print(
        f"  mean luminance {y.mean():.3f} cd/m², median {np.median(y):.3f}, max {y.max():.1f}; "
        f"reference exposure {k:.6g}"
    )
    if len(halves) == 2:
        split = psnr8(srgb8(halves[0], k), srgb8(halves[1], k))
        print(
            f"  noise: even vs odd passes {split:.2f} dB (8-bit sRGB at exposure {k:.4g}); "
            f"the mean of all passes ≈ {split + 6.02:.2f} dB from converged"
        )
        rel = np.sqrt(np.mean((halves[0] - halves[1]) ** 2)) / 2.0 / max(float(img.mean()), 1e-30)
        print(f"  linear RMS noise of the mean ≈ {rel * 100:.3f}% of the mean radiance")


if __name__ == "__main__":
    main()
