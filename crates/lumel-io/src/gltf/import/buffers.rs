//! glTF byte sources: the GLB container, buffer URIs, buffer views and accessors.
//! Every range is checked before it is sliced, so bad files give messages, not panics.

use crate::fs::sandbox::Sandbox;
use crate::{Error, Result};
use base64::Engine;
use gltf::accessor::{DataType, Dimensions};
use gltf::buffer::View;
use gltf::Accessor;
use std::path::Path;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
/// Accessors without a buffer view (all zeros, maybe sparse) larger than this are refused.
const MAX_ZERO_ELEMENTS: usize = 1 << 26;

/// Splits a GLB file into its JSON chunk and optional BIN chunk.
pub(super) fn split_glb<'a>(path: &Path, b: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    let bad = |m: String| Error::invalid(path, m);
    if b.len() < 12 {
        return Err(bad(format!("truncated GLB: {} bytes, the header needs 12", b.len())));
    }
    if &b[0..4] != GLB_MAGIC {
        let magic = String::from_utf8_lossy(&b[0..4]);
        return Err(bad(format!("bad GLB magic {magic:?} (expected \"glTF\")")));
    }
    let word = |at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let version = word(4);
    if version != 2 {
        return Err(bad(format!("unsupported GLB version {version} (expected 2)")));
    }
    let total = word(8) as usize;
    if total > b.len() {
        return Err(bad(format!(
            "truncated GLB: header declares {total} bytes but the file has {}",
            b.len()
        )));
    }
    let mut chunks = Vec::new();
    let mut at = 12;
    while at < total {
        if total - at < 8 {
            return Err(bad(format!(
                "truncated GLB: chunk header at byte {at} needs 8 bytes, {} remain",
                total - at
            )));
        }
        let (len, kind) = (word(at) as usize, word(at + 4));
        let start = at + 8;
        if len > total - start {
            return Err(bad(format!(
                "GLB chunk {} at byte {at} declares {len} bytes but only {} remain",
                chunks.len(),
                total - start
            )));
        }
        chunks.push((kind, &b[start..start + len]));
        at = start + len;
    }
    match chunks.first() {
        Some(&(CHUNK_JSON, json)) => {
            let bin = chunks.get(1).filter(|c| c.0 == CHUNK_BIN).map(|c| c.1);
            Ok((json, bin))
        }
        Some(&(kind, _)) => Err(bad(format!("first GLB chunk has type {kind:#010x}, expected JSON"))),
        None => Err(bad("GLB has no JSON chunk".to_string())),
    }
}

/// Decodes `%XX` escapes of a relative URI reference.
pub(crate) fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Reads the bytes a URI names: a base64 `data:` URI or a file relative to `dir`, which must
/// stay inside the sandbox (the scene's folder or an allowed one).
pub(crate) fn read_uri(path: &Path, sandbox: &Sandbox, dir: &Path, uri: &str, what: &str) -> Result<Vec<u8>> {
    let bad = |m: String| Error::invalid(path, format!("{what}: {m}"));
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, data) = rest.split_once(',').ok_or_else(|| bad("data URI has no ','".into()))?;
        if !header.ends_with(";base64") {
            return Err(bad(format!("data URI \"data:{header},…\" is not base64")));
        }
        sandbox.charge(data.len() as u64 / 4 * 3, "data URI").map_err(|e| bad(e.into()))?;
        return base64::engine::general_purpose::STANDARD
            .decode(data.trim())
            .map_err(|e| bad(format!("data URI is not valid base64: {e}")));
    }
    sandbox.read(dir, uri, &percent_decode(uri)).map_err(|e| bad(e.into()))
}

