//! Chart atlases: triangles grouped into charts of bounded normal deviation, each flattened
//! with bounded stretch, rasterised at a texel density and packed by shape into pages.
//! A batch is (material, page); materials are duplicated for their extra pages.

pub(crate) mod flatten;
pub(crate) mod grow;
pub(crate) mod overlap;
pub mod pack;

use crate::layout::{Atlas, Ownership, Page};
use crate::AtlasError;
use glam::{Vec2, Vec3};
use lumel_scene::{LightmapFilter, LightmapRef, Mesh, Provenance, Scene};
use pack::{ChartRaster, PageBits};
use std::collections::HashMap;

/// Settings of a chart atlas ([`crate::AtlasSettings::Charts`]).
#[derive(Clone, Copy, Debug)]
pub struct ChartSettings {
    /// World units per texel; `None` takes it from `density` and the scene's area. A mesh's
    /// own [`Mesh::texel_size`] overrides it.
    pub texel_size: Option<f32>,
    /// The automatic texel size.
    pub density: crate::TexelDensity,
    /// Gutter between charts' covered texels (at least 2: each side needs a ring for taps).
    pub padding: u32,
    /// Largest page side in texels.
    pub max_page_size: u32,
    /// Most pages the layout may use; `None` for no limit.
    pub max_pages: Option<u32>,
    /// Half-angle of the cone a chart's normals must stay in.
    pub normal_deviation_deg: f32,
    /// Charts whose normals are all within this of their mean are projected on their plane.
    pub planar_deg: f32,
    /// Largest singular value (or inverse smallest) of a triangle's flattening.
    pub max_stretch: f32,
}

impl Default for ChartSettings {
    fn default() -> Self {
        Self {
            texel_size: None,
            density: crate::TexelDensity::default(),
            padding: 2,
            max_page_size: 2048,
            max_pages: None,
            normal_deviation_deg: 30.0,
            planar_deg: 5.0,
            max_stretch: 2.0,
        }
    }
}

/// One chart of a batch: triangles (indices into the material's merged triangles), its welded
/// vertices, their UVs in world units and its triangles in local vertex indices.
pub(crate) struct Chart {
    pub triangles: Vec<u32>,
    pub vertices: Vec<u32>,
    pub uv: Vec<Vec2>,
    pub local: Vec<[u32; 3]>,
}

/// The smallest texel size at which every triangle of the meshes without a texel size of
/// their own fits a page of `max_page_size` texels (its flattened extent is at most its
/// longest edge).
fn fitting_texel_size(scene: &Scene, max_page_size: u32) -> f32 {
    let longest = scene
        .meshes
        .iter()
        .filter(|m| m.texel_size.is_none())
        .flat_map(|m| m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|c| m.positions[t[c] as usize])))
        .map(|[a, b, c]| a.distance(b).max(b.distance(c)).max(c.distance(a)))
        .filter(|l| l.is_finite())
        .fold(0.0f32, f32::max);
    longest / (max_page_size as f32 - 4.0).max(1.0) * 1.001
}

/// The meshes of one material merged: vertex attributes and triangles.
struct Merged<'a> {
    members: Vec<&'a Mesh>,
    /// Per member, its index among the scene's meshes.
    inputs: Vec<usize>,
    /// Per merged triangle (member, original vertex indices).
    tris: Vec<(usize, [u32; 3])>,
    /// Per merged triangle, its index in its member.
    source: Vec<u32>,
    positions: Vec<[Vec3; 3]>,
    /// World units per texel of these meshes.
    texel_size: f32,
}

/// The most surface texels one layout may need (2²⁸ ≈ 3 GiB of f32 RGB).
pub const MAX_TEXELS: u64 = 1 << 28;

