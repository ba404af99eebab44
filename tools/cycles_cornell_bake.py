#!/usr/bin/env python3
"""lumel against Blender Cycles' bake on the Cornell box: wall time at equal RMSE.

Both tools bake the same lightmap of `builtin:cornell`: lumel's chart atlas (TEXCOORD_1 of the
.glb that `lumel bake` writes, at lumel's default texel density unless `--texel-size` is
given), the same pages (lumel gives every material its own page), the same light (the ceiling
quad, a one-sided diffuse emitter of 10 000 cd/m²), the same reflectances, the same number of
diffuse bounces (by default every bounce: lumel's default, and 64 in Cycles).

Cycles (PyPI `bpy`) imports that .glb; every material is replaced by a pure Lambertian
Diffuse BSDF of the glTF base colour (the importer's Principled BSDF would add a specular
layer), the emitter by an Emission of the glTF emissive × KHR_materials_emissive_strength
that is black on its back face (emission sampling: front only). Each page is a float image
of lumel's page size on the second UV map; `bpy.ops.object.bake(type='DIFFUSE',
pass_filter={'DIRECT', 'INDIRECT'})` (no COLOR) gives the lighting without the albedo, which
is E/π for an Emission strength of L (checked against an analytic square emitter: Cycles'
Emission strength is radiance, W/m²/sr, 1:1 with lumel's cd/m² in linear RGB). So the script
compares lumel's texel (irradiance E, lux) with π × Cycles' texel. Cycles: CPU, no adaptive
sampling, no clamping, max bounces = diffuse bounces = `--bounces`, glossy/transmission/
volume/transparent bounces 0, margin 0.

Texels compared: those Cycles writes (texel centre on a triangle: the image is pre-filled
with alpha −1 and margin is 0) on the pages of non-emissive materials, less the texels hidden
inside geometry (E = 0 in Cycles' converged bake: the floor under the blocks, which have no
bottoms; lumel's leak probes find them and fill them from their chart neighbours for
bilinear taps, so they would count as a large, meaningless difference). Figure of merit: the
relative RMSE of luminance (Rec.709 Y of linear E) over those texels,
sqrt(mean((Y − Y_ref)²)) / mean(Y_ref); every texel has the same area (one texel size).

Protocol (everything sequential, one process at a time, `--threads` threads each; all runs
first, the figures afterwards):

1. Cycles: two bakes (two seeds) at each of `--cycles-spp`. Cycles is an unbiased estimator
   at a fixed bounce count, so its RMSE against its own converged result is its noise,
   rms(a − b)/√2 for two independent bakes a, b. The mean of the last pair is Cycles'
   converged result (noise: that figure / √2).
2. lumel: its converged result is `lumel bake` at `--lumel-ref` (direct points : gather
   rays) without denoising; its own noise σ is estimated from a run at half the samples
   (E|half − ref|² = 3σ²). Each run of `--lumel-runs` (with and without denoising) is
   compared with it, σ taken out in quadrature (the denoiser's blur stays in: it is error).
3. The bias between the two: lumel's converged result against Cycles', both references'
   noise taken out in quadrature; and each lumel run against Cycles' converged result.
4. For each `--target` RMSE, the time each tool needs (log-log interpolation between the
   runs that bracket it, or extrapolation along the last two, marked) and their ratio, in
   wall and in CPU seconds (the CPU figure is steadier on a shared machine).

lumel's time is the wall time of the whole `lumel bake` process (scene, atlas, bake,
denoise, seams, writing the .glb and EXRs). Cycles' time is the wall time of the bake call
(which includes Cycles' scene sync and BVH build; the time of a 1-sample bake is printed as
that overhead); the glTF import and material set-up before it are printed separately.

Usage (from the repository root, after `cargo build --release -p lumel-cli`):

    python3 -m pip install bpy numpy
    python3 tools/cycles_cornell_bake.py --json cycles-cornell.json
"""

import argparse
import json
import math
import os
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LUMA = np.array([0.2126, 0.7152, 0.0722])


# --- lumel ---------------------------------------------------------------------------------


