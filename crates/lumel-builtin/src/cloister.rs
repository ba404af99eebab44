//! `builtin:cloister`: a small Romanesque cloister at the end of the afternoon.
//!
//! Plan (metres, y up, north = −z): a paved courtyard of about 12 × 12 m (x, z ∈ −6 … 6.3)
//! with an octagonal fountain in the middle; an L of two galleries, 3 m deep, on the north
//! (z −9 … −6) and west (x −9 … −6) sides. Each gallery fronts the courtyard with an arcade
//! of five round arches on a 0.4 m stylobate: four columns (base, shaft, necking, capital,
//! abacus) between a corner pier and an end pier, arch rings of dressed stone standing 5 cm
//! proud of the spandrel wall, a timber ceiling at 4.5 m under a lean-to tiled roof. The
//! other two sides are closed by a parapet 0.9 m high.
//!
//! Lighting (physically plausible relative values): a low sun 10° above the horizon from
//! the south-south-east, warm, 4 000 lux normal to the beam (evening haze; a clear sky at
//! that height gives several times more), so the arcade casts long arch-and-column shadows
//! into the north gallery; and four warm hanging lanterns of 400 cd (about 5 000 lm each if
//! they were bare isotropic lamps) in the galleries, which light the ceiling, walls and
//! floor where the sun does not reach (about 1/20 of the sunlit floor's irradiance).
//!
//! Materials (one draw batch each): sandstone ashlar (walls, spandrels, piers, stylobate,
//! parapet), limestone (columns, arches, fountain), flagstones, timber, roof tiles.
//!
//! Reflections (the paper's figure 20, [`super::reflectors`]): water in the fountain's basin
//! under an animated normal map, a glossy car in the south-west of the courtyard, a chrome
//! ball rolling round the fountain (a moving mesh, not baked) with a dynamic probe.
//!
//! Billboards (the paper's figure 15, [`super::billboards`]): a brazier in the north gallery
//! with flames and smoke, two trees in the courtyard as cards that cast baked shadows.
//!
//! Layers (the paper's multi-texture stages, [`super::weathering`]): ageing stains on the
//! sandstone and the limestone, rust bleeding from the capitals' iron ties (a height band),
//! ice patches on the limestone up to the fountain's rim, dirt in the flagstones' occluded
//! corners (inverted AO).

use super::procedural as tex;
use super::procedural::tile_metres;
use super::shapes::{arch_ring, spandrel, Faces, Frame, MeshBuilder};
use super::weathering as wx;
use glam::{Vec2, Vec3};
use lumel_scene::{Camera, LayerMask, Light, LightKind, MaskSource, Material, Mesh, Scene, Sky, Texture};
use lumel_scene::{TextureRef, UvTransform};
use std::f32::consts::{FRAC_PI_4, FRAC_PI_8};

/// Triangles of the whole scene (asserted by the tests).
pub const TRIANGLES: std::ops::RangeInclusive<usize> = 12_000..=15_000;

/// The grid atlas gives every triangle one cell of a power-of-two grid per material, so each
/// material is kept at ≤ 4096 triangles (a 64 × 64 grid, 1024² texels at 16 per cell).
pub const MAX_TRIANGLES_PER_MATERIAL: usize = 4096;

/// Largest lightmap cell edge on big faces (the grid atlas gives one cell per triangle).
const CELL: f32 = 0.5;
/// The floor carries the long column shadows: finer, up to the 4096-triangle budget.
const FLOOR_CELL: f32 = 0.35;
/// The roof is seen from far or not at all.
const ROOF_CELL: f32 = 1.25;
/// Faces nobody sees from inside the cloister get one cell per few metres.
const COARSE: f32 = 3.0;

