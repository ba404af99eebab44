//! A probe grid as a Bevy irradiance volume: a KTX2 3D texture of ambient cubes
//! (bevy_pbr 0.19 `light_probe::irradiance_volume`), R16G16B16A16_SFLOAT, one level, no
//! supercompression.
//!
//! A grid of counts (Rx, Ry, Rz) is a texture of (Rx, 2Ry, 3Rz) texels; the side S of probe
//! (x, y, z) is texel (s, t, p) with s = x, t = y + (0 for +X, +Y, +Z; Ry for −X, −Y, −Z),
//! p = z + (0 for ±X, Rz for ±Y, 2Rz for ±Z). That is the layout `irradiance_volume.wgsl`
//! reads (a negative normal component samples the upper half in t); the formula in bevy_pbr's
//! module doc has the two halves the other way round, its picture agrees with the shader.
//! Side S holds the probe's irradiance E (lux) for the normal along S, alpha 1. An invalid
//! probe takes the mean of its valid 6-neighbours, else of the grid's nearest valid probes,
//! else 0, so the hardware's trilinear filter never reads a hole.

use super::CodecError;
use glam::{IVec3, UVec3, Vec3};
use lumel_scene::light_probes::{LightProbes, ProbeGrid};

/// The six sides in the order of [`bevy_voxels`]' `sides`: +X, −X, +Y, −Y, +Z, −Z.
pub const SIDES: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];

/// The texture's size for a grid of `counts`: (Rx, 2Ry, 3Rz).
pub fn dimensions(counts: UVec3) -> UVec3 {
    counts * UVec3::new(1, 2, 3)
}

/// The texel (s, t, p) of side `side` ([`SIDES`] order) of grid point `c` in a grid of `counts`.
pub fn texel(counts: UVec3, c: UVec3, side: usize) -> UVec3 {
    let t = c.y + if side % 2 == 1 { counts.y } else { 0 };
    UVec3::new(c.x, t, c.z + (side as u32 / 2) * counts.z)
}

/// The irradiance (lux) each grid point of `grid` shows Bevy on each side ([`SIDES`]), grid
/// points in the grid's order (x fastest), holes of invalid probes filled as the module doc says.
pub fn side_irradiance(lp: &LightProbes, grid: &ProbeGrid) -> Vec<[Vec3; 6]> {
    let n = grid.len();
    let valid: Vec<bool> = (0..n).map(|j| lp.probes.get(grid.first + j).is_some_and(|p| p.valid)).collect();
    let own = |j: usize| SIDES.map(|d| lp.irradiance(grid.first + j, d));
    let counts = grid.counts.as_ivec3();
    let at = |c: IVec3| (c.x + counts.x * (c.y + counts.y * c.z)) as usize;
    let coord = |j: usize| {
        let j = j as i32;
        IVec3::new(j % counts.x, (j / counts.x) % counts.y, j / (counts.x * counts.y))
    };
    let mean = |js: &[usize]| -> [Vec3; 6] {
        let mut sum = [Vec3::ZERO; 6];
        for &j in js {
            for (s, e) in sum.iter_mut().zip(own(j)) {
                *s += e;
            }
        }
        sum.map(|s| if js.is_empty() { Vec3::ZERO } else { s / js.len() as f32 })
    };
    (0..n)
        .map(|j| {
            if valid[j] {
                return own(j);
            }
            let c = coord(j);
            let neighbours: Vec<usize> =
                [IVec3::X, IVec3::NEG_X, IVec3::Y, IVec3::NEG_Y, IVec3::Z, IVec3::NEG_Z]
                    .into_iter()
                    .map(|d| c + d)
                    .filter(|q| q.cmpge(IVec3::ZERO).all() && q.cmplt(counts).all())
                    .map(at)
                    .filter(|&k| valid[k])
                    .collect();
            if !neighbours.is_empty() {
                return mean(&neighbours);
            }
            let d2 = |k: usize| (coord(k) - c).length_squared();
            let nearest = (0..n).filter(|&k| valid[k]).map(d2).min();
            let nearest: Vec<usize> = (0..n).filter(|&k| valid[k] && Some(d2(k)) == nearest).collect();
            mean(&nearest)
        })
        .collect()
}

