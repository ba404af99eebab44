//! Authored lightmap UVs ([`crate::AtlasSettings::FromFile`]): the file's TEXCOORD_1, as Blender's Lightmap
//! Pack writes it, is checked and kept as it is (vertices are not split). Meshes of a material
//! share a page when their UVs do not overlap each other, else each mesh has its own page and
//! extra pages duplicate the material (a batch is (material, page)). A page keeps the size of
//! the lightmap the file already binds to the material (the resolution its padding was made
//! for) unless a texel size is given; otherwise its size follows the texel size and the ratio
//! of 3D area to UV area.

pub(crate) mod check;
pub(crate) mod raster;
pub mod report;

pub use report::{MeshCheck, Problem, ProblemKind, Uv2Report};

use crate::charts::MAX_TEXELS;
use crate::layout::{covered_texels, Atlas, Ownership, Page};
pub use crate::settings::{FromFileSettings, OnInvalid};
use crate::AtlasError;
use glam::{Vec2, Vec3};
use lumel_scene::{LightmapFilter, LightmapRef, Mesh, Provenance, Scene};
use std::collections::BTreeSet;
use std::iter::repeat;

/// Smallest page side.
pub const MIN_PAGE_SIZE: u32 = 4;

/// One page to build: meshes of one material, their footprints and texel owners.
struct PagePlan {
    material: usize,
    members: Vec<usize>,
    width: u32,
    height: u32,
    footprints: Vec<[Vec2; 3]>,
    chart: Vec<u32>,
    owner: Vec<u32>,
    /// The texel size the page was sized for; `None` when it keeps the file's lightmap size.
    target: Option<f32>,
}

/// Lays out the scene on its TEXCOORD_1 after checking it; [`Atlas::uv2`] holds the check.
/// UVs that fail it give [`AtlasError::InvalidUv2`], whatever `on_invalid` says.
pub(crate) fn layout(scene: &Scene, s: &FromFileSettings) -> Result<Atlas, AtlasError> {
    let area: f32 =
        scene.meshes.iter().flat_map(|m| m.indices.chunks_exact(3).map(|t| check::area3(m, t))).sum();
    let texel_size = s.texel_size.unwrap_or_else(|| s.density.texel_size(area));
    if !(texel_size.is_finite() && texel_size > 0.0) {
        return Err(AtlasError::BadTexelSize(texel_size));
    }
    let meshes = scene
        .meshes
        .iter()
        .map(|m| MeshCheck {
            mesh: m.name.clone(),
            vertices: m.positions.len(),
            triangles: m.indices.len() / 3,
            problems: check::basic(m),
            ..Default::default()
        })
        .collect();
    let mut report = Uv2Report { source: source_name(scene), meshes, pages: 0, fell_back: false };
    let keep_file_size = s.texel_size.is_none();
    let plans = plan(scene, s.max_page_size, texel_size, keep_file_size, &mut report)?;
    report.pages = plans.len();
    if report.errors() == 0 {
        return Ok(build(scene, plans, report));
    }
    drop(plans);
    // The caller falls back to a generated layout when `on_invalid` asks for one.
    Err(AtlasError::InvalidUv2(Box::new(report)))
}

/// The file the scene came from, for messages.
fn source_name(scene: &Scene) -> String {
    match &scene.source {
        Some(p) => p.display().to_string(),
        None => format!("scene '{}'", scene.name),
    }
}

fn uv1(m: &Mesh) -> &[Vec2] {
    m.uv1.as_deref().unwrap_or(&[])
}

