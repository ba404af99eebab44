//! A .glb and the sidecar files it names (lightmap pages, the sky map, irradiance volumes),
//! written as one set: a run killed at any point leaves either the previous set or the new one, whole.
//!
//! Why this order: the .glb's rename is the only commit point. Sidecars are named by their
//! content (`out.lightmap0.<hash>.ktx2`), so writing the new ones never touches a file the
//! previous .glb names; they are written under hidden temporary names, synced, then renamed
//! in, and only then is the new .glb renamed over the old. Before that rename the old .glb
//! and its files are untouched; after it, the new .glb names only files already in place.
//! The previous set's sidecars are removed last; a run killed before that leaves them as
//! unreferenced leftovers, which the next export to the same .glb removes, as it does
//! hidden temporary files of killed runs. Exports into one folder hold an advisory lock on
//! it (Unix), so the sweep never removes another export's files in flight.

use crate::fs::atomic;
use sha2::{Digest, Sha256};
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where an export is, for tests that interrupt it ([`crate::gltf::export::write_glb_observed`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Every file of the new set is written under its hidden temporary name.
    Written,
    /// The sidecars have their final names; the .glb is still the previous one (if any).
    Renamed,
    /// The new .glb is in place; the previous set's sidecars are not yet removed.
    Committed,
}

/// Hex digits of the content hash in a sidecar's name.
const HASH_DIGITS: usize = 16;

/// A file of the set beside the .glb: its name and bytes.
pub type Sidecar = (String, Vec<u8>);

/// Extensions of the files a .glb's set holds beside it.
const EXTENSIONS: [&str; 2] = ["exr", "ktx2"];

/// `<stem>.<kind>.<hash>.<ext>`: the name of a sidecar of `<stem>.glb` with these bytes.
pub fn sidecar_name(stem: &str, kind: &str, ext: &str, bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let hash: String = digest.iter().take(HASH_DIGITS / 2).map(|b| format!("{b:02x}")).collect();
    format!("{stem}.{kind}.{hash}.{ext}")
}

/// Whether `name` is a sidecar name [`sidecar_name`] gives for `stem` (kinds `lightmapN`,
/// `lightmapN.dir`, `sky`, `irradianceN`).
fn is_sidecar(stem: &str, name: &str) -> bool {
    let Some(rest) = name.strip_prefix(stem).and_then(|r| r.strip_prefix('.')) else {
        return false;
    };
    let Some((body, ext)) = rest.rsplit_once('.') else { return false };
    let Some((kind, hash)) = body.rsplit_once('.').filter(|_| EXTENSIONS.contains(&ext)) else {
        return false;
    };
    let hex = hash.len() == HASH_DIGITS && hash.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
    let numbered = |k: &str, prefix: &str| {
        k.strip_prefix(prefix).is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    };
    let page = |k: &str| numbered(k, "lightmap");
    let volume = ext == "ktx2" && numbered(kind, "irradiance");
    hex && (kind == "sky" || page(kind) || kind.strip_suffix(".dir").is_some_and(page) || volume)
}

/// Writes `glb` to `path` and `sidecars` (names, bytes) beside it as one set; `observe` is
/// called at each [`Stage`].
pub fn write(
    path: &Path,
    glb: &[u8],
    sidecars: &[Sidecar],
    observe: &mut dyn FnMut(Stage),
) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let glb_name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let _lock = lock(dir);
    sweep_temporaries(dir, &stem, &glb_name);
    let previous = previous_sidecars(path, &stem);

    // (temporary file, target) of what is written but not yet renamed; the .glb comes last.
    let mut pending: Vec<(PathBuf, PathBuf)> = Vec::new();
    let result = (|| {
        for (name, bytes) in sidecars {
            let target = dir.join(name);
            pending.push((atomic::write_temp(&target, |f| f.write_all(bytes))?, target));
        }
        pending.push((atomic::write_temp(path, |f| f.write_all(glb))?, path.to_path_buf()));
        observe(Stage::Written);
        #[cfg(feature = "test-hooks")]
        super::test_hooks::stall_at("written");
        while pending.len() > 1 {
            let (temp, target) = &pending[0];
            std::fs::rename(temp, target)?;
            pending.remove(0);
        }
        sync_dir(dir)?;
        observe(Stage::Renamed);
        #[cfg(feature = "test-hooks")]
        super::test_hooks::stall_at("renamed");
        // The commit.
        if let Some((temp, target)) = pending.first() {
            std::fs::rename(temp, target)?;
        }
        pending.clear();
        sync_dir(dir)
    })();
    if let Err(e) = result {
        for (temp, _) in pending {
            let _ = std::fs::remove_file(temp);
        }
        return Err(e);
    }
    observe(Stage::Committed);
    #[cfg(feature = "test-hooks")]
    super::test_hooks::stall_at("committed");

    let keep: HashSet<&str> = sidecars.iter().map(|(n, _)| n.as_str()).collect();
    let mut stale: Vec<String> = previous.into_iter().filter(|n| !keep.contains(n.as_str())).collect();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if is_sidecar(&stem, &name) && !keep.contains(name.as_str()) && !stale.contains(&name) {
                stale.push(name);
            }
        }
    }
    for name in stale {
        let _ = std::fs::remove_file(dir.join(name));
    }
    Ok(())
}