const ARCADE: f32 = -6.0;
const BACK: f32 = -9.0;
const WALL: f32 = 0.6;
const FAR: f32 = 6.3;
const FAR_OUT: f32 = FAR + WALL;
const PITCH: f32 = 2.4;
const BAYS: usize = 5;
const STYLOBATE: f32 = 0.4;
const STYLOBATE_HALF: f32 = 0.32;
const PIER_HALF: f32 = 0.3;
const SPRING: f32 = 2.95;
const R_IN: f32 = 0.92;
const R_OUT: f32 = 1.2;
const RING_HALF: f32 = 0.25;
const SPANDREL_HALF: f32 = 0.2;
const CEILING: f32 = 4.5;
const EAVE: f32 = -5.4;
const ROOF_BACK: f32 = 5.7;
const ROOF_EAVE: f32 = 4.8;
const WALL_TOP: f32 = 6.0;
const PARAPET: f32 = 0.9;
const FOUNTAIN: Vec3 = Vec3::new(0.3, 0.0, 0.3);
const FOUNTAIN_INNER: f32 = 1.05;

/// Sun elevation above the horizon, degrees.
pub const SUN_ELEVATION: f32 = 10.0;
/// Sun azimuth from south toward east, degrees.
pub const SUN_AZIMUTH: f32 = 30.0;
/// Sun illuminance normal to the beam, lux.
pub const SUN_LUX: f32 = 4_000.0;
/// A clear late-afternoon sky, cd/m²: π·L ≈ 1 000 lux on open ground, a quarter of the sun.
pub const SKY_RADIANCE: Vec3 = Vec3::new(250.0, 310.0, 400.0);
/// Each gallery lantern's intensity, candela.
pub const LANTERN_CANDELA: f32 = 400.0;

const SANDSTONE: usize = 0;
const LIMESTONE: usize = 1;
const FLAGSTONES: usize = 2;
const TIMBER: usize = 3;
const ROOF_TILES: usize = 4;

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

/// World box of a frame-space box (frames are axis-aligned).
fn frame_box(f: &Frame, s: [f32; 2], y: [f32; 2], t: [f32; 2]) -> (Vec3, Vec3) {
    let (a, b) = (f.p(s[0], y[0], t[0]), f.p(s[1], y[1], t[1]));
    (a.min(b), a.max(b))
}

/// Frame-space face choice (−s, +s, −t, +t, plus top) to world [`Faces`].
fn frame_faces(f: &Frame, ns: bool, ps: bool, nt: bool, pt: bool, top: bool) -> Faces {
    let pick = |dir: Vec3, neg: bool, pos: bool| {
        let (n, p) = if dir.x != 0.0 { (Faces::NX, Faces::PX) } else { (Faces::NZ, Faces::PZ) };
        let mut out = Faces(0);
        if neg {
            out = out.with(n);
        }
        if pos {
            out = out.with(p);
        }
        out
    };
    let mut out = pick(f.along, ns, ps).with(pick(f.across, nt, pt));
    if top {
        out = out.with(Faces::PY);
    }
    out
}

struct Parts {
    walls: MeshBuilder,
    stylobate: MeshBuilder,
    piers: MeshBuilder,
    spandrels: MeshBuilder,
    arches: MeshBuilder,
    columns: MeshBuilder,
}

/// A column standing on the stylobate at `c`: plinth, round base (a drum standing in for the
/// torus), shaft, necking, block capital and abacus; round parts smooth, blocks flat.
fn column(b: &mut MeshBuilder, c: Vec3) {
    const SEG: u32 = 20;
    let at = |y: f32| v(c.x, y, c.z);
    let y0 = STYLOBATE;
    b.cuboid(at(y0) - v(0.22, 0.0, 0.22), at(y0 + 0.15) + v(0.22, 0.0, 0.22), Faces::NO_BOTTOM, COARSE);
    b.cylinder(at(y0 + 0.15), 0.2, 0.08, SEG, 1);
    b.annulus(at(y0 + 0.23), 0.14, 0.2, SEG, 0.0, true);
    b.cylinder(at(y0 + 0.23), 0.14, 2.44 - (y0 + 0.23), SEG, 3);
    b.annulus(at(2.44), 0.14, 0.165, SEG, 0.0, false);
    b.cylinder(at(2.44), 0.165, 0.06, SEG, 1);
    // Block capital: a square frustum flaring from the necking to the abacus.
    let (r0, r1) = (0.165 * 2f32.sqrt(), 0.26 * 2f32.sqrt());
    b.prism(at(2.5), r0, r1, 0.33, 4, FRAC_PI_4, false);
    b.disc(at(2.5), r0, 4, FRAC_PI_4, false);
    // Top too: the rings cover it but for 3 cm strips in front of and behind them.
    b.cuboid(at(2.83) - v(0.28, 0.0, 0.28), at(SPRING) + v(0.28, 0.0, 0.28), Faces::ALL, COARSE);
}