/// Loads every buffer and checks it holds at least its declared `byteLength`.
pub(super) fn load_buffers(
    doc: &gltf::Document,
    path: &Path,
    sandbox: &Sandbox,
    dir: &Path,
    bin: Option<&[u8]>,
) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let (data, source) = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let data = bin.ok_or_else(|| {
                    Error::invalid(path, format!("buffer {i} has no uri and the file has no GLB BIN chunk"))
                })?;
                (data.to_vec(), "GLB BIN chunk".to_string())
            }
            gltf::buffer::Source::Uri(uri) => {
                let data = read_uri(path, sandbox, dir, uri, &format!("buffer {i}"))?;
                let source = if uri.starts_with("data:") { "data URI".into() } else { format!("\"{uri}\"") };
                (data, source)
            }
        };
        if data.len() < buffer.length() {
            return Err(Error::invalid(
                path,
                format!(
                    "buffer {i} ({source}) has {} bytes but declares byteLength {}",
                    data.len(),
                    buffer.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Checks every buffer view lies inside its buffer's declared length.
pub(super) fn check_views(doc: &gltf::Document, path: &Path) -> Result<()> {
    for view in doc.views() {
        let len = view.buffer().length();
        let end = view.offset().checked_add(view.length());
        if end.is_none_or(|end| end > len) {
            return Err(Error::invalid(
                path,
                format!(
                    "buffer view {} spans bytes {}..{} but buffer {} has {len}",
                    view.index(),
                    view.offset(),
                    view.offset() as u128 + view.length() as u128,
                    view.buffer().index()
                ),
            ));
        }
    }
    Ok(())
}

/// The bytes of a (checked) buffer view.
pub(super) fn view_bytes<'b>(buffers: &'b [Vec<u8>], view: &View) -> &'b [u8] {
    &buffers[view.buffer().index()][view.offset()..view.offset() + view.length()]
}

/// Reads accessors with byte-range checks. `label` names the use,
/// e.g. `POSITION of mesh "wall" primitive 0`.
pub(super) struct Accessors<'a> {
    pub path: &'a Path,
    pub buffers: &'a [Vec<u8>],
    pub sandbox: &'a Sandbox,
}

impl Accessors<'_> {
    fn err(&self, acc: &Accessor, label: &str, m: String) -> Error {
        Error::invalid(self.path, format!("accessor {} ({label}) {m}", acc.index()))
    }

    /// Charges the decoded copy of an accessor to the memory budget before it is allocated.
    fn charge(&self, acc: &Accessor, label: &str, count: usize, size: usize) -> Result<()> {
        let what = format!("accessor {} ({label})", acc.index());
        self.sandbox.charge_elements(count, size, &what).map_err(|m| Error::invalid(self.path, m))
    }

    /// Reads `count` elements of `elem` bytes each from a view, `stride` apart.
    fn elements<'b>(
        &'b self,
        acc: &Accessor,
        label: &str,
        view: &View,
        offset: usize,
        count: usize,
        elem: usize,
    ) -> Result<impl Iterator<Item = &'b [u8]>> {
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(self.err(
                acc,
                label,
                format!("has byteStride {stride} below its element size {elem}"),
            ));
        }
        let end = match count {
            0 => Some(offset),
            n => (n - 1)
                .checked_mul(stride)
                .and_then(|s| s.checked_add(offset))
                .and_then(|s| s.checked_add(elem)),
        };
        let bytes = view_bytes(self.buffers, view);
        match end {
            Some(end) if end <= bytes.len() => {}
            _ => {
                let end = offset as u128 + (count as u128).saturating_sub(1) * stride as u128 + elem as u128;
                return Err(self.err(
                    acc,
                    label,
                    format!(
                        "reads bytes {offset}..{end} but buffer view {} has {}",
                        view.index(),
                        bytes.len()
                    ),
                ));
            }
        }
        Ok((0..count).map(move |i| &bytes[offset + i * stride..offset + i * stride + elem]))
    }

    /// Reads a float attribute of `dims` components (normalised integers converted per spec).
    pub fn floats(&self, acc: &Accessor, label: &str, dims: Dimensions) -> Result<Vec<f32>> {
        if acc.dimensions() != dims {
            return Err(self.err(acc, label, format!("has type {:?}, expected {dims:?}", acc.dimensions())));
        }
        let ty = acc.data_type();
        if ty != DataType::F32 && !acc.normalized() {
            return Err(self.err(
                acc,
                label,
                format!("has non-normalised {ty:?} components, expected floats"),
            ));
        }
        let n = dims.multiplicity();
        let elem = ty.size() * n;
        let mut out = match acc.view() {
            Some(view) => {
                let elements = self.elements(acc, label, &view, acc.offset(), acc.count(), elem)?;
                self.charge(acc, label, acc.count(), 4 * n)?;
                let mut out = vec![0.0f32; acc.count() * n];
                for (i, e) in elements.enumerate() {
                    decode(e, ty, &mut out[i * n..(i + 1) * n]);
                }
                out
            }
            None if acc.count() <= MAX_ZERO_ELEMENTS => {
                self.charge(acc, label, acc.count(), 4 * n)?;
                vec![0.0f32; acc.count() * n]
            }
            None => {
                let m = format!("has no buffer view and an implausible count {}", acc.count());
                return Err(self.err(acc, label, m));
            }
        };
        if let Some(sparse) = acc.sparse() {
            let (iv, vv) = (sparse.indices(), sparse.values());
            let ity = match iv.index_type() {
                gltf::accessor::sparse::IndexType::U8 => DataType::U8,
                gltf::accessor::sparse::IndexType::U16 => DataType::U16,
                gltf::accessor::sparse::IndexType::U32 => DataType::U32,
            };
            let idx: Vec<u32> = self
                .elements(acc, label, &iv.view(), iv.offset(), sparse.count(), ity.size())?
                .map(|e| index_value(e, ity))
                .collect();
            let values = self.elements(acc, label, &vv.view(), vv.offset(), sparse.count(), elem)?;
            for (&k, e) in idx.iter().zip(values) {
                let k = k as usize;
                if k >= acc.count() {
                    return Err(self.err(
                        acc,
                        label,
                        format!("has sparse index {k} out of range of {}", acc.count()),
                    ));
                }
                decode(e, ty, &mut out[k * n..(k + 1) * n]);
            }
        }
        Ok(out)
    }

    /// Reads an index accessor (unsigned scalar).
    pub fn indices(&self, acc: &Accessor, label: &str) -> Result<Vec<u32>> {
        let ty = acc.data_type();
        if acc.dimensions() != Dimensions::Scalar
            || !matches!(ty, DataType::U8 | DataType::U16 | DataType::U32)
        {
            return Err(self.err(
                acc,
                label,
                format!("has type {:?} {ty:?}, expected unsigned scalar indices", acc.dimensions()),
            ));
        }
        if acc.sparse().is_some() {
            return Err(self.err(acc, label, "is sparse, which index accessors cannot be".into()));
        }
        let Some(view) = acc.view() else {
            return Err(self.err(acc, label, "has no buffer view".into()));
        };
        let elements = self.elements(acc, label, &view, acc.offset(), acc.count(), ty.size())?;
        self.charge(acc, label, acc.count(), 4)?;
        Ok(elements.map(|e| index_value(e, ty)).collect())
    }
}

fn index_value(e: &[u8], ty: DataType) -> u32 {
    match ty {
        DataType::U8 => e[0] as u32,
        DataType::U16 => u16::from_le_bytes([e[0], e[1]]) as u32,
        _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
    }
}

/// Decodes one element into floats; integer types are the normalised ones (glTF 3.11).
fn decode(e: &[u8], ty: DataType, out: &mut [f32]) {
    let size = ty.size();
    for (c, o) in e.chunks_exact(size).zip(out.iter_mut()) {
        *o = match ty {
            DataType::F32 => f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
            DataType::U8 => c[0] as f32 / 255.0,
            DataType::I8 => (c[0] as i8 as f32 / 127.0).max(-1.0),
            DataType::U16 => u16::from_le_bytes([c[0], c[1]]) as f32 / 65535.0,
            DataType::I16 => (i16::from_le_bytes([c[0], c[1]]) as f32 / 32767.0).max(-1.0),
            DataType::U32 => u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f32 / u32::MAX as f32,
        };
    }
}