def lumel_bake(args, out_dir, direct, gather, denoise):
    """Runs `lumel bake`; returns (wall seconds, report dict, .glb path, CPU seconds)."""
    os.makedirs(out_dir, exist_ok=True)
    glb = os.path.join(out_dir, "cornell.glb")
    cmd = [
        args.lumel, "bake", args.scene, "-o", glb,
        "--threads", str(args.threads), "--bounces", str(args.bounces),
        "--samples", str(direct), "--indirect-samples", str(gather), "--json", "-q",
        # Exact f32 EXR pages, which Blender reads (the default BC6H KTX2 it does not).
        "--lightmap-encoding", "exr",
    ]
    if args.texel_size:
        cmd += ["--texel-size", str(args.texel_size)]
    if not denoise:
        cmd.append("--no-denoise")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, json.loads(p.stdout), glb, cpu


def read_glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, _version, _length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67:
        sys.exit(f"{path}: not a .glb")
    n, kind = struct.unpack_from("<II", data, 12)
    if kind != 0x4E4F534A:
        sys.exit(f"{path}: first chunk is not JSON")
    return json.loads(data[20 : 20 + n])


def materials_of(gltf):
    """[(name, base RGB, emitted radiance RGB, page EXR file name or None)] from lumel's .glb."""
    out = []
    for m in gltf["materials"]:
        base = m.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1, 1, 1, 1])[:3]
        strength = m.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
        emissive = [c * strength for c in m.get("emissiveFactor", [0, 0, 0])]
        page = m.get("extras", {}).get("lumel_lightmap_hdr")
        out.append((m["name"], base, emissive, page))
    return out


# --- Blender -------------------------------------------------------------------------------


def read_image(bpy, path):
    """A float image through Blender: (h, w, 4) float64, rows bottom-up as Blender stores them."""
    img = bpy.data.images.load(path, check_existing=False)
    img.colorspace_settings.name = "Non-Color"
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return px.reshape(h, w, 4).astype(np.float64)


