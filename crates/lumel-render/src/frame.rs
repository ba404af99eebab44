//! Frame structure: an ordered list of passes over named frame resources.
//!
//! A pass declares the [`Slot`]s it reads and writes and records its GPU work from a
//! [`PassContext`]; it holds no references to other passes. The [`Frame`] checks the order
//! (every read was written earlier, something writes the output), tells each pass whether
//! it is the first writer of a slot (then it clears, else it loads), and hands the GPU timer
//! to the first and last pass. New stages (material layers, probes, billboards, post) are
//! new `Pass` values inserted by name, without touching the others.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::gpu_scene::GpuScene;
use crate::options::RenderOptions;
use crate::stats::{FrameStats, GpuTimer};
use crate::targets::{FrameTargets, OutputTarget};
use crate::view::GpuView;
use lumel_scene::Camera;

/// A frame resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    /// [`HDR_FORMAT`](crate::targets::HDR_FORMAT) colour, cleared to transparent black.
    Hdr,
    /// [`DEPTH_FORMAT`](crate::targets::DEPTH_FORMAT) depth, cleared to 1 (far).
    Depth,
    /// The display-referred image (swapchain or offscreen texture).
    Output,
}

/// Everything a pass may read while recording.
pub struct PassContext<'a> {
    /// The device and queue.
    pub gpu: &'a Gpu,
    /// The uploaded scene: batches, materials and their pipelines, probes, billboards.
    pub scene: &'a GpuScene,
    /// The camera of the view being rendered.
    pub camera: &'a Camera,
    /// Bind group 0 of that view (camera, view switches, dynamic lights).
    pub view: &'a GpuView,
    /// The switches of this render.
    pub opts: &'a RenderOptions,
    /// The `Hdr` and `Depth` textures.
    pub targets: &'a FrameTargets,
    /// The `Output` texture.
    pub output: &'a OutputTarget<'a>,
    /// Counters the passes add to as they record.
    pub stats: FrameStats,
    timer: Option<&'a GpuTimer>,
    first_writes: Vec<Slot>,
    is_last: bool,
    begin_written: bool,
}

impl<'a> PassContext<'a> {
    /// Clear on the first write of a slot in the frame, load afterwards.
    pub fn load_op<V>(&self, slot: Slot, clear: V) -> wgpu::LoadOp<V> {
        if self.first_writes.contains(&slot) {
            wgpu::LoadOp::Clear(clear)
        } else {
            wgpu::LoadOp::Load
        }
    }

    /// A render pass drawing into the frame's `Hdr` target with its `Depth` (each cleared on
    /// its first write of the frame, loaded after), labelled `label`.
    pub fn hdr_depth_pass<'e>(
        &mut self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
    ) -> wgpu::RenderPass<'e> {
        let timestamp_writes = self.timestamp_writes();
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.targets.hdr_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: self.load_op(Slot::Hdr, wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: self.load_op(Slot::Depth, 1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// Timestamp writes for a render pass being begun now: the frame's first render pass
    /// writes the start, every render pass of the last pass writes the end (last one wins).
    pub fn timestamp_writes(&mut self) -> Option<wgpu::RenderPassTimestampWrites<'a>> {
        let timer = self.timer?;
        let begin = (!self.begin_written).then_some(0);
        self.begin_written = true;
        let end = self.is_last.then_some(1);
        if begin.is_none() && end.is_none() {
            return None;
        }
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &timer.query_set,
            beginning_of_pass_write_index: begin,
            end_of_pass_write_index: end,
        })
    }
}

/// One stage of the frame: which [`Slot`]s it reads and writes, and its GPU work.
pub trait Pass {
    /// Unique within a frame; used to insert passes relative to each other.
    fn name(&self) -> &'static str;
    /// Slots this pass reads; an earlier pass must have written each.
    fn reads(&self) -> &[Slot];
    /// Slots this pass writes; the first writer of a slot in the frame clears it.
    fn writes(&self) -> &[Slot];
    /// Records the pass's work into `encoder` (attachments loaded or cleared by
    /// [`PassContext::load_op`]).
    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()>;
}

/// The ordered passes of a frame.
#[derive(Default)]
pub struct Frame {
    passes: Vec<Box<dyn Pass>>,
}

impl Frame {
    /// A frame of `passes` in this order, checked.
    pub fn new(passes: Vec<Box<dyn Pass>>) -> Result<Self> {
        let f = Self { passes };
        f.validate()?;
        Ok(f)
    }

