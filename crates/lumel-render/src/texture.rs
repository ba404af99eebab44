//! Texture upload: mipmapped base textures, Rgba16Float lightmap textures (pages go through
//! `passes/lightmap/pages.rs`), the samplers for both, and bind group layout entries.

use crate::color::{linear_to_srgb, srgb_to_linear};
use crate::context::Gpu;
use crate::error::{RenderError, Result};
use lumel_scene::{LightmapFilter, Texture};
use wgpu::util::DeviceExt;

/// Format a scene texture is uploaded as: sRGB bytes get hardware decoding.
pub(crate) fn base_format(srgb: bool) -> wgpu::TextureFormat {
    if srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    }
}

/// The full mip chain of an RGBA8 image, level 0 first, by a 2×2 box filter. sRGB images
/// are averaged in linear light (averaging encoded bytes darkens edges); alpha is linear.
pub(crate) fn mip_chain(width: u32, height: u32, rgba8: &[u8], srgb: bool) -> Vec<(u32, u32, Vec<u8>)> {
    let mut levels = vec![(width, height, rgba8.to_vec())];
    let decode = |b: u8, ch: usize| {
        let v = b as f32 / 255.0;
        if srgb && ch < 3 {
            srgb_to_linear(v)
        } else {
            v
        }
    };
    let encode = |v: f32, ch: usize| {
        let v = if srgb && ch < 3 { linear_to_srgb(v) } else { v.clamp(0.0, 1.0) };
        (v * 255.0).round() as u8
    };
    while let Some((w, h, src)) = levels.last().filter(|(w, h, _)| *w > 1 || *h > 1) {
        let (w, h) = (*w, *h);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut dst = vec![0u8; (nw * nh * 4) as usize];
        for y in 0..nh {
            for x in 0..nw {
                for ch in 0..4 {
                    let mut sum = 0.0;
                    // Odd sizes: the footprint clamps at the last row/column.
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (2 * x + dx).min(w - 1);
                        let sy = (2 * y + dy).min(h - 1);
                        sum += decode(src[((sy * w + sx) * 4) as usize + ch], ch);
                    }
                    dst[((y * nw + x) * 4) as usize + ch] = encode(sum * 0.25, ch);
                }
            }
        }
        levels.push((nw, nh, dst));
    }
    levels
}

/// Uploads a base texture with its whole mip chain.
pub(crate) fn upload_base_texture(gpu: &Gpu, tex: &Texture) -> Result<wgpu::Texture> {
    let expected = tex.width as usize * tex.height as usize * 4;
    if tex.width == 0 || tex.height == 0 || tex.rgba8.len() != expected {
        return Err(RenderError::InvalidScene(format!(
            "texture '{}' is {}×{} but holds {} bytes (expected {expected})",
            tex.name,
            tex.width,
            tex.height,
            tex.rgba8.len()
        )));
    }
    check_size(gpu, &format!("texture '{}'", tex.name), tex.width, tex.height)?;
    let levels = mip_chain(tex.width, tex.height, &tex.rgba8, tex.srgb);
    let data: Vec<u8> = levels.iter().flat_map(|(_, _, d)| d.iter().copied()).collect();
    let (size, mips) = (extent(tex.width, tex.height), levels.len() as u32);
    Ok(sampled_texture(gpu, &tex.name, size, mips, base_format(tex.srgb), &data))
}

/// A 1×1 RGBA8 texture, for materials without a base texture.
pub(crate) fn solid_texture(gpu: &Gpu, label: &str, rgba: [u8; 4]) -> wgpu::Texture {
    sampled_texture(gpu, label, extent(1, 1), 1, wgpu::TextureFormat::Rgba8UnormSrgb, &rgba)
}

/// A 2D texture for sampling, filled with `data`: `mips` levels in order, each layer-major
/// with rows top to bottom.
pub(crate) fn sampled_texture(
    gpu: &Gpu,
    label: &str,
    size: wgpu::Extent3d,
    mips: u32,
    format: wgpu::TextureFormat,
    data: &[u8],
) -> wgpu::Texture {
    gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: mips,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        data,
    )
}

/// Rgba16Float texture from linear RGB texels, rows top to bottom; alpha holds the AO channel
/// (1 without one), so it is filtered with the irradiance and costs no extra bind.
pub(crate) fn lightmap_texture(
    gpu: &Gpu,
    label: &str,
    w: u32,
    h: u32,
    texels: &[[f32; 3]],
    ao: Option<&[f32]>,
) -> wgpu::Texture {
    // Half floats top out at 65504; NaN would poison filtering, so it becomes 0.
    let to_half = |v: f32| half::f16::from_f32(if v.is_nan() { 0.0 } else { v.clamp(-65504.0, 65504.0) });
    let data: Vec<half::f16> = texels
        .iter()
        .enumerate()
        .flat_map(|(i, t)| {
            let a = ao.map_or(1.0, |a| a[i].clamp(0.0, 1.0));
            [to_half(t[0]), to_half(t[1]), to_half(t[2]), to_half(a)]
        })
        .collect();
    let format = wgpu::TextureFormat::Rgba16Float;
    sampled_texture(gpu, label, extent(w, h), 1, format, bytemuck::cast_slice(&data))
}