/// Lays out the scene as a chart atlas: one batch per (material, page), pages bilinear.
pub fn layout(scene: &Scene, settings: &ChartSettings) -> Result<Atlas, AtlasError> {
    let area: f32 = scene.meshes.iter().map(mesh_area).sum();
    let texel_size = settings.texel_size.unwrap_or_else(|| {
        // The automatic size follows the scene, and is never so fine that a triangle outgrows
        // a page (a 10 m sliver of a scene with little surface).
        settings.density.texel_size(area).max(fitting_texel_size(scene, settings.max_page_size))
    });
    let size_of = |m: &Mesh| m.texel_size.unwrap_or(texel_size);
    if let Some(bad) = std::iter::once(texel_size)
        .chain(scene.meshes.iter().map(size_of))
        .find(|t| !(t.is_finite() && *t > 0.0))
    {
        return Err(AtlasError::BadTexelSize(bad));
    }
    // Refuse before packing runs for hours or exhausts memory.
    let texels: f64 = scene.meshes.iter().map(|m| mesh_area(m) as f64 / (size_of(m) as f64).powi(2)).sum();
    if texels.ceil() as u64 > MAX_TEXELS {
        return Err(AtlasError::TooManyTexels { texels: texels.ceil() as u64, max: MAX_TEXELS, texel_size });
    }
    let padding = settings.padding.max(2);
    let mut out = Scene { meshes: Vec::new(), lightmaps: Vec::new(), ..scene.clone() };
    let mut pages = Vec::new();
    let mut charts_total = 0;
    let mut covered_total = 0;
    for mi in 0..scene.materials.len() {
        // One group of merged meshes per texel size of this material.
        let mut sizes: Vec<f32> = Vec::new();
        for m in scene.meshes.iter().filter(|m| m.material == mi) {
            if !sizes.contains(&size_of(m)) {
                sizes.push(size_of(m));
            }
        }
        let mut groups = Vec::new();
        let mut charts = Vec::new();
        let mut rasters: Vec<[ChartRaster; 2]> = Vec::new();
        for &size in &sizes {
            let members: Vec<(usize, &Mesh)> = (scene.meshes.iter().enumerate())
                .filter(|(_, m)| m.material == mi && size_of(m) == size)
                .collect();
            let merged = merge(members, size);
            if merged.tris.is_empty() {
                continue;
            }
            for c in chart_material(&merged, settings, size)? {
                rasters.push([false, true].map(|r| pack::rasterise(&c.uv, &c.local, size, r)));
                charts.push((groups.len(), c));
            }
            groups.push(merged);
        }
        charts_total += charts.len();
        let placed = place(&rasters, settings.max_page_size, padding)?;
        for (pi, on_page) in placed.into_iter().enumerate() {
            let material = if pi == 0 {
                mi
            } else {
                let mut m = scene.materials[mi].clone();
                m.name = format!("{} (page {})", m.name, pi + 1);
                out.materials.push(m);
                out.materials.len() - 1
            };
            out.materials[material].lightmap = Some(LightmapRef { page: pages.len(), intensity: 1.0 });
            let (mesh, page, covered) =
                build_batch(&groups, &charts, &rasters, &on_page, material, out.meshes.len());
            covered_total += covered;
            out.meshes.push(mesh);
            pages.push(page);
        }
    }
    if let Some(max) = settings.max_pages.filter(|&max| pages.len() > max as usize) {
        return Err(AtlasError::TooManyPages { pages: pages.len(), max });
    }
    let vertices_in = scene.meshes.iter().map(|m| m.positions.len()).sum();
    let vertices_out = out.meshes.iter().map(|m| m.positions.len()).sum();
    Ok(Atlas {
        scene: out,
        pages,
        vertices_in,
        vertices_out,
        charts: charts_total,
        covered_texels: covered_total,
        moving: Vec::new(),
        shadow_cards: 0,
        uv2: None,
    })
}

fn mesh_area(m: &Mesh) -> f32 {
    m.indices.chunks_exact(3).map(|t| tri_area(m, t)).sum()
}

fn tri_area(m: &Mesh, t: &[u32]) -> f32 {
    let [a, b, c] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
    0.5 * (b - a).cross(c - a).length()
}