/// One arcade along `f`, from `s0` (its first pier or the other arcade's stylobate) to the end
/// pier at +6; `corner` adds the corner pier at −6.
fn arcade(p: &mut Parts, f: &Frame, s0: f32, corner: bool) {
    let (lo, hi) = frame_box(f, [s0, FAR], [0.0, STYLOBATE], [-STYLOBATE_HALF, STYLOBATE_HALF]);
    p.stylobate.cuboid(lo, hi, frame_faces(f, corner, false, true, true, true), CELL);
    let piers = [(-6.0, corner), (6.0, true)];
    for (s, present) in piers {
        if !present {
            continue;
        }
        let ph = PIER_HALF;
        let (lo, hi) = frame_box(f, [s - ph, s + ph], [STYLOBATE, CEILING], [-ph, ph]);
        // The end pier's far side abuts the gallery's end wall.
        let far_side = s < 0.0;
        p.piers.cuboid(lo, hi, frame_faces(f, true, far_side, true, true, false), CELL);
    }
    for k in 1..BAYS {
        column(&mut p.columns, f.p(-6.0 + PITCH * k as f32, 0.0, 0.0));
    }
    for k in 0..BAYS {
        let s = -6.0 + PITCH * (k as f32 + 0.5);
        arch_ring(&mut p.arches, f, s, SPRING, R_IN, R_OUT, RING_HALF, 16);
        // Inner edge 2 cm inside the ring so no chink opens between their polygons.
        spandrel(&mut p.spandrels, f, s, SPRING, PITCH / 2.0, CEILING, R_OUT - 0.02, SPANDREL_HALF, 16);
    }
}

/// Back walls, gallery end walls and the parapet on the open sides.
fn walls(b: &mut MeshBuilder) {
    let (x, y, z) = (Vec3::X, Vec3::Y, Vec3::Z);
    let (b_out, span_in, span_out) = (BACK - WALL, FAR - BACK, FAR_OUT - BACK);
    // North back wall (owns the outer corner) and west back wall.
    b.rect(v(BACK, 0.0, BACK), x * span_in, y * CEILING, z, CELL);
    b.rect(v(BACK, CEILING, BACK), x * span_out, y * (WALL_TOP - CEILING), z, COARSE);
    b.cuboid(
        v(b_out, 0.0, b_out),
        v(FAR_OUT, WALL_TOP, BACK),
        Faces::NX.with(Faces::PX).with(Faces::PY).with(Faces::NZ),
        COARSE,
    );
    b.rect(v(BACK, 0.0, BACK), z * span_in, y * CEILING, x, CELL);
    b.rect(v(BACK, CEILING, BACK), z * span_out, y * (WALL_TOP - CEILING), x, COARSE);
    b.cuboid(
        v(b_out, 0.0, BACK),
        v(BACK, WALL_TOP, FAR_OUT),
        Faces::NX.with(Faces::PY).with(Faces::PZ),
        COARSE,
    );
    // Gallery end walls: inner face fine, courtyard face above the parapet, outside coarse.
    b.rect(v(FAR, 0.0, BACK), z * (ARCADE - PIER_HALF - BACK), y * CEILING, -x, CELL);
    b.rect(v(FAR, PARAPET, ARCADE + PIER_HALF), x * WALL, y * (CEILING - PARAPET), z, CELL);
    b.rect(v(FAR_OUT, 0.0, BACK), z * (ARCADE + PIER_HALF - BACK), y * CEILING, x, COARSE);
    b.rect(v(BACK, 0.0, FAR), x * (ARCADE - PIER_HALF - BACK), y * CEILING, -z, CELL);
    b.rect(v(ARCADE + PIER_HALF, PARAPET, FAR), z * WALL, y * (CEILING - PARAPET), x, CELL);
    b.rect(v(BACK, 0.0, FAR_OUT), x * (ARCADE + PIER_HALF - BACK), y * CEILING, z, COARSE);
    // Parapets: east (owns the corner) and south.
    let a = ARCADE + PIER_HALF;
    b.rect(v(FAR, 0.0, a), z * (FAR - a), y * PARAPET, -x, CELL);
    b.cuboid(v(FAR, 0.0, a), v(FAR_OUT, PARAPET, FAR_OUT), Faces::PY.with(Faces::PX).with(Faces::PZ), CELL);
    b.rect(v(a, 0.0, FAR), x * (FAR - a), y * PARAPET, -z, CELL);
    b.cuboid(v(a, 0.0, FAR), v(FAR, PARAPET, FAR_OUT), Faces::PY.with(Faces::PZ), CELL);
}