/// Samplers shared by all materials.
pub(crate) struct Samplers {
    /// Trilinear, repeat: base textures are tiled and minified.
    pub(crate) base: wgpu::Sampler,
    /// Point sampling, no mips, clamp: the paper's fix for lightmap bleeding across G.L cells.
    pub(crate) lightmap_nearest: wgpu::Sampler,
    /// Bilinear, no mips, clamp: for chart atlases with gutters.
    pub(crate) lightmap_bilinear: wgpu::Sampler,
}

impl Samplers {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let lightmap = |label, filter| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(label),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                address_mode_w: wgpu::AddressMode::ClampToEdge,
                mag_filter: filter,
                min_filter: filter,
                mipmap_filter: wgpu::MipmapFilterMode::Nearest,
                lod_max_clamp: 0.0,
                ..Default::default()
            })
        };
        Self {
            base: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("base"),
                address_mode_u: wgpu::AddressMode::Repeat,
                address_mode_v: wgpu::AddressMode::Repeat,
                address_mode_w: wgpu::AddressMode::Repeat,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..Default::default()
            }),
            lightmap_nearest: lightmap("lightmap nearest", wgpu::FilterMode::Nearest),
            lightmap_bilinear: lightmap("lightmap bilinear", wgpu::FilterMode::Linear),
        }
    }

    /// The lightmap sampler of `filter`.
    pub(crate) fn lightmap(&self, filter: LightmapFilter) -> &wgpu::Sampler {
        match filter {
            LightmapFilter::Nearest => &self.lightmap_nearest,
            LightmapFilter::Bilinear => &self.lightmap_bilinear,
        }
    }
}

/// A 2D `width` × `height` extent of one layer.
pub fn extent(width: u32, height: u32) -> wgpu::Extent3d {
    wgpu::Extent3d { width, height, depth_or_array_layers: 1 }
}

/// Refuses a `w` × `h` texture over the adapter's limit; `what` names it ("texture 'wood'").
pub(crate) fn check_size(gpu: &Gpu, what: &str, w: u32, h: u32) -> Result<()> {
    let max = gpu.device.limits().max_texture_dimension_2d;
    if w > max || h > max {
        return Err(RenderError::InvalidScene(format!(
            "{what} is {w}×{h}, over this adapter's limit of {max}"
        )));
    }
    Ok(())
}

/// A fragment-stage texture binding of a bind group layout.
pub(crate) fn texture_entry(
    binding: u32,
    view_dimension: wgpu::TextureViewDimension,
    sample_type: wgpu::TextureSampleType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture { sample_type, view_dimension, multisampled: false },
        count: None,
    }
}

/// A filterable 2D float texture binding (fragment stage).
pub(crate) fn texture_2d_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    let filterable = wgpu::TextureSampleType::Float { filterable: true };
    texture_entry(binding, wgpu::TextureViewDimension::D2, filterable)
}

/// A filtering sampler binding (fragment stage).
pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// A uniform buffer binding seen by both stages.
pub(crate) fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    buffer_entry(binding, wgpu::BufferBindingType::Uniform)
}

/// A read-only storage buffer binding seen by both stages.
pub(crate) fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    buffer_entry(binding, wgpu::BufferBindingType::Storage { read_only: true })
}

fn buffer_entry(binding: u32, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_reaches_one_texel_and_averages_in_linear() {
        // 2×2 black/white checker: the 1×1 level is linear 0.5 → sRGB ≈ 188, not 128.
        let px = [0u8, 0, 0, 255, 255, 255, 255, 255];
        let data: Vec<u8> = [px, [px[4], px[5], px[6], px[7], px[0], px[1], px[2], px[3]]].concat();
        let levels = mip_chain(2, 2, &data, true);
        assert_eq!(levels.len(), 2);
        assert_eq!((levels[1].0, levels[1].1), (1, 1));
        assert_eq!(levels[1].2[0], 188);
        assert_eq!(levels[1].2[3], 255);
        let odd = mip_chain(5, 3, &[7u8; 5 * 3 * 4], false);
        let dims: Vec<_> = odd.iter().map(|l| (l.0, l.1)).collect();
        assert_eq!(dims, [(5, 3), (2, 1), (1, 1)]);
    }
}