fn merge(members: Vec<(usize, &Mesh)>, texel_size: f32) -> Merged<'_> {
    let mut tris = Vec::new();
    let mut source = Vec::new();
    let mut positions = Vec::new();
    for (k, (_, m)) in members.iter().enumerate() {
        for (j, t) in m.indices.chunks_exact(3).enumerate() {
            tris.push((k, [t[0], t[1], t[2]]));
            source.push(j as u32);
            positions.push([0, 1, 2].map(|i| m.positions[t[i] as usize]));
        }
    }
    let (inputs, members) = members.into_iter().unzip();
    Merged { members, inputs, tris, source, positions, texel_size }
}

/// Charts of one material, each flattened within the stretch bound and small enough for a page.
fn chart_material(m: &Merged, s: &ChartSettings, texel_size: f32) -> Result<Vec<Chart>, AtlasError> {
    let corners: Vec<Vec3> = m.positions.iter().flatten().copied().collect();
    let (weld, _) = grow::weld(&corners);
    let tris: Vec<[u32; 3]> = (0..m.tris.len()).map(|t| [0, 1, 2].map(|c| weld[3 * t + c])).collect();
    let mut welded_pos = HashMap::new();
    for (i, &w) in weld.iter().enumerate() {
        welded_pos.entry(w).or_insert(corners[i]);
    }
    let adj = grow::neighbours(&tris);
    let normals: Vec<Vec3> =
        m.positions.iter().map(|[a, b, c]| (*b - *a).cross(*c - *a).normalize_or_zero()).collect();
    let areas: Vec<f32> = m.positions.iter().map(|[a, b, c]| (*b - *a).cross(*c - *a).length()).collect();
    let planar_cos = s.planar_deg.to_radians().cos();
    let fits = (s.max_page_size as f32 - 4.0) * texel_size;
    let mut out = Vec::new();
    let mut todo = vec![((0..tris.len() as u32).collect::<Vec<_>>(), s.normal_deviation_deg)];
    while let Some((subset, deg)) = todo.pop() {
        for triangles in grow::grow(&subset, &adj, &normals, &areas, deg.to_radians().cos()) {
            let mut index = HashMap::new();
            let mut vertices = Vec::new();
            let local: Vec<[u32; 3]> = triangles
                .iter()
                .map(|&t| {
                    tris[t as usize].map(|w| {
                        *index.entry(w).or_insert_with(|| {
                            vertices.push(w);
                            vertices.len() as u32 - 1
                        })
                    })
                })
                .collect();
            let p: Vec<Vec3> = vertices.iter().map(|w| welded_pos[w]).collect();
            // Small cones are flattened as planes whatever the stretch: the recursion ends.
            let last = deg <= s.planar_deg || triangles.len() == 1;
            let uv = flatten::flatten(&p, &local, if last { -1.0 } else { planar_cos }, s.max_stretch)
                .map(|uv| align(uv, &local))
                // A fold is curvature the cone let through: regrow with a tighter cone; at the
                // last level the chart is cut until its pieces lie flat.
                .filter(|uv| last || !overlap::overlaps(uv, &local));
            match uv {
                Some(uv) => halves(Chart { triangles, vertices, uv, local }, fits, last, &mut out),
                None => todo.push((triangles, deg * 0.5)),
            }
        }
    }
    // Halving stops at one triangle: one larger than a page cannot be laid out at this size.
    if let Some(c) = out.iter().find(|c| extent(&c.uv).max_element() > fits) {
        let across = extent(&c.uv).max_element();
        let need = ((across / texel_size) as u32).saturating_add(4);
        let (member, _) = m.tris[c.triangles[0] as usize];
        let place = format!(
            "triangle {} of mesh \"{}\" ({} m across, at {texel_size} m a texel)",
            m.source[c.triangles[0] as usize],
            m.members[member].name,
            metres(across)
        );
        return Err(AtlasError::ChartTooLarge { need, max: s.max_page_size, place });
    }
    out.sort_by_key(|c| c.triangles[0]);
    Ok(out)
}

/// A length for a message: three decimals, or scientific notation past 100 km.
fn metres(x: f32) -> String {
    if x < 1e5 {
        format!("{x:.3}")
    } else {
        format!("{x:.2e}")
    }
}