/// Timber ceilings and the two lean-to roofs (north one over the corner bay).
fn roofs(ceiling: &mut MeshBuilder, roof: &mut MeshBuilder) {
    let (x, y, z) = (Vec3::X, Vec3::Y, Vec3::Z);
    let down = -y;
    ceiling.rect(v(BACK, CEILING, BACK), x * (FAR_OUT - BACK), z * (EAVE - BACK), down, CELL);
    ceiling.rect(v(BACK, CEILING, EAVE), x * (EAVE - BACK), z * (FAR_OUT - EAVE), down, CELL);
    let drop = ROOF_EAVE - ROOF_BACK;
    let depth = EAVE - BACK;
    // Tile rows run along the eaves, v down the slope.
    roof.rect_uv(
        v(BACK, ROOF_BACK, BACK),
        x * (FAR_OUT - BACK),
        v(0.0, drop, depth),
        y,
        ROOF_CELL,
        |p, _| Vec2::new(p.x, p.z),
    );
    roof.rect_uv(
        v(BACK, ROOF_BACK, EAVE),
        z * (FAR_OUT - EAVE),
        v(depth, drop, 0.0),
        y,
        ROOF_CELL,
        |p, _| Vec2::new(-p.z, p.x),
    );
    let fascia = ROOF_EAVE - CEILING;
    roof.rect(v(EAVE, CEILING, EAVE), x * (FAR_OUT - EAVE), y * fascia, z, ROOF_CELL);
    roof.rect(v(EAVE, CEILING, EAVE), z * (FAR_OUT - EAVE), y * fascia, x, ROOF_CELL);
    let (o, e) = (FAR_OUT, EAVE);
    roof.polygon(&[v(o, CEILING, BACK), v(o, CEILING, e), v(o, ROOF_EAVE, e), v(o, ROOF_BACK, BACK)], x);
    roof.polygon(&[v(BACK, CEILING, o), v(e, CEILING, o), v(e, ROOF_EAVE, o), v(BACK, ROOF_BACK, o)], z);
    // Where the west roof rises above the north one's eave.
    roof.polygon(&[v(BACK, ROOF_EAVE, e), v(e, ROOF_EAVE, e), v(BACK, ROOF_BACK, e)], -z);
}

fn fountain(b: &mut MeshBuilder) {
    let c = FOUNTAIN;
    let up = |h: f32| c + Vec3::Y * h;
    let (outer, inner, rim, floor) = (1.3, FOUNTAIN_INNER, 0.55, 0.35);
    b.prism(c, outer, outer, rim, 8, FRAC_PI_8, false);
    b.annulus(up(rim), inner, outer, 8, FRAC_PI_8, true);
    b.prism(up(floor), inner, inner, rim - floor, 8, FRAC_PI_8, true);
    b.disc(up(floor), inner, 8, FRAC_PI_8, true);
    b.cylinder(up(floor), 0.12, 0.9, 16, 2);
    b.prism(up(1.25), 0.18, 0.5, 0.2, 8, FRAC_PI_8, false);
    b.disc(up(1.25), 0.18, 8, FRAC_PI_8, false);
    b.disc(up(1.45), 0.5, 8, FRAC_PI_8, true);
}