    /// The passes' names in order.
    pub fn pass_names(&self) -> Vec<&'static str> {
        self.passes.iter().map(|p| p.name()).collect()
    }

    /// Inserts `pass` just before the pass called `before` (re-validating the order).
    pub fn insert_before(&mut self, before: &str, pass: Box<dyn Pass>) -> Result<()> {
        let i = self.index_of(before)?;
        self.passes.insert(i, pass);
        self.validate_or_undo(i)
    }

    /// Inserts `pass` just after the pass called `after`.
    pub fn insert_after(&mut self, after: &str, pass: Box<dyn Pass>) -> Result<()> {
        let i = self.index_of(after)? + 1;
        self.passes.insert(i, pass);
        self.validate_or_undo(i)
    }

    /// Takes out the pass called `name`, unless the frame would be out of order without it.
    pub fn remove(&mut self, name: &str) -> Result<Box<dyn Pass>> {
        let i = self.index_of(name)?;
        let p = self.passes.remove(i);
        if let Err(e) = self.validate() {
            self.passes.insert(i, p);
            return Err(e);
        }
        Ok(p)
    }

    fn index_of(&self, name: &str) -> Result<usize> {
        self.passes.iter().position(|p| p.name() == name).ok_or_else(|| {
            RenderError::Frame(format!("no pass named '{name}' (have {:?})", self.pass_names()))
        })
    }

    fn validate_or_undo(&mut self, i: usize) -> Result<()> {
        self.validate().inspect_err(|_| {
            self.passes.remove(i);
        })
    }

    fn validate(&self) -> Result<()> {
        let mut written: Vec<Slot> = Vec::new();
        let mut names: Vec<&str> = Vec::new();
        for p in &self.passes {
            if names.contains(&p.name()) {
                return Err(RenderError::Frame(format!("two passes are named '{}'", p.name())));
            }
            names.push(p.name());
            if let Some(s) = p.reads().iter().find(|s| !written.contains(s)) {
                return Err(RenderError::Frame(format!(
                    "pass '{}' reads {s:?} before any pass writes it",
                    p.name()
                )));
            }
            written.extend(p.writes().iter().copied());
        }
        if !self.passes.is_empty() && !written.contains(&Slot::Output) {
            return Err(RenderError::Frame("no pass writes the output".into()));
        }
        Ok(())
    }

    /// Records every pass in order into `encoder`; returns the counters the passes kept.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn record(
        &mut self,
        gpu: &Gpu,
        scene: &GpuScene,
        camera: &Camera,
        view: &GpuView,
        opts: &RenderOptions,
        targets: &FrameTargets,
        output: &OutputTarget<'_>,
        timer: Option<&GpuTimer>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<FrameStats> {
        let mut ctx = PassContext {
            gpu,
            scene,
            camera,
            view,
            opts,
            targets,
            output,
            stats: FrameStats { width: targets.width, height: targets.height, ..Default::default() },
            timer,
            first_writes: Vec::new(),
            is_last: false,
            begin_written: false,
        };
        let mut written: Vec<Slot> = Vec::new();
        let n = self.passes.len();
        for (i, pass) in self.passes.iter_mut().enumerate() {
            ctx.first_writes = pass.writes().iter().copied().filter(|s| !written.contains(s)).collect();
            written.extend(ctx.first_writes.iter().copied());
            ctx.is_last = i + 1 == n;
            // No push_debug_group here: lavapipe crashes in vkCmdBeginDebugUtilsLabelEXT
            // outside a render pass. Render passes carry their own labels.
            pass.record(&mut ctx, encoder)?;
        }
        Ok(ctx.stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dummy(&'static str, &'static [Slot], &'static [Slot]);

    impl Pass for Dummy {
        fn name(&self) -> &'static str {
            self.0
        }
        fn reads(&self) -> &[Slot] {
            self.1
        }
        fn writes(&self) -> &[Slot] {
            self.2
        }
        fn record(&mut self, _: &mut PassContext<'_>, _: &mut wgpu::CommandEncoder) -> Result<()> {
            Ok(())
        }
    }

    #[test]
    fn passes_are_checked_for_order_when_inserted() {
        let mut f = Frame::new(vec![
            Box::new(Dummy("lightmap", &[], &[Slot::Hdr, Slot::Depth])),
            Box::new(Dummy("tonemap", &[Slot::Hdr], &[Slot::Output])),
        ])
        .unwrap();
        let billboards = || Box::new(Dummy("billboards", &[Slot::Depth, Slot::Hdr], &[Slot::Hdr]));
        assert!(f.insert_before("lightmap", billboards()).is_err());
        assert_eq!(f.pass_names(), ["lightmap", "tonemap"]);
        f.insert_after("lightmap", billboards()).unwrap();
        assert_eq!(f.pass_names(), ["lightmap", "billboards", "tonemap"]);
        assert!(f.insert_after("tonemap", billboards()).is_err(), "duplicate name");
        assert!(f.remove("lightmap").is_err(), "billboards would read unwritten slots");
        assert!(Frame::new(vec![Box::new(Dummy("x", &[], &[Slot::Hdr]))]).is_err(), "no output");
    }
}