/// Cuts a flattened chart in halves until the pieces fit a page and, with `check_overlap`,
/// until no two of their triangles overlap; the pieces keep the flattening. Too large: cut
/// across the longer side. Folded: cut along the surface, where the layers lying over each
/// other are far apart.
fn halves(chart: Chart, fits: f32, check_overlap: bool, out: &mut Vec<Chart>) {
    let mut todo = vec![chart];
    while let Some(c) = todo.pop() {
        let e = extent(&c.uv);
        let order = if c.triangles.len() == 1 {
            None
        } else if e.max_element() > fits {
            let axis = if e.x >= e.y { 0 } else { 1 };
            let centre = |t: &[u32; 3]| t.iter().map(|&v| c.uv[v as usize][axis]).sum::<f32>();
            let mut order: Vec<usize> = (0..c.local.len()).collect();
            order.sort_by(|&a, &b| centre(&c.local[a]).total_cmp(&centre(&c.local[b])));
            Some(order)
        } else if check_overlap && overlap::overlaps(&c.uv, &c.local) {
            let far = surface_order(&c, 0);
            Some(surface_order(&c, *far.last().unwrap_or(&0)))
        } else {
            None
        };
        match order {
            Some(order) => {
                let (lo, hi) = order.split_at(order.len() / 2);
                todo.extend([lo, hi].map(|part| subchart(&c, part)));
            }
            None => out.push(c),
        }
    }
}

/// The chart's triangles by distance along the chart from `seed` (Dijkstra over shared
/// edges, steps between centroids measured in the flattening), then those it does not reach.
fn surface_order(c: &Chart, seed: usize) -> Vec<usize> {
    use std::cmp::Reverse;
    let tris = &c.local;
    let centre: Vec<Vec2> =
        tris.iter().map(|t| t.iter().map(|&v| c.uv[v as usize]).sum::<Vec2>() / 3.0).collect();
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (t, v) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(t);
        }
    }
    let mut dist = vec![f32::INFINITY; tris.len()];
    let mut done = vec![false; tris.len()];
    let mut order = Vec::with_capacity(tris.len());
    for start in std::iter::once(seed).chain(0..tris.len()) {
        if done[start] {
            continue;
        }
        dist[start] = 0.0;
        // Non-negative f32s order as their bits.
        let mut heap = std::collections::BinaryHeap::from([Reverse((0u32, start))]);
        while let Some(Reverse((_, t))) = heap.pop() {
            if std::mem::replace(&mut done[t], true) {
                continue;
            }
            order.push(t);
            for e in 0..3 {
                let (a, b) = (tris[t][e], tris[t][(e + 1) % 3]);
                for &n in &by_edge[&(a.min(b), a.max(b))] {
                    let d = dist[t] + centre[t].distance(centre[n]);
                    if !done[n] && d < dist[n] {
                        dist[n] = d;
                        heap.push(Reverse((d.to_bits(), n)));
                    }
                }
            }
        }
    }
    order
}

/// The chart made of some of `c`'s triangles, vertices renumbered.
fn subchart(c: &Chart, part: &[usize]) -> Chart {
    let mut index = HashMap::new();
    let (mut vertices, mut uv) = (Vec::new(), Vec::new());
    let mut sorted = part.to_vec();
    sorted.sort_unstable();
    let local = sorted
        .iter()
        .map(|&t| {
            c.local[t].map(|v| {
                *index.entry(v).or_insert_with(|| {
                    vertices.push(c.vertices[v as usize]);
                    uv.push(c.uv[v as usize]);
                    vertices.len() as u32 - 1
                })
            })
        })
        .collect();
    Chart { triangles: sorted.iter().map(|&t| c.triangles[t]).collect(), vertices, uv, local }
}

fn extent(uv: &[Vec2]) -> Vec2 {
    let lo = uv.iter().fold(Vec2::splat(f32::INFINITY), |a, &b| a.min(b));
    let hi = uv.iter().fold(Vec2::splat(f32::NEG_INFINITY), |a, &b| a.max(b));
    hi - lo
}

