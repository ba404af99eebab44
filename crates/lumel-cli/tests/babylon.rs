//! lumel's .glb in Babylon.js looks like `lumel render` of it. The Cornell box and the arcade
//! from Blender (its own nodes and instances, a sun and two point lights, all baked, so none
//! left active) are baked, then drawn by Babylon.js as a user loads them
//! (tools/babylon_render.js, headless Chromium, WebGL on SwiftShader): Babylon's own glTF loader
//! and PBRMaterial, the file's own lights, only the MOZ_lightmap loader extension lumel ships
//! (examples/babylonjs/MOZLightmapExtension.js); Khronos PBR Neutral at the same exposure,
//! exact sRGB out; and by `lumel render` with the same camera. Controls: the lightmap read
//! through TEXCOORD_0, and no lightmap, must be far off. Skipped, saying why, without node, the
//! npm packages @babylonjs/core, @babylonjs/loaders and playwright-core (through NODE_PATH, as
//! .ci/run installs them) or Chromium.

mod common;

use common::web::{arcade, Client};

const BABYLON: Client = Client {
    name: "Babylon.js",
    harness: "babylon_render.js",
    packages: &["@babylonjs/core", "@babylonjs/loaders", "playwright-core"],
};
const SIZE: &str = "320x240";
const QUICK: [&str; 6] = ["--samples", "1", "--indirect-samples", "2", "--bounces", "1"];

#[test]
fn babylon_draws_the_lightmaps_as_lumel_does() {
    let settings = [&["--texel-size", "0.02"][..], &QUICK].concat();
    BABYLON.draws("Cornell box", "builtin:cornell", &settings, SIZE, "0.0025");
}

#[test]
fn babylon_draws_the_arcade_from_blender_as_lumel_does() {
    let settings = [&["--texels-per-metre", "10"][..], &QUICK].concat();
    BABYLON.draws("arcade", &arcade(), &settings, SIZE, "0.0004");
}
