//! What a view shows: the switches of one render ([`RenderOptions`]), none of them GPU state.

use lumel_scene::LightmapFilter;

/// The switches of one render; [`Default`] is the plain lit view at exposure 1.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Linear multiplier on scene radiance before the tone map.
    pub exposure: f32,
    /// `false`: ignore lightmaps, E = π everywhere (unlit preview of base colours).
    pub lightmap: bool,
    /// Sample every lightmap page with this filter instead of the page's own.
    pub force_filter: Option<LightmapFilter>,
    /// Linear display colour (RGBA, after the tone map) where nothing is drawn.
    pub clear_color: [f32; 4],
    /// The baked AO channel as a multiplier of the lightmap, E·(1 − s·(1 − AO)): 0 off (the
    /// baked irradiance already holds the occlusion), 1 full, for a dirtier look.
    pub ao_strength: f32,
    /// Lights shaded per fragment on top of the lightmap (unshadowed; normal-mapped by Dot3):
    /// the first four point, spot or directional ones.
    pub dynamic_lights: Vec<lumel_scene::Light>,
    /// `false`: the scene's runtime lights (mixed lighting, [`lumel_scene::Light::runtime`]) are
    /// not drawn, leaving the lightmaps' bounced light alone.
    pub runtime_lights: bool,
    /// Scene time in seconds: poses the scene's moving meshes ([`lumel_scene::Motion`]) and
    /// scrolls animated normal maps.
    pub time: f32,
    /// `false`: reflective materials show no probe reflection (as with reflectivity 0).
    pub reflections: bool,
    /// `false`: the billboard pass draws nothing, and probes capture none.
    pub billboards: bool,
    /// `false`: normal maps are read but not applied (the geometric normal everywhere).
    pub normal_maps: bool,
    /// What the surfaces show: shaded, or a false-colour view of the atlas.
    pub surface_view: SurfaceView,
    /// Material layers switched off, as (material, layer) indices: each renders as if its
    /// strength were 0, i.e. as the stack without it.
    pub layers_off: Vec<(usize, usize)>,
    /// `false`: surfaces without a lightmap page (moving meshes) ignore the baked irradiance
    /// probes and show their base colour, as before a bake.
    pub light_probes: bool,
    /// Draws each irradiance probe as a small sphere lit by its own light (invalid ones red).
    pub show_light_probes: bool,
}

/// False-colour views of the lightmap atlas; both keep the lightmap's shading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurfaceView {
    /// Base colour × lightmap, the material's own look.
    #[default]
    Shaded,
    /// Each lightmap page (G.L batch) a distinct hue as the surface colour.
    Batches,
    /// Lightmap texels per metre, blue (sparse) to red (dense), relative to `density_ref`.
    TexelDensity {
        /// Texels per metre shown green, mid-ramp (blue at a quarter of it, red at 4×).
        density_ref: u32,
    },
}

impl SurfaceView {
    fn code(self) -> (f32, f32) {
        match self {
            SurfaceView::Shaded => (0.0, 0.0),
            SurfaceView::Batches => (1.0, 0.0),
            SurfaceView::TexelDensity { density_ref } => (2.0, density_ref.max(1) as f32),
        }
    }
}

impl RenderOptions {
    /// The view uniform's `modes`: reflections on, surface view, its parameter, normal maps on.
    pub fn view_modes(&self) -> [f32; 4] {
        let (mode, param) = self.surface_view.code();
        let on = |b: bool| if b { 1.0 } else { 0.0 };
        [on(self.reflections), mode, param, on(self.normal_maps)]
    }

    /// The view uniform's switches (and the time in w).
    pub fn view_flags(&self) -> [f32; 4] {
        let time = if self.time.is_finite() { self.time } else { 0.0 };
        [if self.lightmap { 1.0 } else { 0.0 }, self.ao_strength.clamp(0.0, 1.0), 0.0, time]
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            exposure: 1.0,
            lightmap: true,
            force_filter: None,
            clear_color: [0.0, 0.0, 0.0, 1.0],
            ao_strength: 0.0,
            dynamic_lights: Vec::new(),
            runtime_lights: true,
            time: 0.0,
            reflections: true,
            billboards: true,
            normal_maps: true,
            surface_view: SurfaceView::Shaded,
            layers_off: Vec::new(),
            light_probes: true,
            show_light_probes: false,
        }
    }
}