def setup_blender(bpy, args, glb, mats, page_sizes):
    """Imports lumel's .glb, rebuilds its materials, makes one bake image per page."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=glb)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"
    cy = sc.cycles
    cy.device = "CPU"
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.max_bounces = args.bounces
    cy.diffuse_bounces = args.bounces
    cy.glossy_bounces = 0
    cy.transmission_bounces = 0
    cy.volume_bounces = 0
    cy.transparent_max_bounces = 0
    cy.caustics_reflective = False
    cy.caustics_refractive = False
    sc.render.threads_mode = "FIXED"
    sc.render.threads = args.threads
    sc.render.bake.margin = 0
    if sc.world is not None:
        sc.world = None

    images = {}
    for page, (w, h) in page_sizes.items():
        img = bpy.data.images.new(f"bake_{page}", w, h, float_buffer=True, alpha=True)
        img.colorspace_settings.name = "Non-Color"
        images[page] = img
    by_name = {name: (base, emissive, page) for name, base, emissive, page in mats}
    for mat in bpy.data.materials:
        if mat.name not in by_name:
            continue
        base, emissive, page = by_name[mat.name]
        nt = mat.node_tree
        nt.nodes.clear()
        out = nt.nodes.new("ShaderNodeOutputMaterial")
        if max(emissive) > 0.0:
            # One-sided: strength × (1 − backfacing); light sampling of the front side only.
            geo = nt.nodes.new("ShaderNodeNewGeometry")
            front = nt.nodes.new("ShaderNodeMath")
            front.operation = "SUBTRACT"
            front.inputs[0].default_value = 1.0
            nt.links.new(geo.outputs["Backfacing"], front.inputs[1])
            em = nt.nodes.new("ShaderNodeEmission")
            em.inputs["Color"].default_value = (*[c / max(emissive) for c in emissive], 1.0)
            scale = nt.nodes.new("ShaderNodeMath")
            scale.operation = "MULTIPLY"
            scale.inputs[1].default_value = max(emissive)
            nt.links.new(front.outputs[0], scale.inputs[0])
            nt.links.new(scale.outputs[0], em.inputs["Strength"])
            nt.links.new(em.outputs[0], out.inputs["Surface"])
            mat.cycles.emission_sampling = "FRONT"
        else:
            d = nt.nodes.new("ShaderNodeBsdfDiffuse")
            d.inputs["Color"].default_value = (*base, 1.0)
            d.inputs["Roughness"].default_value = 0.0
            nt.links.new(d.outputs[0], out.inputs["Surface"])
        if page is not None:
            tex = nt.nodes.new("ShaderNodeTexImage")
            tex.image = images[page]
            nt.nodes.active = tex

    bake_objects, flipped = [], 0
    for ob in sc.objects:
        if ob.type != "MESH":
            continue
        me = ob.data
        if len(me.uv_layers) < 2:
            sys.exit(f"{ob.name}: no second UV map (TEXCOORD_1)")
        me.uv_layers.active_index = 1
        me.uv_layers[1].active_render = True
        # The glTF normals against the winding (Cycles bakes the side the winding faces).
        for poly in me.polygons:
            n = sum((me.corner_normals[i].vector for i in poly.loop_indices), poly.normal * 0.0)
            flipped += int(n.dot(poly.normal) < 0.0)
        emitter = any(max(by_name.get(s.material.name, ([], [0], None))[1]) > 0 for s in ob.material_slots if s.material)
        if not emitter:
            bake_objects.append(ob)
    if flipped:
        sys.exit(f"{flipped} faces wound against their normal: Cycles would bake their back")
    for ob in sc.objects:
        ob.select_set(ob in bake_objects)
    bpy.context.view_layer.objects.active = bake_objects[0]
    return images, [ob.name for ob in bake_objects]


def cycles_bake(bpy, images, spp, seed):
    """One bake of every page: (wall seconds, {page: (h, w, 4) bottom-up, E = π × value}, CPU s)."""
    sc = bpy.context.scene
    sc.cycles.samples = spp
    sc.cycles.seed = seed
    for img in images.values():
        w, h = img.size
        fill = np.zeros((h * w, 4), dtype=np.float32)
        fill[:, 3] = -1.0  # the bake writes alpha 1 where it covers a texel
        img.pixels.foreach_set(fill.ravel())
    c0, t0 = time.process_time(), time.perf_counter()
    bpy.ops.object.bake(type="DIFFUSE", pass_filter={"DIRECT", "INDIRECT"}, margin=0, use_clear=False,
                        target="IMAGE_TEXTURES")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    pages = {}
    for page, img in images.items():
        w, h = img.size
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        a = px.reshape(h, w, 4).astype(np.float64)
        a[..., :3] *= math.pi
        pages[page] = a
    return wall, pages, cpu


# --- comparison ----------------------------------------------------------------------------


def stack(pages, keys):
    return np.concatenate([pages[k][..., :3].reshape(-1, 3) for k in keys])


def rel_rmse(a, b, mask):
    ya, yb = a[mask] @ LUMA, b[mask] @ LUMA
    return float(np.sqrt(np.mean((ya - yb) ** 2)) / np.mean(yb))


def time_at(points, target):
    """Wall time at RMSE `target`: log-log interpolation of (seconds, rmse) points, or, past the
    measured range, extrapolation along the last two points; (seconds, extrapolated) or None."""
    pts = sorted(points)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if (e0 - target) * (e1 - target) <= 0 and e0 != e1:
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0))), False
    if len(pts) >= 2 and target < pts[-1][1] < pts[-2][1]:
        (t0, e0), (t1, e1) = pts[-2], pts[-1]
        f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
        return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0))), True
    return None


def quad_sub(a, b):
    """sqrt(a² − b²), 0 when b ≥ a: an RMSE with a reference's own noise b taken out."""
    return math.sqrt(max(0.0, a * a - b * b))


