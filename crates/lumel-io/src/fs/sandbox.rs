//! What a scene file may reach while it loads: files under its own folder or a folder the user
//! allows, and no more memory than a budget. Every URI a loader follows (glTF buffers, images,
//! lumel's extras, OBJ `mtllib` and `map_*`, manifest textures) resolves here, and every
//! allocation sized by a declared count is charged here first.

use image::DynamicImage;
use std::cell::Cell;
use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

/// The default [`LoadOptions::max_memory`]: 4 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// How far a scene load may reach.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// Folders besides the scene's own that its URIs may reach.
    pub allow_dirs: Vec<PathBuf>,
    /// Bytes the loader may hold for the scene's data: files read, decoded images, vertex
    /// arrays.
    pub max_memory: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { allow_dirs: Vec::new(), max_memory: DEFAULT_MAX_MEMORY }
    }
}

/// A text that is not a byte count ([`parse_size`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParseSizeError {
    /// The unit letter is not K, M, G or T.
    #[error("\"{text}\": unknown unit '{unit}' (expected K, M, G or T)")]
    UnknownUnit {
        /// The text parsed.
        text: String,
        /// Its unit letter.
        unit: char,
    },
    /// No whole number before the unit.
    #[error("\"{0}\" is not a byte count such as 512M or 4G")]
    NotACount(String),
    /// Zero bytes, or more than a `u64` holds.
    #[error("\"{0}\" is not a byte count above 0")]
    OutOfRange(String),
}

/// Parses a byte count: `1048576`, `512K`, `512M`, `4G`, `1T` (powers of 1024; a trailing
/// `B` or `iB` is allowed, e.g. `4GiB`).
pub fn parse_size(s: &str) -> Result<u64, ParseSizeError> {
    let t = s.trim();
    let t = t.strip_suffix("iB").or_else(|| t.strip_suffix('B')).unwrap_or(t);
    let (digits, shift) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                _ => return Err(ParseSizeError::UnknownUnit { text: s.to_string(), unit: c }),
            };
            (&t[..i], shift)
        }
        _ => (t, 0),
    };
    let n: u64 = digits.trim().parse().map_err(|_| ParseSizeError::NotACount(s.to_string()))?;
    n.checked_mul(1 << shift).filter(|&b| b > 0).ok_or_else(|| ParseSizeError::OutOfRange(s.to_string()))
}

/// Human-readable bytes for messages.
pub(crate) fn bytes_text(b: u64) -> String {
    match b {
        b if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64),
        b => format!("{b} bytes"),
    }
}

/// Files a scene loaded from memory may name instead of files on disk: relative names
/// (`textures/brick.png`) and their bytes, all in one virtual folder, the scene's.
#[derive(Clone, Debug, Default)]
pub struct MemoryFiles {
    files: HashMap<PathBuf, Vec<u8>>,
}

impl MemoryFiles {
    /// An empty folder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the file `name`, relative to the virtual folder.
    pub fn insert(&mut self, name: &str, bytes: Vec<u8>) {
        self.files.insert(lexical(Path::new(""), Path::new(name)), bytes);
    }
}

/// Where a sandbox's files come from.
enum Files {
    /// The file system, under these canonical folders.
    Disk(Vec<PathBuf>),
    /// A virtual folder: nothing on disk is touched.
    Memory(MemoryFiles),
}