fn material(name: &str, texture: usize, metres: f32) -> Material {
    Material {
        name: name.into(),
        base_color_texture: Some(TextureRef {
            texture,
            tex_coord: 0,
            transform: UvTransform { scale: Vec2::splat(1.0 / metres), ..Default::default() },
        }),
        ..Default::default()
    }
}

/// Adds the weathering layers and their textures (after the base textures, which keep their
/// indices).
fn layers(materials: &mut [Material], textures: &mut Vec<Texture>) {
    let first = textures.len();
    textures.extend([wx::ice(256), wx::stains(256), wx::rust(256)]);
    let (ice, stains, rust) = (first, first + 1, first + 2);
    // Rust runs down from the ties at the capitals' top (2.83 m) to the necking.
    let capitals = (2.5, 2.83, 0.25);
    let fountain_rim = LayerMask {
        source: MaskSource::HeightBand { axis: Vec3::Y, min: -1.0, max: 0.55, falloff: 0.15 },
        invert: false,
    };
    materials[SANDSTONE].layers = vec![wx::stains_layer(stains)];
    materials[LIMESTONE].layers = vec![
        wx::stains_layer(stains),
        wx::rust_layer(rust, capitals, 0.6),
        wx::stone_with_ice(ice, fountain_rim),
    ];
    materials[FLAGSTONES].layers = vec![wx::dirt_in_crevices(0.8)];
}

/// `builtin:cloister`: the cloister by day, as the module describes it.
pub fn scene() -> Scene {
    let mut parts = Parts {
        walls: MeshBuilder::default(),
        stylobate: MeshBuilder::default(),
        piers: MeshBuilder::default(),
        spandrels: MeshBuilder::default(),
        arches: MeshBuilder::default(),
        columns: MeshBuilder::default(),
    };
    let north = Frame { origin: v(0.0, 0.0, ARCADE), along: Vec3::X, across: Vec3::Z };
    let west = Frame { origin: v(ARCADE, 0.0, 0.0), along: Vec3::Z, across: Vec3::X };
    arcade(&mut parts, &north, -6.0 - STYLOBATE_HALF, true);
    arcade(&mut parts, &west, -6.0 + STYLOBATE_HALF, false);
    walls(&mut parts.walls);

    let mut floor = MeshBuilder::default();
    let span = FAR - BACK;
    floor.rect(v(BACK, 0.0, BACK), Vec3::X * span, Vec3::Z * span, Vec3::Y, FLOOR_CELL);
    let (mut ceiling, mut roof, mut well) =
        (MeshBuilder::default(), MeshBuilder::default(), MeshBuilder::default());
    roofs(&mut ceiling, &mut roof);
    fountain(&mut well);

    let meshes: Vec<Mesh> = vec![
        floor.finish("floor", FLAGSTONES),
        parts.walls.finish("wall", SANDSTONE),
        parts.stylobate.finish("stylobate", SANDSTONE),
        parts.piers.finish("pier", SANDSTONE),
        parts.spandrels.finish("spandrel", SANDSTONE),
        parts.arches.finish("arch", LIMESTONE),
        parts.columns.finish("column", LIMESTONE),
        well.finish("fountain", LIMESTONE),
        ceiling.finish("ceiling", TIMBER),
        roof.finish("roof", ROOF_TILES),
    ];

    let mut textures = vec![
        tex::sandstone_ashlar(512),
        tex::limestone(256),
        tex::flagstones(512),
        tex::timber(256),
        tex::roof_tiles(256),
    ];
    let mut materials = vec![
        material("sandstone", SANDSTONE, tile_metres::SANDSTONE),
        material("limestone", LIMESTONE, tile_metres::LIMESTONE),
        material("flagstones", FLAGSTONES, tile_metres::FLAGSTONES),
        material("timber", TIMBER, tile_metres::TIMBER),
        material("roof_tiles", ROOF_TILES, tile_metres::ROOF_TILES),
    ];

    layers(&mut materials, &mut textures);

    let (el, az) = (SUN_ELEVATION.to_radians(), SUN_AZIMUTH.to_radians());
    let sun = Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        color: Vec3::new(1.0, 0.80, 0.58),
        intensity: SUN_LUX,
        range: None,
        position: Vec3::ZERO,
        direction: v(-az.sin() * el.cos(), -el.sin(), -az.cos() * el.cos()).normalize(),
        radius: 0.0,
        ..Default::default()
    };
    let lantern = |name: &str, position: Vec3| Light {
        name: name.into(),
        kind: LightKind::Point,
        color: Vec3::new(1.0, 0.62, 0.32),
        intensity: LANTERN_CANDELA,
        range: None,
        position,
        direction: -Vec3::Y,
        radius: 0.0,
        ..Default::default()
    };
    let mid = (ARCADE + BACK) / 2.0;
    let lights = vec![
        sun,
        lantern("lantern_north_1", v(-2.4, 3.3, mid)),
        lantern("lantern_north_2", v(2.4, 3.3, mid)),
        lantern("lantern_west_1", v(mid, 3.3, -1.2)),
        lantern("lantern_west_2", v(mid, 3.3, 3.6)),
    ];

    let yfov = 55f32.to_radians();
    let mut cameras = vec![
        Camera::look_at("gallery", v(-6.9, 1.6, -8.3), v(6.3, 1.2, -6.2), yfov),
        Camera::look_at("courtyard", v(4.8, 1.7, 3.0), v(-6.3, 2.4, -6.3), yfov),
        Camera::look_at("fountain", v(4.4, 1.5, 4.6), v(-1.2, 0.55, 1.0), yfov),
        Camera::look_at("brazier", v(4.6, 1.7, -6.3), v(0.6, 1.6, -7.9), yfov),
    ];
    for c in &mut cameras {
        c.znear = 0.05;
        c.zfar = 100.0;
    }

    let mut scene = Scene {
        name: "cloister".into(),
        meshes,
        materials,
        textures,
        lights,
        cameras,
        sky: Some(Sky::Uniform(SKY_RADIANCE)),
        ..Default::default()
    };
    // The courtyard's walls for box projection: the arcades' and parapets' inner faces.
    let inner = ARCADE + STYLOBATE_HALF;
    let courtyard = (v(inner, 0.0, inner), v(FAR, 12.0, FAR));
    super::reflectors::add(&mut scene, FOUNTAIN, FOUNTAIN_INNER, courtyard);
    super::billboards::add(&mut scene);
    scene
}