/// Removes hidden temporary files a killed export of this .glb left: only an export holding
/// the folder's lock writes them, and this one holds it.
fn sweep_temporaries(dir: &Path, stem: &str, glb_name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = atomic::temp_target(&name).is_some_and(|t| t == glb_name || is_sidecar(stem, t));
        if ours {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// The sidecars beside it that the .glb now at `path` names (its pages, sky and irradiance
/// volumes), if it is
/// one lumel wrote: names in the same folder that start with `<stem>.` and end in `.exr` or
/// `.ktx2`.
fn previous_sidecars(path: &Path, stem: &str) -> Vec<String> {
    let Ok(bytes) = std::fs::read(path) else { return Vec::new() };
    let Some(json) = glb_json(&bytes) else { return Vec::new() };
    let mut uris: Vec<&str> = Vec::new();
    for m in json["materials"].as_array().into_iter().flatten() {
        uris.extend(m["extras"]["lumel_lightmap_hdr"].as_str());
        uris.extend(m["extras"]["lumel_lightmap_direction"]["uri"].as_str());
    }
    for s in json["scenes"].as_array().into_iter().flatten() {
        uris.extend(s["extras"]["lumel_sky"]["uri"].as_str());
    }
    let probes = &json["extensions"][crate::gltf::light_probes::EXTENSION];
    for g in probes["grids"].as_array().into_iter().flatten() {
        uris.extend(g["bevy"]["uri"].as_str());
    }
    let prefix = format!("{stem}.");
    let mut names: Vec<String> = uris
        .into_iter()
        .map(crate::gltf::import::percent_decode)
        .filter(|n| {
            n.starts_with(&prefix)
                && n.rsplit_once('.').is_some_and(|(_, e)| EXTENSIONS.contains(&e))
                && !n.contains(['/', '\\'])
        })
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The JSON chunk of a GLB.
fn glb_json(b: &[u8]) -> Option<serde_json::Value> {
    if b.len() < 20 || &b[0..4] != b"glTF" || &b[16..20] != b"JSON" {
        return None;
    }
    let len = u32::from_le_bytes(b[12..16].try_into().ok()?) as usize;
    serde_json::from_slice(b.get(20..20usize.checked_add(len)?)?).ok()
}

/// Holds an exclusive advisory lock on the folder while the guard lives. Best effort: where
/// folders cannot be locked (not Unix, or a file system without flock) exports into one
/// folder are not serialised.
fn lock(dir: &Path) -> Option<std::fs::File> {
    if !cfg!(unix) {
        return None;
    }
    let f = std::fs::File::open(dir).ok()?;
    f.lock().ok()?;
    Some(f)
}

/// Makes the renames in `dir` durable (Unix; a no-op elsewhere).
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    std::fs::File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidecar_names() {
        let n = sidecar_name("out", "lightmap3.dir", "exr", b"abc");
        assert_eq!(n, "out.lightmap3.dir.ba7816bf8f01cfea.exr");
        assert!(is_sidecar("out", &n));
        assert!(is_sidecar("out", &sidecar_name("out", "sky", "exr", b"x")));
        assert!(is_sidecar("out", &sidecar_name("out", "lightmap12", "exr", b"x")));
        let ktx2 = sidecar_name("out", "lightmap0", "ktx2", b"abc");
        assert_eq!(ktx2, "out.lightmap0.ba7816bf8f01cfea.ktx2");
        assert!(is_sidecar("out", &ktx2));
        assert!(!is_sidecar("out", "out.lightmap0.ba7816bf8f01cfea.png"), "only the set's formats");
        assert!(!is_sidecar("out2", &n));
        assert!(!is_sidecar("out", "out.lightmap0.exr"), "a name without a hash is the user's");
        assert!(!is_sidecar("out", "out.lightmapx.ba7816bf8f01cfea.exr"));
        assert!(!is_sidecar("out", "out.sky.BA7816BF8F01CFEA.exr"));
        assert!(!is_sidecar("out", "out.glb"));
        assert!(is_sidecar("out", &sidecar_name("out", "irradiance2", "ktx2", b"x")));
        assert!(!is_sidecar("out", &sidecar_name("out", "irradiance2", "exr", b"x")));
        assert!(!is_sidecar("out", &sidecar_name("out", "irradiance", "ktx2", b"x")));
    }
}
