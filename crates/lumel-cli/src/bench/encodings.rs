//! `lumel bench encodings`: every lightmap encoding of a baked scene's pages, its bytes on disk
//! and on the GPU, its mPSNR and peak PSNR against the f16 pages the renderer holds
//! (`lumel_io::codec::psnr`), and the PSNR of the scene's camera views rendered from it against
//! the views rendered from the f16 pages (8-bit, auto exposure, as `lumel render`). Each encoding
//! is decoded the way the importer decodes it; BC6H and RGBM pages go to the GPU as stored.

use crate::commands;
use crate::steps;
use anyhow::{anyhow, Result};
use lumel_io::codec::psnr::{hdr_psnr, to_f16, Psnr};
use lumel_io::{codec::bc6h, codec::hdr, codec::rgbm};
use lumel_scene::{EncodedPage, Lightmap, LightmapFilter, Scene};
use std::time::Instant;

/// One encoding's figures over all pages.
#[derive(serde::Serialize)]
pub struct Row {
    pub encoding: &'static str,
    /// Bytes of the encoded pages (files beside the .glb, or PNGs inside it).
    pub bytes: u64,
    /// Bytes a texel the renderer's texture holds.
    pub gpu_bytes_per_texel: f64,
    pub psnr: Psnr,
    /// PSNR in dB of the 8-bit renders of every camera against those of the f16 pages.
    pub view_psnr: Option<f64>,
    /// Encode and decode wall time, all pages.
    pub seconds: f64,
}

/// Encoded bytes, decoded texels, and the page as the GPU gets it when it is not the texels.
type Decoded = (u64, Vec<[f32; 3]>, Option<EncodedPage>);
type Codec = fn(&Lightmap) -> Result<Decoded>;

const CODECS: [(&str, f64, Codec); 7] = [
    ("f32 EXR (exr)", 8.0, |lm| exr(lm, false)),
    ("f16 EXR (exr-half)", 8.0, |lm| exr(lm, true)),
    ("sRGB PNG + intensity (png)", 8.0, png),
    ("RGBM PNG (rgbm)", 4.0, rgbm_codec),
    ("RGBD PNG (measured only)", 4.0, rgbd_codec),
    ("BC6H KTX2", 1.0, |lm| ktx2(lm, false)),
    ("BC6H KTX2 + Zstd (ktx2)", 1.0, |lm| ktx2(lm, true)),
];

fn exr(lm: &Lightmap, half: bool) -> Result<Decoded> {
    let bytes = hdr::encode_exr(lm, half).map_err(|e| anyhow!(e))?;
    Ok((bytes.len() as u64, hdr::decode_exr(&bytes).map_err(|e| anyhow!(e))?.texels, None))
}

fn png(lm: &Lightmap) -> Result<Decoded> {
    let (png, intensity) = hdr::encode_lightmap_png(lm);
    let img = image::load_from_memory(&png)?.to_rgba8();
    let back =
        hdr::decode_lightmap_rgba8(lm.width, lm.height, img.as_raw(), intensity, LightmapFilter::Nearest);
    Ok((png.len() as u64, back.texels, None))
}

fn rgbm_codec(lm: &Lightmap) -> Result<Decoded> {
    let (rgba, range) = rgbm::encode_rgbm(lm);
    let (n, rgba) = png_trip(lm, &rgba)?;
    Ok((n, rgbm::decode_rgbm(&rgba, range), Some(EncodedPage::Rgbm { rgba8: rgba, range })))
}

fn rgbd_codec(lm: &Lightmap) -> Result<Decoded> {
    let (rgba, range) = rgbm::encode_rgbd(lm);
    let (n, rgba) = png_trip(lm, &rgba)?;
    Ok((n, rgbm::decode_rgbd(&rgba, range), None))
}

/// The PNG's size and its decoded bytes.
fn png_trip(lm: &Lightmap, rgba: &[u8]) -> Result<(u64, Vec<u8>)> {
    let png = rgbm::rgbm_png(lm.width, lm.height, rgba).ok_or_else(|| anyhow!("cannot encode PNG"))?;
    Ok((png.len() as u64, image::load_from_memory(&png)?.to_rgba8().into_raw()))
}

fn ktx2(lm: &Lightmap, zstd: bool) -> Result<Decoded> {
    let bytes = bc6h::encode_ktx2(lm, zstd).map_err(|e| anyhow!(e))?;
    let page = bc6h::decode_ktx2(&bytes).map_err(|e| anyhow!(e))?;
    Ok((bytes.len() as u64, page.texels, page.encoded))
}

