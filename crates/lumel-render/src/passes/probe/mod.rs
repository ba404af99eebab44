//! The probe pass and reflection probes, the paper's environment maps (figure 20): the scene
//! rendered into the six faces of an Rgba16Float cube around a point, with the scene's own
//! (mirrored) pipelines ([`capture`]), then a GGX-prefiltered mip chain for rough reflections
//! ([`filter`]); a reflection reads its mip roughness × last mip. Static probes are captured at
//! upload, dynamic ones by [`ProbePass`] every frame (or k faces a frame). Face order and
//! orientation: [`faces`].

pub mod capture;
pub mod faces;
pub mod filter;
pub mod gpu_probe;

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use crate::passes::probe::gpu_probe::ProbeMode;
use std::sync::atomic::Ordering;

/// Re-renders the scene's dynamic probes before the lightmap pass: `faces_per_frame` faces of
/// each a frame, round robin, and on-change probes whole after a change; then their filters.
#[derive(Default)]
pub struct ProbePass;

impl ProbePass {
    /// The pass's name in the frame.
    pub const NAME: &'static str = "probes";
}

impl Pass for ProbePass {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn reads(&self) -> &[Slot] {
        &[]
    }

    fn writes(&self) -> &[Slot] {
        &[]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let scene = ctx.scene;
        for (i, p) in scene.probes.iter().enumerate() {
            let faces: Vec<u32> = match p.probe.mode {
                ProbeMode::Static => continue,
                ProbeMode::OnChange if !p.changed.swap(false, Ordering::Relaxed) => continue,
                ProbeMode::OnChange => (0..6).collect(),
                ProbeMode::Dynamic { faces_per_frame } => {
                    let start = p.next_face.load(Ordering::Relaxed);
                    let faces: Vec<u32> = (0..faces_per_frame.clamp(1, 6)).map(|k| (start + k) % 6).collect();
                    p.next_face.store((start + faces.len() as u32) % 6, Ordering::Relaxed);
                    faces
                }
            };
            let ts = ctx.timestamp_writes();
            scene.capture_probe(ctx.gpu, i, &faces, ctx.opts, encoder, ts);
            ctx.stats.draw_calls += (faces.len() * scene.batches.len()) as u32;
        }
        Ok(())
    }
}
