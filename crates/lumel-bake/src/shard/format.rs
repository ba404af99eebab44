//! The files of a sharded bake. Both kinds are one container:
//!
//! ```text
//! magic (8 bytes: LUMELPRT a part, LUMELSTA a merged state)
//! u32 LE header length, header (JSON, readable with `head -c`)
//! sections, each: u64 LE length, bytes, SHA-256 of the bytes
//! ```
//!
//! A file's id is the SHA-256 of its magic, header and section hashes, so a reader that skips
//! a section still knows the id. Numbers are little-endian; f32 are stored as their bits, so
//! a texel comes back exactly as it was baked.

use super::error::ShardError;
use super::job::FORMAT;
use crate::integrator::TexelResult;
use glam::{Vec3, Vec4};
use sha2::{Digest, Sha256};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

pub const PART_MAGIC: &[u8; 8] = b"LUMELPRT";
pub const STATE_MAGIC: &[u8; 8] = b"LUMELSTA";
/// Bytes of one [`TexelResult`]: 20 f32, 2 u32, the valid flag.
pub const RECORD: usize = 20 * 4 + 2 * 4 + 1;
/// Headers longer than this are not a lumel file.
const MAX_HEADER: u32 = 64 << 20;

pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Appends one texel result.
pub fn put_result(out: &mut Vec<u8>, r: &TexelResult) {
    let floats = [
        r.irradiance.x,
        r.irradiance.y,
        r.irradiance.z,
        r.variance,
        r.ao,
        r.ao_variance,
        r.direction.x,
        r.direction.y,
        r.direction.z,
        r.direction.w,
        r.normal.x,
        r.normal.y,
        r.normal.z,
        r.runtime.x,
        r.runtime.y,
        r.runtime.z,
        r.shadowmask.x,
        r.shadowmask.y,
        r.shadowmask.z,
        r.shadowmask.w,
    ];
    for f in floats {
        out.extend_from_slice(&f.to_le_bytes());
    }
    out.extend_from_slice(&r.rays.to_le_bytes());
    out.extend_from_slice(&r.samples.to_le_bytes());
    out.push(r.valid as u8);
}

/// Reads what [`put_result`] wrote.
pub fn get_result(c: &mut Cursor) -> Result<TexelResult, SectionError> {
    let b = c.take(RECORD)?;
    let f = |i: usize| f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
    let u = |i: usize| u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
    Ok(TexelResult {
        irradiance: Vec3::new(f(0), f(1), f(2)),
        variance: f(3),
        ao: f(4),
        ao_variance: f(5),
        direction: Vec4::new(f(6), f(7), f(8), f(9)),
        normal: Vec3::new(f(10), f(11), f(12)),
        runtime: Vec3::new(f(13), f(14), f(15)),
        shadowmask: Vec4::new(f(16), f(17), f(18), f(19)),
        rays: u(20),
        samples: u(21),
        valid: match b[88] {
            0 => false,
            1 => true,
            v => return Err(SectionError::BadFlag(v)),
        },
    })
}

/// Why a section of a part or state file cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum SectionError {
    /// Fewer bytes than the section's records need.
    #[error("data ends early (at byte {at} of the section)")]
    EndsEarly {
        /// Where the data ran out.
        at: usize,
    },
    /// More bytes than its records.
    #[error("{bytes} bytes left over at the end of a section")]
    LeftOver {
        /// Bytes not read.
        bytes: usize,
    },
    /// A texel record whose valid flag is neither 0 nor 1.
    #[error("bad texel flag {0}")]
    BadFlag(u8),
}

/// Bounds-checked reading of a section's bytes.
pub struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    pub fn take(&mut self, n: usize) -> Result<&'a [u8], SectionError> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.bytes.len());
        let end = end.ok_or(SectionError::EndsEarly { at: self.at })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    pub fn u8(&mut self) -> Result<u8, SectionError> {
        Ok(self.take(1)?[0])
    }

    pub fn u32(&mut self) -> Result<u32, SectionError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub fn f32(&mut self) -> Result<f32, SectionError> {
        Ok(f32::from_bits(self.u32()?))
    }

    /// Fails unless every byte was read.
    pub fn end(&self) -> Result<(), SectionError> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(SectionError::LeftOver { bytes: self.bytes.len() - self.at })
        }
    }
}

/// Writes a container atomically (temporary file, then rename).
pub fn write(path: &Path, magic: &[u8; 8], header: &[u8], sections: &[&[u8]]) -> Result<String, ShardError> {
    let mut id = Sha256::new();
    id.update(magic);
    id.update(header);
    let hashes: Vec<[u8; 32]> = sections.iter().map(|s| Sha256::digest(s).into()).collect();
    hashes.iter().for_each(|h| id.update(h));
    lumel_io::fs::atomic::write_with(path, |w| {
        w.write_all(magic)?;
        w.write_all(&(header.len() as u32).to_le_bytes())?;
        w.write_all(header)?;
        for (s, h) in sections.iter().zip(&hashes) {
            w.write_all(&(s.len() as u64).to_le_bytes())?;
            w.write_all(s)?;
            w.write_all(h)?;
        }
        Ok(())
    })
    .map_err(|e| ShardError::file(path, format!("cannot write: {e}")))?;
    Ok(hex(&id.finalize()))
}