/// Why a load's sandbox refused a reference or an allocation, or could not read or decode a
/// file. The message names the reference as the scene spells it; the caller names the scene.
#[derive(Debug, thiserror::Error)]
pub enum Refusal {
    /// The scene file's own folder cannot be opened.
    #[error("cannot open the scene's folder {}: {error}", dir.display())]
    SceneFolder {
        /// The folder.
        dir: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A folder of [`LoadOptions::allow_dirs`] cannot be opened.
    #[error("allowed folder {} (LoadOptions::allow_dirs): {error}", dir.display())]
    AllowedFolder {
        /// The folder.
        dir: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A `file:` URI.
    #[error("\"{uri}\": file: URIs are refused; name files relative to the scene")]
    FileUri {
        /// The reference.
        uri: String,
    },
    /// An `http:`, `ftp:` or other network URI.
    #[error("\"{uri}\": network URIs are refused (lumel reads local files only)")]
    NetworkUri {
        /// The reference.
        uri: String,
    },
    /// Another URI scheme.
    #[error("\"{uri}\": unsupported URI scheme \"{scheme}\"")]
    Scheme {
        /// The reference.
        uri: String,
        /// Its scheme.
        scheme: String,
    },
    /// An absolute path.
    #[error("\"{uri}\" is an absolute path; scene files may only name files relative to the scene")]
    Absolute {
        /// The reference.
        uri: String,
    },
    /// A path whose `..` leaves the allowed folders.
    #[error("\"{uri}\" leaves the scene's folder; refused (allow a folder with LoadOptions::allow_dirs)")]
    Leaves {
        /// The reference.
        uri: String,
    },
    /// A path that leaves the allowed folders through a symbolic link.
    #[error("\"{uri}\" leads out of the scene's folder through a symbolic link; refused (allow a folder with LoadOptions::allow_dirs)")]
    Symlink {
        /// The reference.
        uri: String,
    },
    /// Not a regular file (a folder, a device).
    #[error("\"{uri}\" is not a regular file")]
    NotAFile {
        /// The reference.
        uri: String,
    },
    /// No such file in a virtual folder.
    #[error("cannot read \"{uri}\": no such file")]
    Missing {
        /// The reference.
        uri: String,
    },
    /// The operating system refused the read.
    #[error("cannot read \"{uri}\": {error}")]
    Read {
        /// The reference.
        uri: String,
        /// Why.
        error: std::io::Error,
    },
    /// More memory than [`LoadOptions::max_memory`] allows.
    #[error("{what} would take the scene past its memory budget of {} (LoadOptions::max_memory; {} used so far)", bytes_text(*max), bytes_text(*used))]
    OverBudget {
        /// What asked for it.
        what: String,
        /// The budget, bytes.
        max: u64,
        /// Used before this request, bytes.
        used: u64,
    },
    /// An image whose header or size is unreadable.
    #[error("cannot decode: {0}")]
    Decode(String),
    /// A decoder failed or panicked on the file (its message).
    #[error("{0}")]
    Decoder(String),
}

impl From<Refusal> for String {
    fn from(r: Refusal) -> String {
        r.to_string()
    }
}

/// The folders one load may read from and the memory it has used.
pub(crate) struct Sandbox {
    files: Files,
    max: u64,
    used: Cell<u64>,
}

impl Sandbox {
    /// The sandbox of the scene file `scene`: its folder and the allowed ones.
    pub fn new(scene: &Path, opts: &LoadOptions) -> Result<Self, Refusal> {
        let dir = match scene.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut roots = vec![std::fs::canonicalize(dir)
            .map_err(|error| Refusal::SceneFolder { dir: dir.to_path_buf(), error })?];
        for d in &opts.allow_dirs {
            let c =
                std::fs::canonicalize(d).map_err(|error| Refusal::AllowedFolder { dir: d.clone(), error })?;
            roots.push(c);
        }
        Ok(Sandbox { files: Files::Disk(roots), max: opts.max_memory, used: Cell::new(0) })
    }

    /// A budget with no folders: for decoding bytes the caller read itself.
    pub fn budget_only(max: u64) -> Self {
        Self::in_memory(MemoryFiles::default(), max)
    }

    /// A sandbox over a virtual folder, for scenes loaded from memory.
    pub fn in_memory(files: MemoryFiles, max: u64) -> Self {
        Sandbox { files: Files::Memory(files), max, used: Cell::new(0) }
    }

    /// Whether `path`, named by the user rather than by a scene file (a manifest's `scene`),
    /// is a file; the virtual folder's own for a sandbox in memory.
    pub fn user_file_exists(&self, path: &Path) -> bool {
        match &self.files {
            Files::Disk(_) => path.is_file(),
            Files::Memory(m) => m.files.contains_key(&lexical(Path::new(""), path)),
        }
    }

    /// The real path of `name` (a relative reference, already percent-decoded) seen from
    /// `base`, if it stays inside the sandbox and is a regular file. `uri` is the reference as
    /// the file spells it, for messages.
    pub fn resolve(&self, base: &Path, uri: &str, name: &str) -> Result<PathBuf, Refusal> {
        if let Some(scheme) = uri_scheme(uri) {
            let uri = uri.to_string();
            return Err(match scheme.to_ascii_lowercase().as_str() {
                "file" => Refusal::FileUri { uri },
                "http" | "https" | "ftp" | "ftps" | "ws" | "wss" | "sftp" | "smb" => {
                    Refusal::NetworkUri { uri }
                }
                _ => Refusal::Scheme { uri, scheme: scheme.to_string() },
            });
        }
        let p = Path::new(name);
        if p.has_root() || name.starts_with(['/', '\\']) || has_drive(name) {
            return Err(Refusal::Absolute { uri: uri.to_string() });
        }
        let leaves = || Refusal::Leaves { uri: uri.to_string() };
        let roots = match &self.files {
            Files::Disk(roots) => roots,
            Files::Memory(m) => {
                // The virtual folder is the root: a `..` above it leaves it.
                let depth = |p: &Path| p.components().filter(|c| matches!(c, Component::Normal(_))).count();
                let mut level = depth(base) as isize;
                for c in p.components() {
                    match c {
                        Component::ParentDir => level -= 1,
                        Component::Normal(_) => level += 1,
                        _ => {}
                    }
                    if level < 0 {
                        return Err(leaves());
                    }
                }
                let key = lexical(base, p);
                return match m.files.contains_key(&key) {
                    true => Ok(key),
                    false => Err(Refusal::Missing { uri: uri.to_string() }),
                };
            }
        };
        // Refuse a lexical escape before touching the file system, so nothing outside is probed.
        // An empty base (a scene named without a folder) is the working folder.
        let base = if base.as_os_str().is_empty() { Path::new(".") } else { base };
        let read = |error| Refusal::Read { uri: uri.to_string(), error };
        let base = std::fs::canonicalize(base).map_err(read)?;
        let lexical = lexical(&base, p);
        if !inside(roots, &lexical) {
            return Err(leaves());
        }
        let real = std::fs::canonicalize(&lexical).map_err(read)?;
        if !inside(roots, &real) {
            return Err(Refusal::Symlink { uri: uri.to_string() });
        }
        if !real.is_file() {
            return Err(Refusal::NotAFile { uri: uri.to_string() });
        }
        Ok(real)
    }

    /// Reads the file a reference names, charging its size to the budget first.
    pub fn read(&self, base: &Path, uri: &str, name: &str) -> Result<Vec<u8>, Refusal> {
        let real = self.resolve(base, uri, name)?;
        self.read_resolved(&real, uri)
    }

    /// Reads a file [`Sandbox::resolve`] returned, charging its size first.
    pub fn read_resolved(&self, real: &Path, uri: &str) -> Result<Vec<u8>, Refusal> {
        let memory = match &self.files {
            Files::Disk(_) => None,
            Files::Memory(m) => {
                Some(m.files.get(real).ok_or_else(|| Refusal::Missing { uri: uri.to_string() })?)
            }
        };
        let len = match memory {
            Some(bytes) => bytes.len() as u64,
            None => {
                std::fs::metadata(real).map_err(|error| Refusal::Read { uri: uri.to_string(), error })?.len()
            }
        };
        self.charge(len, &format!("\"{uri}\" ({})", bytes_text(len)))?;
        match memory {
            Some(bytes) => Ok(bytes.clone()),
            None => std::fs::read(real).map_err(|error| Refusal::Read { uri: uri.to_string(), error }),
        }
    }

    /// Counts `bytes` against the budget; fails, naming `what`, when they do not fit.
    pub fn charge(&self, bytes: u64, what: &str) -> Result<(), Refusal> {
        let used = self.used.get().saturating_add(bytes);
        if used > self.max {
            return Err(Refusal::OverBudget { what: what.to_string(), max: self.max, used: self.used.get() });
        }
        self.used.set(used);
        Ok(())
    }

    /// Charges `count` elements of `size` bytes each.
    pub fn charge_elements(&self, count: usize, size: usize, what: &str) -> Result<(), Refusal> {
        let bytes = (count as u64).saturating_mul(size as u64);
        self.charge(bytes, &format!("{what}: {count} elements of {size} bytes"))
    }

    /// Decodes an image after checking its declared size against the budget; the decoder may
    /// use no more than what is left.
    pub fn decode_image(&self, bytes: &[u8]) -> Result<DynamicImage, Refusal> {
        let reader = || {
            image::ImageReader::new(std::io::Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|e| Refusal::Decode(e.to_string()))
        };
        let (w, h) = reader()?.into_dimensions().map_err(|e| Refusal::Decode(e.to_string()))?;
        let texels = w as u64 * h as u64;
        if texels == 0 {
            return Err(Refusal::Decode(format!("the image is {w}x{h}")));
        }
        self.charge(texels.saturating_mul(4), &format!("a {w}x{h} image"))?;
        let mut limits = image::Limits::default();
        limits.max_alloc = Some(self.max.saturating_sub(self.used.get()).max(1 << 20));
        let mut r = reader()?;
        r.limits(limits);
        guarded("image decoder", || r.decode().map_err(|e| format!("cannot decode: {e}")))
            .map_err(Refusal::Decoder)
    }
}

thread_local! {
    /// How many guarded decoders this thread is inside.
    static GUARDED: Cell<u32> = const { Cell::new(0) };
}

/// Whether this thread is inside a third-party decoder whose panic lumel turns into an error:
/// for a panic hook that must tell such a panic from a real one (the fuzz targets' hook, which
/// otherwise aborts at once, as libFuzzer needs).
pub fn in_guarded_decoder() -> bool {
    GUARDED.with(|g| g.get() > 0)
}

/// Runs a third-party decoder on a file's bytes, a panic inside it turned into an error: a
/// malformed file must not abort the program. (zune-jpeg multiplies some DC coefficients
/// unchecked, which panics where overflow checks are on.) The panic's own message still goes
/// to stderr through the panic hook.
pub(crate) fn guarded<T>(what: &str, decode: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    GUARDED.with(|g| g.set(g.get() + 1));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(decode));
    GUARDED.with(|g| g.set(g.get() - 1));
    match result {
        Ok(result) => result,
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            Err(format!("cannot decode: the {what} failed on this file ({why})"))
        }
    }
}

