//! Per-frame counters and GPU timing.

use crate::context::Gpu;

/// What one frame cost. Counters are kept by the passes as they record.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Scene draw calls: one per batch drawn (the paper's count).
    pub draw_calls: u32,
    /// Full-screen pass draws (tone map, post), not counted in `draw_calls`.
    pub fullscreen_draws: u32,
    /// Bind groups holding textures that were set (one per batch: base + lightmap).
    pub texture_binds: u32,
    /// Triangles submitted by scene draws.
    pub triangles: u64,
    /// CPU time to record and submit the frame, in milliseconds.
    pub cpu_ms: f64,
    /// GPU time from the first to the last pass, when the adapter has `TIMESTAMP_QUERY`.
    pub gpu_ms: Option<f64>,
}

/// Two timestamps (frame start, frame end) resolved into a mappable buffer.
pub(crate) struct GpuTimer {
    pub(crate) query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f32,
}

impl GpuTimer {
    /// `None` when the device was opened without `TIMESTAMP_QUERY`.
    pub(crate) fn new(gpu: &Gpu) -> Option<Self> {
        if !gpu.timestamps {
            return None;
        }
        let size = 2 * wgpu::QUERY_SIZE as u64;
        let buffer = |label, usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            query_set: gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame timer"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: buffer(
                "timer resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer("timer readback", wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            period_ns: gpu.queue.get_timestamp_period(),
        })
    }

    /// Records the resolve of both timestamps and their copy to the mappable buffer.
    pub(crate) fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.query_set, 0..2, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, self.resolve.size());
    }

    /// Blocks until the frame is done and returns its GPU time in milliseconds.
    pub(crate) fn read(&self, gpu: &Gpu) -> Option<f64> {
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        gpu.wait_idle().ok()?;
        rx.recv().ok()?.ok()?;
        let ticks: [u64; 2] = {
            let view = slice.get_mapped_range().ok()?;
            let t: &[u64] = bytemuck::cast_slice(&view);
            [t[0], t[1]]
        };
        self.readback.unmap();
        (ticks[1] >= ticks[0]).then(|| (ticks[1] - ticks[0]) as f64 * self.period_ns as f64 / 1e6)
    }
}