/// Pages of every material whose meshes passed the basic checks; overlaps and tight padding
/// go into the report.
fn plan(
    scene: &Scene,
    max: u32,
    texel_size: f32,
    keep_file_size: bool,
    report: &mut Uv2Report,
) -> Result<Vec<PagePlan>, AtlasError> {
    let mut plans = Vec::new();
    let mut texels = 0u64;
    for mi in 0..scene.materials.len() {
        let members: Vec<usize> = (0..scene.meshes.len())
            .filter(|&i| scene.meshes[i].material == mi && !scene.meshes[i].indices.is_empty())
            .collect();
        let failed = |i: &usize| report.meshes[*i].problems.iter().any(|p| p.kind.is_error());
        if members.is_empty() || members.iter().any(failed) {
            continue;
        }
        let file = file_lightmap(scene, mi);
        let size = |group: &[usize]| match file {
            Some((w, h)) if keep_file_size => (w.clamp(MIN_PAGE_SIZE, max), h.clamp(MIN_PAGE_SIZE, max)),
            _ => page_size(scene, group, file.map_or(1.0, |(w, h)| w as f64 / h as f64), texel_size, max),
        };
        let joint = size(&members);
        let fp = footprints(scene, &members, joint);
        let pairs = raster::overlaps(joint.0, joint.1, &fp);
        let tris = triangles_of(scene, &members);
        let groups: Vec<(Vec<usize>, (u32, u32), Option<_>)> =
            if pairs.iter().any(|&(a, b)| tris[a as usize].0 != tris[b as usize].0) {
                members.iter().map(|&i| (vec![i], size(&[i]), None)).collect()
            } else {
                vec![(members, joint, Some((fp, pairs)))]
            };
        for (group, (width, height), done) in groups {
            texels += width as u64 * height as u64;
            if texels > MAX_TEXELS {
                return Err(AtlasError::TooManyTexels { texels, max: MAX_TEXELS, texel_size });
            }
            let (footprints, pairs) = done.unwrap_or_else(|| {
                let fp = footprints(scene, &group, (width, height));
                let pairs = raster::overlaps(width, height, &fp);
                (fp, pairs)
            });
            let mut plan = check_page(scene, mi, group, (width, height), footprints, &pairs, report);
            plan.target = (file.is_none() || !keep_file_size).then_some(texel_size);
            plans.push(plan);
        }
    }
    Ok(plans)
}

/// Islands, owners and the raster problems of one page.
fn check_page(
    scene: &Scene,
    material: usize,
    members: Vec<usize>,
    (width, height): (u32, u32),
    footprints: Vec<[Vec2; 3]>,
    pairs: &BTreeSet<(u32, u32)>,
    report: &mut Uv2Report,
) -> PagePlan {
    let tris = triangles_of(scene, &members);
    let (mut chart, mut first) = (Vec::with_capacity(tris.len()), 0);
    for &i in &members {
        let (island, count) = check::islands(&scene.meshes[i], uv1(&scene.meshes[i]));
        chart.extend(island.iter().map(|&c| first + c));
        first += count as u32;
        let m = &mut report.meshes[i];
        (m.islands, m.page, m.shared) = (count, Some((width, height)), members.len() > 1);
    }
    let mut add = |mesh: usize, kind, example: u32, partner: Option<u32>| {
        let problems = &mut report.meshes[mesh].problems;
        let p = match problems.iter().position(|p| p.kind == kind) {
            Some(k) => &mut problems[k],
            None => {
                problems.push(Problem { kind, count: 0, examples: Vec::new(), partners: Vec::new() });
                problems.last_mut().unwrap()
            }
        };
        p.count += 1;
        if p.examples.len() < report::EXAMPLES && (partner.is_some() || !p.examples.contains(&example)) {
            p.examples.push(example);
            p.partners.extend(partner);
        }
    };
    for &(a, b) in pairs {
        let ((ma, ta), (_, tb)) = (tris[a as usize], tris[b as usize]);
        add(ma, ProblemKind::Overlap, ta, Some(tb));
    }
    let owners = raster::owners(width, height, &footprints, &chart);
    for &(a, b) in &owners.contested {
        let ((ma, ta), (mb, tb)) = (tris[a as usize], tris[b as usize]);
        add(ma, ProblemKind::TightPadding, ta, None);
        if mb != ma {
            add(mb, ProblemKind::TightPadding, tb, None);
        }
    }
    PagePlan { material, members, width, height, footprints, chart, owner: owners.owner, target: None }
}

/// Per page triangle, (mesh index, triangle of that mesh).
fn triangles_of(scene: &Scene, members: &[usize]) -> Vec<(usize, u32)> {
    members.iter().flat_map(|&i| (0..scene.meshes[i].indices.len() as u32 / 3).map(move |t| (i, t))).collect()
}

/// The size of the lightmap the file already binds to the material, if any.
fn file_lightmap(scene: &Scene, material: usize) -> Option<(u32, u32)> {
    let lm = scene.materials[material].lightmap.and_then(|l| scene.lightmaps.get(l.page))?;
    (lm.width > 0 && lm.height > 0).then_some((lm.width, lm.height))
}

/// Texels so that one texel covers about `texel_size`² of surface: 3D area ÷ UV area ÷
/// texel_size², split by the aspect (width ÷ height), each side rounded up and clamped.
fn page_size(scene: &Scene, members: &[usize], aspect: f64, texel_size: f32, max: u32) -> (u32, u32) {
    let (mut world, mut uv) = (0.0f64, 0.0f64);
    for &i in members {
        let m = &scene.meshes[i];
        let q = uv1(m);
        for t in m.indices.chunks_exact(3) {
            world += check::area3(m, t) as f64;
            uv += check::uv_area(&[0, 1, 2].map(|c| q[t[c] as usize])) as f64;
        }
    }
    let texels = world / uv / (texel_size as f64).powi(2);
    let side = |s: f64| (s.ceil() as u32).clamp(MIN_PAGE_SIZE, max.max(MIN_PAGE_SIZE));
    (side((texels * aspect).sqrt()), side((texels / aspect).sqrt()))
}

