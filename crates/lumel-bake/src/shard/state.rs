//! State files: the merge of one pass that the next pass reads. Two sections: the filled
//! pages of that pass (RGB f32 per texel, page by page; what every shard of the next pass
//! reads) and pass 0's results, every texel of every page (what only the last merge needs:
//! AO, directions, variances, inside-geometry flags).

use super::error::ShardError;
use super::format::{self, parse_header, Cursor, Reader, SectionError, RECORD, STATE_MAGIC};
use super::job::{BakeId, FORMAT};
use crate::bake::{PassResults, Passes};
use lumel_atlas::Atlas;
use lumel_scene::Lightmap;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The readable head of a state file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StateHeader {
    /// Layout version ([`super::FORMAT`]).
    pub format: u32,
    #[serde(flatten)]
    /// The bake the state belongs to.
    pub bake: BakeId,
    /// Passes merged so far: the pages are pass `done − 1`'s, the next pass is `done`.
    pub done: u32,
    /// Rays and samples of the passes so far.
    pub rays: u64,
    /// Samples of the passes so far.
    pub samples: u64,
    /// Width and height of each page.
    pub pages: Vec<[u32; 2]>,
}

/// A state file as read.
pub struct State {
    /// What the file says of itself.
    pub header: StateHeader,
    /// The file's id (what parts baked over it record).
    pub id: String,
    /// The filled pages of pass `done − 1`.
    pub pages: Vec<Lightmap>,
    /// Pass 0's results, when read with them.
    pub first: Option<PassResults>,
}

impl State {
    /// Fails unless this state belongs to `bake` and is the one pass `pass` reads.
    pub fn check(&self, path: &Path, bake: &BakeId, pass: u32) -> Result<(), ShardError> {
        if let Some(d) = bake.difference(&self.header.bake) {
            return Err(ShardError::file(path, format!("not from this bake: {d}")));
        }
        if self.header.done != pass {
            return Err(ShardError::file(
                path,
                format!(
                    "the merged state after pass {}; pass {pass} reads the one after pass {}",
                    self.header.done.saturating_sub(1),
                    pass.saturating_sub(1)
                ),
            ));
        }
        Ok(())
    }
}

/// Writes the passes done so far (atomically); returns the file's id.
pub fn write_state(path: &Path, bake: &BakeId, passes: &Passes) -> Result<String, ShardError> {
    let header = StateHeader {
        format: FORMAT,
        bake: bake.clone(),
        done: passes.done,
        rays: passes.rays,
        samples: passes.samples,
        pages: passes.pages.iter().map(|p| [p.width, p.height]).collect(),
    };
    let json = serde_json::to_vec_pretty(&header).map_err(|e| ShardError::file(path, e.to_string()))?;
    let mut pages = Vec::with_capacity(passes.pages.iter().map(|p| p.texels.len() * 12).sum());
    for t in passes.pages.iter().flat_map(|p| &p.texels) {
        t.iter().for_each(|c| pages.extend_from_slice(&c.to_le_bytes()));
    }
    let mut first = Vec::with_capacity(passes.first.iter().map(|p| p.len() * RECORD).sum());
    passes.first.iter().flatten().for_each(|r| format::put_result(&mut first, r));
    format::write(path, STATE_MAGIC, &json, &[&pages, &first])
}

/// Reads a state file for `atlas`, with pass 0's results when `with_first` (a merge) or
/// without (a shard of the next pass).
pub fn read_state(path: &Path, atlas: &Atlas, with_first: bool) -> Result<State, ShardError> {
    let mut r = Reader::open(path, STATE_MAGIC, "merged state")?;
    let header: StateHeader = parse_header(path, &r.header)?;
    let sizes: Vec<[u32; 2]> = atlas.pages.iter().map(|p| [p.width, p.height]).collect();
    if header.pages != sizes {
        return Err(ShardError::file(path, "its pages do not match this scene's layout"));
    }
    let bad = |m: SectionError| ShardError::file(path, m.to_string());
    let bytes = r.section()?;
    let mut c = Cursor::new(&bytes);
    let mut pages = Vec::with_capacity(atlas.pages.len());
    for p in &atlas.pages {
        let mut lm = Lightmap::new(p.width, p.height, p.filter);
        for t in &mut lm.texels {
            *t = [c.f32().map_err(&bad)?, c.f32().map_err(&bad)?, c.f32().map_err(&bad)?];
        }
        pages.push(lm);
    }
    c.end().map_err(&bad)?;
    let first = if with_first {
        let bytes = r.section()?;
        let mut c = Cursor::new(&bytes);
        let mut first = Vec::with_capacity(atlas.pages.len());
        for p in &atlas.pages {
            let page: Result<Vec<_>, SectionError> =
                (0..p.texel_count()).map(|_| format::get_result(&mut c)).collect();
            first.push(page.map_err(&bad)?);
        }
        c.end().map_err(&bad)?;
        Some(first)
    } else {
        r.skip()?;
        None
    };
    let id = r.finish()?;
    Ok(State { header, id, pages, first })
}
