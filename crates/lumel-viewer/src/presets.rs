//! The viewer's lighting presets (a manifest's `[[presets]]`, day and night): choosing one
//! bakes it on a worker thread while the viewer keeps drawing, then swaps the scene in. A
//! preset baked once is kept, so switching back is immediate.

use lumel_render::RenderOptions;
use lumel_scene::Scene;
use std::collections::HashMap;
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;

/// Bakes preset `name`: the lit scene and the render options it starts with (its exposure and
/// clear colour are taken; the viewer keeps its own switches).
pub type PresetBaker = Arc<dyn Fn(&str) -> BakedPreset + Send + Sync>;

/// A preset's bake: its scene and starting options, or why it failed.
pub type BakedPreset = Result<(Scene, RenderOptions), PresetError>;

/// Why a preset's bake failed: the baker's own error, shown in the panel with its causes.
pub type PresetError = Box<dyn std::error::Error + Send + Sync>;

/// `e` and its causes, `: `-separated.
fn chain(e: &PresetError) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(&format!(": {s}"));
        source = s.source();
    }
    text
}

/// The presets a viewer offers.
#[derive(Clone)]
pub struct Presets {
    /// The presets' names, in the panel's order.
    pub names: Vec<String>,
    /// The one the viewer's scene is lit as.
    pub current: usize,
    /// Bakes one by name.
    pub bake: PresetBaker,
}

impl std::fmt::Debug for Presets {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Presets").field("names", &self.names).field("current", &self.current).finish()
    }
}

/// A preset switch in progress, and the presets baked so far.
pub struct PresetSwitch {
    /// The presets offered; `current` is the one shown.
    pub presets: Presets,
    /// Set by the panel: the preset asked for.
    pub wanted: usize,
    baked: HashMap<usize, (Scene, RenderOptions)>,
    pending: Option<(usize, Receiver<BakedPreset>)>,
    /// The last bake's failure, shown in the panel.
    pub error: Option<String>,
}

impl PresetSwitch {
    /// No switch yet: `wanted` is the current preset.
    pub fn new(presets: Presets) -> Self {
        Self { wanted: presets.current, presets, baked: HashMap::new(), pending: None, error: None }
    }

    /// The preset being baked now, if any.
    pub fn baking(&self) -> Option<&str> {
        self.pending.as_ref().map(|(i, _)| self.presets.names[*i].as_str())
    }

    /// Moves towards `wanted`: starts its bake, or once it is baked (at once from the cache)
    /// swaps it into `current` (the scene shown now, kept for switching back; `opts` are
    /// its options) and returns the options the new one starts with.
    pub fn poll(&mut self, current: &mut Scene, opts: &RenderOptions) -> Option<RenderOptions> {
        if let Some((i, rx)) = &self.pending {
            let i = *i;
            match rx.try_recv() {
                Ok(Ok(baked)) => {
                    self.pending = None;
                    self.baked.insert(i, baked);
                }
                Ok(Err(e)) => {
                    self.pending = None;
                    self.error = Some(format!("{}: {}", self.presets.names[i], chain(&e)));
                    self.wanted = self.presets.current;
                    return None;
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => return None,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.pending = None;
                    self.error = Some(format!("{}: the bake stopped", self.presets.names[i]));
                    self.wanted = self.presets.current;
                    return None;
                }
            }
        }
        let want = self.wanted.min(self.presets.names.len().saturating_sub(1));
        if want == self.presets.current {
            return None;
        }
        let Some(next) = self.baked.remove(&want) else {
            let (tx, rx) = channel();
            let (bake, name) = (self.presets.bake.clone(), self.presets.names[want].clone());
            std::thread::spawn(move || {
                let _ = tx.send(bake(&name));
            });
            self.pending = Some((want, rx));
            self.error = None;
            return None;
        };
        let (scene, start) = next;
        let old = std::mem::replace(current, scene);
        self.baked.insert(self.presets.current, (old, opts.clone()));
        self.presets.current = want;
        Some(start)
    }

    /// The panel's preset chooser.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let names = &self.presets.names;
        let label = |i: usize| names[i].clone();
        egui::ComboBox::from_label("Lighting").selected_text(label(self.wanted)).show_ui(ui, |ui| {
            for i in 0..names.len() {
                ui.selectable_value(&mut self.wanted, i, label(i));
            }
        });
        if let Some(name) = self.baking() {
            ui.label(format!("baking {name}…"));
        }
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::LIGHT_RED, e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn switch(bakes: Arc<AtomicUsize>) -> PresetSwitch {
        let bake: PresetBaker = Arc::new(move |name: &str| {
            bakes.fetch_add(1, Ordering::SeqCst);
            if name == "broken" {
                return Err("no light named \"moon\"".into());
            }
            let exposure = if name == "night" { 40.0 } else { 1.0 };
            Ok((
                Scene { name: name.into(), ..Default::default() },
                RenderOptions { exposure, ..Default::default() },
            ))
        });
        PresetSwitch::new(Presets {
            names: vec!["day".into(), "night".into(), "broken".into()],
            current: 0,
            bake,
        })
    }

    /// Polls until the switch settles (the worker answers within a few milliseconds).
    fn settle(p: &mut PresetSwitch, scene: &mut Scene) -> Option<RenderOptions> {
        for _ in 0..5000 {
            if let Some(o) = p.poll(scene, &RenderOptions::default()) {
                return Some(o);
            }
            if p.baking().is_none() && p.wanted == p.presets.current {
                return None;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        panic!("the preset bake never finished");
    }

    #[test]
    fn a_preset_is_baked_once_and_swapped_in() {
        let bakes = Arc::new(AtomicUsize::new(0));
        let mut p = switch(bakes.clone());
        let mut scene = Scene { name: "day".into(), ..Default::default() };
        assert!(p.poll(&mut scene, &RenderOptions::default()).is_none(), "nothing asked");
        p.wanted = 1;
        assert!(p.poll(&mut scene, &RenderOptions::default()).is_none());
        assert_eq!(p.baking(), Some("night"));
        let start = settle(&mut p, &mut scene).expect("night baked");
        assert_eq!((scene.name.as_str(), start.exposure, p.presets.current), ("night", 40.0, 1));
        // Back to day: from the cache, no second bake.
        p.wanted = 0;
        assert!(p.poll(&mut scene, &RenderOptions::default()).is_some());
        assert_eq!(scene.name, "day");
        p.wanted = 1;
        assert!(p.poll(&mut scene, &RenderOptions::default()).is_some());
        assert_eq!((scene.name.as_str(), bakes.load(Ordering::SeqCst)), ("night", 1));
    }

    #[test]
    fn a_failed_bake_keeps_the_scene_and_says_why() {
        let mut p = switch(Arc::new(AtomicUsize::new(0)));
        let mut scene = Scene { name: "day".into(), ..Default::default() };
        p.wanted = 2;
        assert!(settle(&mut p, &mut scene).is_none());
        assert_eq!((scene.name.as_str(), p.wanted, p.presets.current), ("day", 0, 0));
        let e = p.error.as_deref().unwrap();
        assert!(e.contains("broken") && e.contains("moon"), "{e}");
    }
}
