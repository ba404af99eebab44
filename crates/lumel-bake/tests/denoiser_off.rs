//! A build without the `oidn` feature refuses the OIDN denoiser with a typed error, before
//! any work.
#![cfg(not(feature = "oidn"))]

use lumel_bake::{BakeError, BakeSettings, Baker, Denoiser, DenoiserError};

#[test]
fn asking_for_oidn_without_the_feature_is_a_typed_error() {
    let scene = lumel_builtin::load("cornell").unwrap();
    let settings = BakeSettings { denoiser: Denoiser::Oidn, ..BakeSettings::default() };
    assert_eq!(settings.check_denoiser(), Err(DenoiserError::NotBuilt));
    let atlas = lumel_atlas::AtlasSettings::Grid(Default::default());
    match Baker::new(settings).with_atlas(atlas).bake(&scene) {
        Err(BakeError::Denoiser(DenoiserError::NotBuilt)) => {}
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("baked with a denoiser this build lacks"),
    }
    let message = DenoiserError::NotBuilt.to_string();
    assert!(message.contains("built without the oidn feature"), "{message}");
    // Without denoising the backend is not asked for.
    let off = BakeSettings { denoise: None, denoiser: Denoiser::Oidn, ..BakeSettings::default() };
    assert_eq!(off.check_denoiser(), Ok(()));
    assert!(!Denoiser::Oidn.built() && Denoiser::Builtin.built());
    assert_eq!("oidn".parse::<Denoiser>(), Ok(Denoiser::Oidn));
}
