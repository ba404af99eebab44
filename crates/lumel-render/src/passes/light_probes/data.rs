//! The baked irradiance probes on the GPU ([`lumel_scene::LightProbes`]): two storage buffers
//! of bind group 0 that every scene shader may read through `sample.wgsl`.
//!
//! `probe_data` (vec4s): `[0]` grids, first hand-placed probe, probes, visibility side;
//! `[1]` x: 1 = probe lighting on, y: the probe view's sphere radius (m), z: 1 = probe view on;
//! `[2 + 3g ..]` grid g's min (w: first probe), max, counts; from [`PROBES_AT`] on, 10 per
//! probe: position (w: 1 valid, 0 not), then its 9 SH coefficients (rgb).
//! `probe_visibility` (vec2s): per probe its octahedral map, row by row.

use lumel_scene::LightProbes;
use wgpu::util::DeviceExt;

/// Most grids the GPU reads (the scene's first ones).
pub const MAX_GRIDS: usize = 8;

/// vec4 index of the first probe in `probe_data`.
pub const PROBES_AT: usize = 2 + 3 * MAX_GRIDS;

/// vec4s per probe in `probe_data`.
const PER_PROBE: usize = 10;

/// The probes' buffers, bound at bindings 3 and 4 of every view.
pub struct GpuLightProbes {
    /// Header, grids and probes (see the module doc).
    pub data: wgpu::Buffer,
    /// The probes' visibility maps.
    pub visibility: wgpu::Buffer,
    /// Probes uploaded (0: the scene has none; the shaders then read nothing).
    pub count: usize,
    /// The probe view's sphere radius, metres.
    pub radius: f32,
}

impl GpuLightProbes {
    /// Uploads `probes` (a placeholder without).
    pub fn new(device: &wgpu::Device, probes: Option<&LightProbes>) -> Self {
        let (data, visibility, radius) = match probes {
            Some(p) if !p.probes.is_empty() => pack(p),
            _ => (vec![[0.0; 4]; PROBES_AT], vec![[0.0; 2]], 0.0),
        };
        let buffer = |label, contents: &[u8], extra| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE | extra,
            })
        };
        Self {
            data: buffer("light probes", bytemuck::cast_slice(&data), wgpu::BufferUsages::COPY_DST),
            visibility: buffer(
                "light probe visibility",
                bytemuck::cast_slice(&visibility),
                wgpu::BufferUsages::empty(),
            ),
            count: probes.map_or(0, |p| p.probes.len()),
            radius,
        }
    }

    /// Writes the frame's switches: probe lighting on, the probe view on.
    pub fn set_switches(&self, queue: &wgpu::Queue, lighting: bool, view: bool) {
        let s = [f32::from(u8::from(lighting)), self.radius, f32::from(u8::from(view)), 0.0];
        queue.write_buffer(&self.data, 16, bytemuck::bytes_of(&s));
    }
}

/// The buffers' contents and the probe view's radius (0.15 of the finest spacing).
fn pack(p: &LightProbes) -> (Vec<[f32; 4]>, Vec<[f32; 2]>, f32) {
    let grids = p.grids.len().min(MAX_GRIDS);
    let mut data = vec![[0.0f32; 4]; PROBES_AT + PER_PROBE * p.probes.len()];
    data[0] = [grids as f32, p.first_point as f32, p.probes.len() as f32, p.resolution as f32];
    let mut finest = f32::INFINITY;
    for (g, grid) in p.grids.iter().take(grids).enumerate() {
        let at = 2 + 3 * g;
        data[at] = grid.min.extend(grid.first as f32).to_array();
        data[at + 1] = grid.max.extend(0.0).to_array();
        data[at + 2] = grid.counts.as_vec3().extend(0.0).to_array();
        finest = finest.min(grid.cell().min_element());
    }
    if !finest.is_finite() || finest <= 0.0 {
        finest = 1.0;
    }
    data[1] = [1.0, 0.15 * finest, 0.0, 0.0];
    for (i, probe) in p.probes.iter().enumerate() {
        let at = PROBES_AT + PER_PROBE * i;
        data[at] = probe.position.extend(f32::from(u8::from(probe.valid))).to_array();
        for (k, c) in probe.sh.iter().enumerate() {
            data[at + 1 + k] = c.extend(0.0).to_array();
        }
    }
    let visibility = if p.visibility.is_empty() { vec![[0.0; 2]] } else { p.visibility.clone() };
    (data, visibility, 0.15 * finest)
}