/// Rotates the chart so its bounding box is the smallest among its longest edges' directions
/// (a wall's box is the wall).
fn align(uv: Vec<Vec2>, tris: &[[u32; 3]]) -> Vec<Vec2> {
    let mut edges: Vec<Vec2> = tris
        .iter()
        .flat_map(|t| [0, 1, 2].map(|e| uv[t[(e + 1) % 3] as usize] - uv[t[e] as usize]))
        .collect();
    edges.sort_by(|a, b| b.length_squared().total_cmp(&a.length_squared()));
    let area = |d: Vec2| {
        let e = extent(&uv.iter().map(|&v| d.rotate(v)).collect::<Vec<_>>());
        e.x * e.y
    };
    let best = edges
        .iter()
        .take(32)
        .filter_map(|e| e.try_normalize())
        .map(|d| Vec2::new(d.x, -d.y)) // rotating by −angle lays the edge along x
        .chain([Vec2::X])
        .min_by(|a, b| area(*a).total_cmp(&area(*b)))
        .unwrap_or(Vec2::X);
    uv.iter().map(|&v| best.rotate(v)).collect()
}

/// Per page, the charts on it: (chart, rotated, x, y).
type Placement = Vec<(usize, bool, u32, u32)>;

/// Packs on square pages no larger than needed: starts from the charts' padded area and
/// grows by 15% while they spill onto a second page (cropping alone leaves long strips).
fn place(rasters: &[[ChartRaster; 2]], max: u32, padding: u32) -> Result<Vec<Placement>, AtlasError> {
    let padded = |r: &ChartRaster| ((r.width + padding) * (r.height + padding)) as f64;
    let area: f64 = rasters.iter().map(|r| padded(&r[0])).sum();
    let largest = rasters.iter().map(|r| r[0].width.max(r[0].height)).max().unwrap_or(1);
    let mut side = ((area * 1.1).sqrt().ceil() as u32).max(largest).min(max);
    loop {
        let placed = place_on(rasters, side, padding)?;
        if placed.len() == 1 || side >= max {
            return Ok(placed);
        }
        side = ((side as f32 * 1.15).ceil() as u32).min(max);
    }
}

/// Places charts tallest first on the first page with room, 0° or 90° whichever sits higher.
fn place_on(rasters: &[[ChartRaster; 2]], max: u32, padding: u32) -> Result<Vec<Placement>, AtlasError> {
    let mut order: Vec<usize> = (0..rasters.len()).collect();
    let key = |r: &ChartRaster| (r.width.max(r.height), r.covered);
    order.sort_by(|&a, &b| key(&rasters[b][0]).cmp(&key(&rasters[a][0])).then(a.cmp(&b)));
    let mut pages: Vec<PageBits> = Vec::new();
    let mut placed: Vec<Placement> = Vec::new();
    for c in order {
        let mut done = false;
        for (pi, page) in pages.iter_mut().enumerate() {
            if page.failures > 32 {
                continue; // nearly full: stop scanning it
            }
            // 0° first; 90° only where it would sit higher.
            let key = |r: usize, (x, y): (u32, u32)| (y + rasters[c][r].height, x, y, r);
            let upright = page.fit(&rasters[c][0]).map(|p| key(0, p));
            let bound = upright.map_or(u32::MAX, |k| k.0);
            let turned = page.fit_above(&rasters[c][1], bound).map(|p| key(1, p));
            let best = upright.into_iter().chain(turned).min();
            match best {
                Some((_, x, y, r)) => {
                    page.place(&rasters[c][r], x, y, padding);
                    placed[pi].push((c, r == 1, x, y));
                    done = true;
                    break;
                }
                None => page.failures += 1,
            }
        }
        if !done {
            let mut page = PageBits::new(max);
            let r = (0..2).find(|&r| page.fit(&rasters[c][r]).is_some()).ok_or_else(|| {
                let need = rasters[c][0].width.max(rasters[c][0].height);
                AtlasError::ChartTooLarge { need, max, place: format!("chart {c}") }
            })?;
            page.place(&rasters[c][r], 0, 0, padding);
            pages.push(page);
            placed.push(vec![(c, r == 1, 0, 0)]);
        }
    }
    Ok(placed)
}