/// The figures of every encoding over the scene's pages; the views rendered at `view` size
/// (none: no renders).
pub fn measure(scene: &Scene, view: Option<(u32, u32)>) -> Result<Vec<Row>> {
    let pages = &scene.lightmaps;
    let source: Vec<Vec<[f32; 3]>> =
        pages.iter().map(|p| p.texels.iter().map(|&t| to_f16(t)).collect()).collect();
    let mut views = match view {
        Some(size) => Some(Views::new(scene, size)?),
        None => None,
    };
    let mut rows = Vec::new();
    for (name, gpu, codec) in CODECS {
        let t = Instant::now();
        let mut bytes = 0;
        let mut decoded = Vec::new();
        let mut gpu_pages = Vec::new();
        for lm in pages {
            let (n, texels, encoded) = codec(lm)?;
            bytes += n;
            // As the renderer holds it: half floats.
            decoded.push(texels.iter().map(|&t| to_f16(t)).collect::<Vec<_>>());
            gpu_pages.push(Lightmap { texels, encoded, ..lm.clone() });
        }
        let seconds = t.elapsed().as_secs_f64();
        let pairs: Vec<lumel_io::codec::psnr::PagePair> =
            source.iter().zip(&decoded).map(|(s, d)| (s.as_slice(), d.as_slice())).collect();
        let view_psnr = match &mut views {
            Some(v) => Some(v.psnr(&Scene { lightmaps: gpu_pages, ..scene.clone() })?),
            None => None,
        };
        rows.push(Row {
            encoding: name,
            bytes,
            gpu_bytes_per_texel: gpu,
            psnr: hdr_psnr(&pairs),
            view_psnr,
            seconds,
        });
    }
    Ok(rows)
}

/// The scene's camera views from its f16 pages, to compare others with.
struct Views {
    renderer: lumel_render::Renderer,
    cameras: Vec<lumel_scene::Camera>,
    opts: lumel_render::RenderOptions,
    size: (u32, u32),
    reference: Vec<image::RgbaImage>,
}

impl Views {
    fn new(scene: &Scene, size: (u32, u32)) -> Result<Self> {
        let mut cameras = scene.cameras.clone();
        if cameras.is_empty() {
            cameras.push(scene.default_camera());
        }
        let opts = commands::render_options(scene, None, false, 0.0)?;
        let f16: Vec<Lightmap> = scene
            .lightmaps
            .iter()
            .map(|p| Lightmap {
                texels: p.texels.iter().map(|&t| to_f16(t)).collect(),
                encoded: None,
                ..p.clone()
            })
            .collect();
        let reference_scene = Scene { lightmaps: f16, ..scene.clone() };
        let mut renderer = lumel_render::Renderer::new(&reference_scene)?;
        let mut reference = Vec::new();
        for c in &cameras {
            reference.push(renderer.render_image(c, size.0, size.1, &opts)?.0);
        }
        Ok(Self { renderer, cameras, opts, size, reference })
    }

    fn psnr(&mut self, scene: &Scene) -> Result<f64> {
        self.renderer.set_scene(scene)?;
        let mut mse = 0.0;
        for (c, reference) in self.cameras.iter().zip(&self.reference) {
            let (img, _) = self.renderer.render_image(c, self.size.0, self.size.1, &self.opts)?;
            mse += lumel_render::compare::mse(&img, reference) / self.cameras.len() as f64;
        }
        Ok(if mse > 0.0 { 10.0 * (255.0 * 255.0 / mse).log10() } else { f64::INFINITY })
    }
}

/// Bakes `spec` (or reads it when it is baked already) and prints the table, or JSON; renders
/// the views at `view` size unless `None`.
pub fn run(spec: &str, opts: &crate::BakeOptions, view: Option<(u32, u32)>, json: bool) -> Result<()> {
    let scene = steps::baked(spec, opts)?;
    let texels: u64 = scene.lightmaps.iter().map(|p| p.width as u64 * p.height as u64).sum();
    let rows = measure(&scene, view)?;
    if json {
        let v = serde_json::json!({ "scene": spec, "pages": scene.lightmaps.len(), "texels": texels, "encodings": rows });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "{spec}: {} pages, {texels} texels ({} compared: not black in the source)",
        scene.lightmaps.len(),
        rows[0].psnr.texels
    );
    println!(
        "{:<28} {:>12} {:>8} {:>8} {:>10} {:>10} {:>10} {:>9}",
        "encoding", "bytes", "B/texel", "GPU B/t", "mPSNR dB", "peak dB", "view dB", "time s"
    );
    let db = |v: f64| if v.is_finite() { format!("{v:.2}") } else { "exact".into() };
    for r in &rows {
        println!(
            "{:<28} {:>12} {:>8.3} {:>8.0} {:>10} {:>10} {:>10} {:>9.2}",
            r.encoding,
            r.bytes,
            r.bytes as f64 / texels.max(1) as f64,
            r.gpu_bytes_per_texel,
            db(r.psnr.mpsnr),
            db(r.psnr.peak_psnr),
            r.view_psnr.map_or("-".into(), db),
            r.seconds
        );
    }
    Ok(())
}