def parse_pairs(s):
    return [tuple(int(v) for v in p.split(":")) for p in s.split(",") if p]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lumel", default=os.path.join(REPO, "target", "release", "lumel"), help="lumel binary")
    ap.add_argument("--scene", default="builtin:cornell")
    ap.add_argument("--texel-size", type=float, default=None,
                    help="lumel --texel-size (m); by default lumel's own, from its texel density")
    ap.add_argument("--bounces", type=int, default=64,
                    help="diffuse bounces after direct light, both tools (64: every bounce, lumel's default)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--lumel-runs", default="2:4,4:8,4:16,8:32,16:64",
                    help="lumel settings, --samples:--indirect-samples, comma-separated")
    ap.add_argument("--lumel-ref", default="32:128",
                    help="lumel's converged setting (no denoising); its noise is estimated from a run at half")
    ap.add_argument("--no-denoised-runs", action="store_true", help="skip lumel's runs with its denoiser")
    ap.add_argument("--cycles-spp", default="4,16,64,256",
                    help="Cycles samples per texel; each is baked twice (two seeds); the last pair's mean "
                    "is Cycles' converged result")
    ap.add_argument("--target", default="0.10,0.05,0.02", help="relative RMSE targets")
    ap.add_argument("--json", help="write all figures here")
    ap.add_argument("--keep", help="keep lumel's outputs in this folder")
    args = ap.parse_args()
    if not os.path.exists(args.lumel):
        sys.exit(f"{args.lumel}: build it first (cargo build --release -p lumel-cli) or pass --lumel")

    import bpy

    work = args.keep or tempfile.mkdtemp(prefix="lumel-cycles-")
    os.makedirs(work, exist_ok=True)
    load0 = os.getloadavg()
    print(f"bpy {bpy.app.version_string}, {args.scene}, texel {args.texel_size or 'lumel default'} m, {args.bounces} bounces, "
          f"{args.threads} threads; load average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}", flush=True)

    # lumel's layout and converged result, and a run at half its samples for its noise.
    rd, rg = parse_pairs(args.lumel_ref)[0]
    ref_s, rep, glb, ref_cpu = lumel_bake(args, os.path.join(work, "ref"), rd, rg, denoise=False)
    print(f"lumel converged ({rd}:{rg}, no denoise): {ref_s:.1f} s, {rep['rays']:,} rays", flush=True)
    mats = materials_of(read_glb_json(glb))
    pages_used = sorted({p for _, _, e, p in mats if p is not None})
    surface_pages = sorted({p for _, _, e, p in mats if p is not None and max(e) == 0.0})

    def lumel_pages(glb_k):
        """The pages of the bake that wrote `glb_k`, keyed by the reference's page names (each
        bake names its pages by their content, so material by material)."""
        theirs = materials_of(read_glb_json(glb_k))
        names = {m[3]: t[3] for m, t in zip(mats, theirs) if m[3] is not None}
        return {p: read_image(bpy, os.path.join(os.path.dirname(glb_k), names[p])) for p in pages_used}

    lumel_ref = lumel_pages(glb)
    half_s, _, glb_h, half_cpu = lumel_bake(args, os.path.join(work, "ref-half"), max(1, rd // 2), max(1, rg // 2), False)
    lumel_half = lumel_pages(glb_h)
    page_sizes = {p: (a.shape[1], a.shape[0]) for p, a in lumel_ref.items()}
    print("pages: " + ", ".join(f"{p} {w}×{h}" for p, (w, h) in page_sizes.items()), flush=True)

    t0 = time.perf_counter()
    images, objects = setup_blender(bpy, args, glb, mats, page_sizes)
    setup_s = time.perf_counter() - t0
    print(f"Cycles: glTF import + materials {setup_s:.2f} s; baking {len(objects)} objects", flush=True)
    over_s, first, over_cpu = cycles_bake(bpy, images, 1, 0)
    print(f"Cycles 1-sample bake (sync, BVH, image I/O overhead): {over_s:.2f} s", flush=True)

    # Every run first (timed, one at a time), the figures afterwards.
    L_ref = stack(lumel_ref, surface_pages)
    L_half = stack(lumel_half, surface_pages)
    cyc_runs = []
    for spp in [int(s) for s in args.cycles_spp.split(",") if s]:
        sa, a, ua = cycles_bake(bpy, images, spp, 1000 + spp)
        sb, b, ub = cycles_bake(bpy, images, spp, 2000 + spp)
        cyc_runs.append((spp, sa, sb, ua, ub, stack(a, surface_pages), stack(b, surface_pages)))
        print(f"  Cycles {spp:5d} spp: {sa:.2f} s, {sb:.2f} s", flush=True)
    lumel_runs = []
    for denoise in ([False] if args.no_denoised_runs else [False, True]):
        key = "lumel_denoised" if denoise else "lumel"
        for d, g in parse_pairs(args.lumel_runs):
            s, rep, glb_k, cpu = lumel_bake(args, os.path.join(work, f"{key}-{d}-{g}"), d, g, denoise)
            lumel_runs.append((key, d, g, s, cpu, rep, stack(lumel_pages(glb_k), surface_pages)))
            print(f"  lumel {'denoised ' if denoise else ''}{d}:{g}: {s:.2f} s", flush=True)
    load1 = os.getloadavg()

    # Cycles' converged result: the mean of the last (largest) pair.
    C_ref = (cyc_runs[-1][5] + cyc_runs[-1][6]) / 2.0
    cyc_ref_spp = 2 * cyc_runs[-1][0]
    # Texels compared: written by Cycles' bake (texel centre on a triangle), on non-emitter pages,
    # and reached by light: texels that no path of Cycles' converged bake reaches (E = 0: the
    # floor under the blocks, which have no bottoms) are hidden inside geometry; lumel's leak
    # probes find them too and fill them from their chart neighbours (for bilinear taps).
    covered = np.concatenate([(first[p][..., 3] > 0.5).ravel() for p in surface_pages])
    hidden = covered & ((C_ref @ LUMA) <= 0.0)
    mask = covered & ~hidden
    lumel_zero = int((mask & ((L_ref @ LUMA) <= 0.0)).sum())
    inner = []  # interior texels: all 8 neighbours compared too (chart borders left out)
    offset = 0
    for p in surface_pages:
        h, w = first[p].shape[:2]
        m = mask[offset : offset + h * w].reshape(h, w)
        offset += h * w
        e = np.zeros_like(m)
        e[1:-1, 1:-1] = m[1:-1, 1:-1] & m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:] \
            & m[:-2, :-2] & m[:-2, 2:] & m[2:, :-2] & m[2:, 2:]
        inner.append(e.ravel())
    inner = np.concatenate(inner) & mask
    # lumel's converged result's own noise, from the run at half its samples (independent
    # enough: its sample points are a per-texel hash of the sample index and count):
    # E|half − ref|² = 2σ² + σ² = 3σ².
    lumel_ref_noise = rel_rmse(L_half, L_ref, mask) / math.sqrt(3.0)
    lumel_ref_noise_in = rel_rmse(L_half, L_ref, inner) / math.sqrt(3.0)

    results = {"lumel": [], "lumel_denoised": [], "cycles": []}
    for spp, sa, sb, ua, ub, ca, cb in cyc_runs:
        # Two independent bakes: E|a − b|² = 2σ², so the noise of one is rms(a − b)/√2.
        r = {"spp": spp, "seconds": (sa + sb) / 2.0, "seconds_pair": [sa, sb], "cpu_seconds": (ua + ub) / 2.0,
             "rmse_own": rel_rmse(ca, cb, mask) / math.sqrt(2.0),
             "rmse_own_interior": rel_rmse(ca, cb, inner) / math.sqrt(2.0)}
        results["cycles"].append(r)
    cyc_ref_noise = results["cycles"][-1]["rmse_own"] / math.sqrt(2.0)
    cyc_ref_noise_in = results["cycles"][-1]["rmse_own_interior"] / math.sqrt(2.0)

    # Orientation check: lumel's page and Cycles' image line up as read (both bottom-up).
    flipped = np.concatenate([lumel_ref[p][::-1, :, :3].reshape(-1, 3) for p in surface_pages])
    aligned_e, flipped_e = rel_rmse(L_ref, C_ref, mask), rel_rmse(flipped, C_ref, mask)
    if aligned_e > flipped_e:
        sys.exit(f"page orientation: aligned {aligned_e:.3f} > flipped {flipped_e:.3f}")
    bias = quad_sub(aligned_e, math.hypot(lumel_ref_noise, cyc_ref_noise))
    bias_in = quad_sub(rel_rmse(L_ref, C_ref, inner), math.hypot(lumel_ref_noise_in, cyc_ref_noise_in))
    ya, yc = L_ref[mask] @ LUMA, C_ref[mask] @ LUMA
    hidden_e = rel_rmse(L_ref, C_ref, covered)
    print(f"texels compared: {int(mask.sum()):,} ({int(inner.sum()):,} interior; {int(hidden.sum()):,} hidden "
          f"texels left out, {lumel_zero} compared texels black in lumel); mean E: lumel {ya.mean():.2f} lx, "
          f"Cycles {yc.mean():.2f} lx (lumel / Cycles {ya.mean() / yc.mean():.4f})")
    print(f"noise of the converged results: lumel {rd}:{rg} {lumel_ref_noise * 100:.2f}%, "
          f"Cycles {cyc_ref_spp} spp {cyc_ref_noise * 100:.2f}%")
    print(f"lumel converged vs Cycles converged: {aligned_e * 100:.2f}% measured, bias ≈ {bias * 100:.2f}% "
          f"with both references' noise taken out ({bias_in * 100:.2f}% on interior texels; "
          f"{hidden_e * 100:.2f}% measured with the hidden texels)", flush=True)

    for key, d, g, s, cpu, rep, lp in lumel_runs:
        m_own, m_cyc = rel_rmse(lp, L_ref, mask), rel_rmse(lp, C_ref, mask)
        r = {"samples": d, "indirect_samples": g, "seconds": s, "cpu_seconds": cpu, "bake_seconds": rep["seconds"],
             "denoise_seconds": rep.get("denoise_seconds", 0.0), "rays": rep["rays"],
             "rmse_own_measured": m_own, "rmse_own": quad_sub(m_own, lumel_ref_noise),
             "rmse_vs_cycles_measured": m_cyc, "rmse_vs_cycles": quad_sub(m_cyc, cyc_ref_noise),
             "rmse_own_interior": quad_sub(rel_rmse(lp, L_ref, inner), lumel_ref_noise_in)}
        results[key].append(r)

    print("\nRelative RMSE of luminance against each tool's own converged result (that result's noise "
          "taken out in quadrature), and lumel's against Cycles' converged result:")
    print("\n| tool | setting | wall s | CPU s | RMSE vs own converged | interior texels | RMSE vs Cycles converged |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for r in results["cycles"]:
        print(f"| Cycles | {r['spp']} spp | {r['seconds']:.2f} | {r['cpu_seconds']:.2f} | {r['rmse_own'] * 100:.2f}% | "
              f"{r['rmse_own_interior'] * 100:.2f}% | (same) |")
    for key, label in (("lumel", "lumel, no denoise"), ("lumel_denoised", "lumel, denoised")):
        for r in results[key]:
            print(f"| {label} | {r['samples']}:{r['indirect_samples']} | {r['seconds']:.2f} | {r['cpu_seconds']:.2f} | "
                  f"{r['rmse_own'] * 100:.2f}% | {r['rmse_own_interior'] * 100:.2f}% | {r['rmse_vs_cycles'] * 100:.2f}% |")
    ratios = []

    def fmt(v, suffix=""):
        return "—" if v is None else f"{v[0]:.2f}{suffix}{' (extrap.)' if v[1] else ''}"

    for clock in ("seconds", "cpu_seconds"):
        print(f"\nAt equal RMSE ({'wall' if clock == 'seconds' else 'CPU'} seconds):\n")
        print("| target RMSE | Cycles s | lumel s, no denoise | Cycles / lumel | lumel s, denoised | Cycles / lumel |")
        print("| --- | --- | --- | --- | --- | --- |")
        pts = {k: [(r[clock], r["rmse_own"]) for r in v if r["rmse_own"] > 0] for k, v in results.items()}
        for tgt in [float(t) for t in args.target.split(",") if t]:
            tc, tl, td = (time_at(pts[k], tgt) for k in ("cycles", "lumel", "lumel_denoised"))
            rl = (tc[0] / tl[0], tc[1] or tl[1]) if tc and tl else None
            rdn = (tc[0] / td[0], tc[1] or td[1]) if tc and td else None
            ratios.append({"clock": clock, "target": tgt, "cycles_s": tc, "lumel_s": tl, "lumel_denoised_s": td,
                           "ratio": rl, "ratio_denoised": rdn})
            print(f"| {tgt * 100:.1f}% | {fmt(tc)} | {fmt(tl)} | {fmt(rl, '×')} | {fmt(td)} | {fmt(rdn, '×')} |")
    print(f"\nload average: {load0[0]:.2f} at the start, {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} at the end")
    if args.json:
        doc = {"bpy": bpy.app.version_string, "scene": args.scene, "texel_size": args.texel_size,
               "bounces": args.bounces, "threads": args.threads, "load_average_start": load0,
               "load_average_end": load1, "pages": page_sizes, "texels_compared": int(mask.sum()),
               "interior_texels": int(inner.sum()),
               "hidden_texels": int(hidden.sum()), "lumel_vs_cycles_with_hidden_measured": hidden_e, "lumel_ref": [rd, rg], "lumel_ref_seconds": ref_s,
               "lumel_ref_half_seconds": half_s, "lumel_ref_cpu_seconds": ref_cpu,
               "lumel_ref_half_cpu_seconds": half_cpu, "cycles_one_sample_cpu_seconds": over_cpu, "lumel_ref_noise": lumel_ref_noise,
               "cycles_ref_spp": cyc_ref_spp, "cycles_ref_noise": cyc_ref_noise,
               "cycles_setup_seconds": setup_s, "cycles_one_sample_seconds": over_s,
               "lumel_vs_cycles_converged_measured": aligned_e, "bias": bias, "bias_interior": bias_in,
               "mean_ratio_lumel_over_cycles": float(ya.mean() / yc.mean()),
               "results": results, "equal_rmse": ratios}
        with open(args.json, "w") as f:
            json.dump(doc, f, indent=1)
        print(f"wrote {args.json}")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