/// The batch mesh and page of one (material, page): a vertex per (chart, original vertex), so
/// vertices split only where charts meet.
fn build_batch(
    groups: &[Merged],
    charts: &[(usize, Chart)],
    rasters: &[[ChartRaster; 2]],
    on_page: &Placement,
    material: usize,
    batch: usize,
) -> (Mesh, Page, u64) {
    let width = on_page.iter().map(|&(c, r, x, _)| x + rasters[c][r as usize].width).max().unwrap_or(1);
    let height = on_page.iter().map(|&(c, r, _, y)| y + rasters[c][r as usize].height).max().unwrap_or(1);
    let size = Vec2::new(width as f32, height as f32);
    let mut mesh = Mesh {
        name: groups.iter().flat_map(|g| &g.members).map(|m| m.name.as_str()).collect::<Vec<_>>().join("+"),
        material,
        uv1: Some(Vec::new()),
        colors: groups.iter().flat_map(|g| &g.members).any(|m| m.colors.is_some()).then(Vec::new),
        tangents: groups.iter().flat_map(|g| &g.members).any(|m| m.tangents.is_some()).then(Vec::new),
        ..Default::default()
    };
    let mut uv1 = Vec::new();
    let mut provenance = Provenance::default();
    let mut footprints = Vec::new();
    let mut owner = vec![u32::MAX; (width * height) as usize];
    let mut chart_of = Vec::new();
    let mut target_texel_size = Vec::new();
    let mut covered = 0;
    let mut placements = on_page.clone();
    placements.sort_unstable();
    for (ci, &(c, rotated, px, py)) in placements.iter().enumerate() {
        let (g, chart) = &charts[c];
        let m = &groups[*g];
        let mut raster = rasters[c][rotated as usize].clone();
        pack::owners(&mut raster);
        let raster = &raster;
        covered += raster.covered;
        let offset = Vec2::new(px as f32, py as f32);
        let first = footprints.len() as u32;
        let mut vertex: HashMap<(usize, u32), u32> = HashMap::new();
        for (lt, &t) in chart.triangles.iter().enumerate() {
            let (k, orig) = m.tris[t as usize];
            let src = m.members[k];
            let part = provenance.part(&src.name, src.origin, m.inputs[k]);
            provenance.triangles.push([part, m.source[t as usize]]);
            let fp = raster.footprints[lt].map(|p| p + offset);
            for corner in 0..3 {
                let v = orig[corner];
                let id = *vertex.entry((k, v)).or_insert_with(|| {
                    mesh.positions.push(src.positions[v as usize]);
                    mesh.normals.push(src.normals[v as usize]);
                    mesh.uv0.push(src.uv0[v as usize]);
                    if let Some(c) = &mut mesh.colors {
                        c.push(src.color(v as usize));
                    }
                    if let Some(t) = &mut mesh.tangents {
                        t.push(src.tangent(v as usize));
                    }
                    uv1.push(fp[corner] / size);
                    mesh.positions.len() as u32 - 1
                });
                mesh.indices.push(id);
            }
            footprints.push(fp);
            chart_of.push(ci as u32);
            target_texel_size.push(m.texel_size);
        }
        for y in 0..raster.height {
            for x in 0..raster.width {
                let o = raster.owner[(y * raster.width + x) as usize];
                if o != u32::MAX {
                    owner[((py + y) * width + px + x) as usize] = first + o;
                }
            }
        }
    }
    mesh.uv1 = Some(uv1);
    mesh.provenance = Some(Box::new(provenance));
    let page = Page {
        width,
        height,
        batch,
        ownership: Ownership::Raster { owner, chart: chart_of },
        footprints,
        target_texel_size,
        filter: LightmapFilter::Bilinear,
    };
    (mesh, page, covered)
}