/// Per triangle of the members, its UV corners in texels of a `size` page.
fn footprints(scene: &Scene, members: &[usize], (w, h): (u32, u32)) -> Vec<[Vec2; 3]> {
    let scale = Vec2::new(w as f32, h as f32);
    let mut out = Vec::new();
    for &i in members {
        let m = &scene.meshes[i];
        let q = uv1(m);
        out.extend(m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|c| q[t[c] as usize] * scale)));
    }
    out
}

/// The atlas: a batch mesh and a page per plan, materials duplicated for their extra pages.
fn build(scene: &Scene, plans: Vec<PagePlan>, report: Uv2Report) -> Atlas {
    let mut out = Scene { meshes: Vec::new(), lightmaps: Vec::new(), ..scene.clone() };
    for m in &mut out.materials {
        m.lightmap = None;
    }
    let mut pages_of = vec![0usize; scene.materials.len()];
    let (mut pages, mut charts, mut covered) = (Vec::new(), 0, 0);
    for plan in plans {
        let mi = plan.material;
        pages_of[mi] += 1;
        let material = if pages_of[mi] == 1 {
            mi
        } else {
            let mut m = scene.materials[mi].clone();
            m.name = format!("{} (page {})", m.name, pages_of[mi]);
            m.lightmap = None;
            out.materials.push(m);
            out.materials.len() - 1
        };
        out.materials[material].lightmap = Some(LightmapRef { page: pages.len(), intensity: 1.0 });
        charts += plan.chart.iter().max().map_or(0, |&c| c as usize + 1);
        covered += covered_texels(plan.width, plan.height, &plan.footprints);
        pages.push(Page {
            width: plan.width,
            height: plan.height,
            batch: out.meshes.len(),
            ownership: Ownership::Raster { owner: plan.owner, chart: plan.chart },
            target_texel_size: plan.target.map_or(Vec::new(), |t| vec![t; plan.footprints.len()]),
            footprints: plan.footprints,
            filter: LightmapFilter::Bilinear,
        });
        out.meshes.push(merge(scene, &plan.members, material));
    }
    let vertices = scene.meshes.iter().map(|m| m.positions.len()).sum();
    let vertices_out = out.meshes.iter().map(|m| m.positions.len()).sum();
    Atlas {
        scene: out,
        pages,
        vertices_in: vertices,
        vertices_out,
        charts,
        covered_texels: covered,
        moving: Vec::new(),
        shadow_cards: 0,
        uv2: Some(report),
    }
}

/// The meshes of one page as one batch mesh, vertices and UVs as in the file.
fn merge(scene: &Scene, members: &[usize], material: usize) -> Mesh {
    let names: Vec<&str> = members.iter().map(|&i| scene.meshes[i].name.as_str()).collect();
    let mut out = Mesh { name: names.join("+"), material, ..Default::default() };
    if members.iter().any(|&i| scene.meshes[i].colors.is_some()) {
        out.colors = Some(Vec::new());
    }
    if members.iter().any(|&i| scene.meshes[i].tangents.is_some()) {
        out.tangents = Some(Vec::new());
    }
    let mut uv = Vec::new();
    let mut provenance = Provenance::default();
    for &i in members {
        let m = &scene.meshes[i];
        let part = provenance.part(&m.name, m.origin, i);
        provenance.triangles.extend((0..m.indices.len() as u32 / 3).map(|j| [part, j]));
        let (base, n) = (out.positions.len() as u32, m.positions.len());
        out.positions.extend(&m.positions);
        out.normals.extend(m.normals.iter().copied().chain(repeat(Vec3::Z)).take(n));
        out.uv0.extend(m.uv0.iter().copied().chain(repeat(Vec2::ZERO)).take(n));
        if let Some(c) = &mut out.colors {
            c.extend((0..n).map(|v| m.color(v)));
        }
        if let Some(t) = &mut out.tangents {
            t.extend((0..n).map(|v| m.tangent(v)));
        }
        uv.extend_from_slice(uv1(m));
        out.indices.extend(m.indices.iter().map(|&v| v + base));
    }
    out.uv1 = Some(uv);
    out.provenance = Some(Box::new(provenance));
    out
}