/// An open container: its header read, its sections ahead.
pub struct Reader {
    path: std::path::PathBuf,
    file: std::io::BufReader<std::fs::File>,
    id: Sha256,
    left: u64,
    pub header: Vec<u8>,
}

impl Reader {
    /// Opens `path` and reads its header; `what` names the kind expected in errors.
    pub fn open(path: &Path, magic: &[u8; 8], what: &str) -> Result<Self, ShardError> {
        let err = |m: String| ShardError::file(path, m);
        let file = std::fs::File::open(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let len = file.metadata().map_err(|e| err(format!("cannot read: {e}")))?.len();
        let mut file = std::io::BufReader::new(file);
        let mut head = [0u8; 12];
        let not = || err(format!("not a lumel {what} file"));
        file.read_exact(&mut head).map_err(|_| not())?;
        if &head[..8] != magic {
            let other = if magic == PART_MAGIC { STATE_MAGIC } else { PART_MAGIC };
            if &head[..8] == other {
                let kind = if other == PART_MAGIC { "a part" } else { "a merged state" };
                return Err(err(format!("is {kind} file, not a lumel {what} file")));
            }
            return Err(not());
        }
        let n = u32::from_le_bytes([head[8], head[9], head[10], head[11]]);
        if n > MAX_HEADER || 12 + n as u64 > len {
            return Err(err(format!("truncated lumel {what} file (header)")));
        }
        let mut header = vec![0; n as usize];
        file.read_exact(&mut header).map_err(|e| err(format!("cannot read: {e}")))?;
        let mut id = Sha256::new();
        id.update(magic);
        id.update(&header);
        let left = len - 12 - n as u64;
        Ok(Self { path: path.to_path_buf(), file, id, left, header })
    }

    fn section_len(&mut self) -> Result<u64, ShardError> {
        let mut b = [0u8; 8];
        let truncated = || ShardError::file(&self.path, "truncated: a section is missing".to_string());
        if self.left < 8 {
            return Err(truncated());
        }
        self.file.read_exact(&mut b).map_err(|_| truncated())?;
        let n = u64::from_le_bytes(b);
        if n.checked_add(40).is_none_or(|total| total > self.left) {
            return Err(ShardError::file(&self.path, "truncated: a section ends early".to_string()));
        }
        self.left -= 40 + n;
        Ok(n)
    }

    /// The next section's bytes, checked against its hash.
    pub fn section(&mut self) -> Result<Vec<u8>, ShardError> {
        let n = self.section_len()?;
        let err = |m: String| ShardError::file(&self.path, m);
        let mut bytes = vec![0; n as usize];
        self.file.read_exact(&mut bytes).map_err(|e| err(format!("cannot read: {e}")))?;
        let mut hash = [0u8; 32];
        self.file.read_exact(&mut hash).map_err(|e| err(format!("cannot read: {e}")))?;
        if <[u8; 32]>::from(Sha256::digest(&bytes)) != hash {
            return Err(err("corrupt: a section does not match its checksum".to_string()));
        }
        self.id.update(hash);
        Ok(bytes)
    }

    /// Skips the next section (its stored hash still counts towards the id).
    pub fn skip(&mut self) -> Result<(), ShardError> {
        let n = self.section_len()?;
        let err = |e: std::io::Error| ShardError::file(&self.path, format!("cannot read: {e}"));
        self.file.seek(SeekFrom::Current(n as i64)).map_err(err)?;
        let mut hash = [0u8; 32];
        self.file.read_exact(&mut hash).map_err(err)?;
        self.id.update(hash);
        Ok(())
    }

    /// The file's id, once every section was read or skipped; fails on trailing bytes.
    pub fn finish(self) -> Result<String, ShardError> {
        if self.left != 0 {
            return Err(ShardError::file(&self.path, format!("{} unexpected bytes at the end", self.left)));
        }
        Ok(hex(&self.id.finalize()))
    }
}

/// Parses a header, checking its format version first.
pub(crate) fn parse_header<T: serde::de::DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
) -> Result<T, ShardError> {
    let value: serde_json::Value =
        serde_json::from_slice(bytes).map_err(|e| ShardError::file(path, format!("bad header: {e}")))?;
    let format = value.get("format").and_then(|f| f.as_u64());
    if format != Some(FORMAT as u64) {
        return Err(ShardError::file(
            path,
            format!(
                "format {} (this lumel reads format {FORMAT})",
                format.map_or("?".into(), |f| f.to_string())
            ),
        ));
    }
    serde_json::from_value(value).map_err(|e| ShardError::file(path, format!("bad header: {e}")))
}