/// Moonlight: a dim blue sky, cd/m² (π·L ≈ 0.1 lux on open ground).
pub const NIGHT_SKY: Vec3 = Vec3::new(0.02, 0.03, 0.05);
/// The lamps round the courtyard at night, candela each.
pub const NIGHT_LAMP_CANDELA: f32 = 150.0;

/// `builtin:cloister-night` (the paper's figure 19, a night exterior lit by many lamps): the
/// cloister without its sun under a moonlit sky, the four gallery lanterns and twelve lamps
/// round the courtyard, 2.6 m up along the arcades and parapets.
pub fn night() -> Scene {
    let mut s = scene();
    s.name = "cloister-night".into();
    s.lights.retain(|l| l.kind != LightKind::Directional);
    s.sky = Some(Sky::Uniform(NIGHT_SKY));
    let (a, f) = (ARCADE + 0.9, FAR - 0.5);
    let spots = [-4.0, 0.3, 4.6];
    let mut at: Vec<Vec3> = Vec::new();
    for &t in &spots {
        at.extend([v(t, 2.6, a), v(a, 2.6, t), v(t, 2.6, f), v(f, 2.6, t)]);
    }
    for (k, p) in at.into_iter().enumerate() {
        s.lights.push(Light {
            name: format!("courtyard_lamp_{k}"),
            kind: LightKind::Point,
            color: Vec3::new(1.0, 0.7, 0.42),
            intensity: NIGHT_LAMP_CANDELA,
            range: None,
            position: p,
            direction: -Vec3::Y,
            radius: 0.05,
            ..Default::default()
        });
    }
    s
}