/// Why bytes could not be decoded into an image or an environment map: the decoder failed,
/// or they would take more than the memory allowed. The message names no file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DecodeError(pub String);

/// Decodes a texture (PNG, JPEG, Radiance HDR: the format from its first bytes) as every
/// scene loader does, holding no more than `max_memory` bytes for it.
pub fn decode_image(bytes: &[u8], max_memory: u64) -> Result<DynamicImage, DecodeError> {
    Sandbox::budget_only(max_memory).decode_image(bytes).map_err(|e| DecodeError(e.to_string()))
}

/// `base` joined with `p`, `..` and `.` folded away without touching the file system.
fn lexical(base: &Path, p: &Path) -> PathBuf {
    let mut out = base.to_path_buf();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::Normal(n) => out.push(n),
            _ => {}
        }
    }
    out
}

fn inside(roots: &[PathBuf], p: &Path) -> bool {
    roots.iter().any(|r| p.starts_with(r))
}

/// The scheme of an absolute URI (`http` of `http://…`); none for a relative reference.
/// One letter before ':' is a drive letter, not a scheme.
fn uri_scheme(uri: &str) -> Option<&str> {
    let (scheme, _) = uri.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    let ok = first.is_ascii_alphabetic()
        && scheme.len() > 1
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'));
    ok.then_some(scheme)
}

/// `C:` or `C:\…`: a Windows drive path.
fn has_drive(name: &str) -> bool {
    let b = name.as_bytes();
    b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':'
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("4G"), Ok(4 << 30));
        assert_eq!(parse_size("512M"), Ok(512 << 20));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size("64k"), Ok(64 << 10));
        assert_eq!(parse_size("1000"), Ok(1000));
        assert!(parse_size("0").is_err());
        assert!(parse_size("4X").is_err());
        assert!(parse_size("lots").is_err());
        assert!(parse_size("99999999999T").is_err());
    }

    #[test]
    fn schemes() {
        assert_eq!(uri_scheme("http://a/b.bin"), Some("http"));
        assert_eq!(uri_scheme("file:///etc/passwd"), Some("file"));
        assert_eq!(uri_scheme("C:/x.png"), None);
        assert_eq!(uri_scheme("textures/a:b.png"), None);
        assert_eq!(uri_scheme("brick.png"), None);
    }
}