/// The voxels of grid `grid` as Bevy reads them: (dimensions, RGBA texels with s fastest, then
/// t, then p), alpha 1. The grid's counts' product must fit a `u32` (checked sets hold at most
/// [`crate::gltf::light_probes::MAX_GRID_PROBES`]).
pub fn bevy_voxels(lp: &LightProbes, grid: &ProbeGrid) -> (UVec3, Vec<[f32; 4]>) {
    let dims = dimensions(grid.counts);
    let mut texels = vec![[0.0, 0.0, 0.0, 1.0]; (dims.x * dims.y * dims.z) as usize];
    for (j, sides) in side_irradiance(lp, grid).into_iter().enumerate() {
        let j = j as u32;
        let c = UVec3::new(
            j % grid.counts.x,
            (j / grid.counts.x) % grid.counts.y,
            j / (grid.counts.x * grid.counts.y),
        );
        for (side, e) in sides.into_iter().enumerate() {
            let t = texel(grid.counts, c, side);
            texels[(t.x + dims.x * (t.y + dims.y * t.z)) as usize] = e.extend(1.0).to_array();
        }
    }
    (dims, texels)
}

/// Grid `grid` of `lp` as a Bevy irradiance volume KTX2 file (see the module doc).
pub fn encode_ktx2(lp: &LightProbes, grid: &ProbeGrid) -> Result<Vec<u8>, CodecError> {
    let c = grid.counts;
    let total = c.x as u64 * c.y as u64 * c.z as u64;
    if total == 0 || total > crate::gltf::light_probes::MAX_GRID_PROBES {
        return Err(CodecError(format!("grid \"{}\" has counts {c}: no probe, or too many", grid.name)));
    }
    let (dims, texels) = bevy_voxels(lp, grid);
    let format = ktx2::Format::R16G16B16A16_SFLOAT;
    let (dfd, type_size) = ktx2::dfd::Basic::from_format(format)
        .map_err(|e| CodecError(format!("cannot describe {format:?} in a KTX2 DFD: {e:?}")))?;
    let dfd = ktx2::dfd::Block::Basic(dfd).to_vec();
    let data: Vec<u8> = texels.iter().flatten().flat_map(|&c| half::f16::from_f32(c).to_le_bytes()).collect();

    const LEVEL_INDEX: usize = ktx2::Header::LENGTH;
    let dfd_offset = LEVEL_INDEX + ktx2::LevelIndex::LENGTH;
    let dfd_length = 4 + dfd.len();
    let kvd_offset = dfd_offset + dfd_length;
    let kvd = key_value(b"KTXwriter", concat!("lumel-io ", env!("CARGO_PKG_VERSION")).as_bytes());
    // Level data is aligned to lcm(texel block size 8, 4).
    let data_offset = (kvd_offset + kvd.len()).next_multiple_of(8);
    let too_big = |_| CodecError(format!("grid \"{}\": the KTX2 file is too large", grid.name));
    let header = ktx2::Header {
        format: Some(format),
        type_size,
        pixel_width: dims.x,
        pixel_height: dims.y,
        pixel_depth: dims.z,
        layer_count: 0,
        face_count: 1,
        level_count: 1,
        supercompression_scheme: None,
        index: ktx2::Index {
            dfd_byte_offset: u32::try_from(dfd_offset).map_err(too_big)?,
            dfd_byte_length: u32::try_from(dfd_length).map_err(too_big)?,
            kvd_byte_offset: u32::try_from(kvd_offset).map_err(too_big)?,
            kvd_byte_length: u32::try_from(kvd.len()).map_err(too_big)?,
            sgd_byte_offset: 0,
            sgd_byte_length: 0,
        },
    };
    let level = ktx2::LevelIndex {
        byte_offset: data_offset as u64,
        byte_length: data.len() as u64,
        uncompressed_byte_length: data.len() as u64,
    };
    let mut out = Vec::with_capacity(data_offset + data.len());
    out.extend_from_slice(&header.as_bytes());
    out.extend_from_slice(&level.as_bytes());
    out.extend_from_slice(&(dfd_length as u32).to_le_bytes());
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    out.resize(data_offset, 0);
    out.extend_from_slice(&data);
    Ok(out)
}

/// One KTX2 key/value entry: its length, `key` NUL `value` NUL, padded to 4 bytes.
fn key_value(key: &[u8], value: &[u8]) -> Vec<u8> {
    let len = key.len() + value.len() + 2;
    let mut out = (len as u32).to_le_bytes().to_vec();
    out.extend_from_slice(key);
    out.push(0);
    out.extend_from_slice(value);
    out.push(0);
    out.resize(out.len().next_multiple_of(4), 0);
    out
}
