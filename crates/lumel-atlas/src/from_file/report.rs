//! What the check of a file's lightmap UV (TEXCOORD_1) found, mesh by mesh.

use std::fmt;

/// Examples kept per problem.
pub const EXAMPLES: usize = 5;

/// A kind of problem with an authored lightmap UV. All are errors but `TightPadding`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ProblemKind {
    /// No TEXCOORD_1, or not one per vertex.
    Missing,
    /// A UV is NaN or infinite.
    NotFinite,
    /// A UV lies outside [0, 1].
    OutOfRange,
    /// A triangle with area in 3D has none in UV.
    ZeroArea,
    /// Two triangles cover the same texel centre (shared edges do not count).
    Overlap,
    /// Two islands want the same texel for their bilinear taps (a warning: light may bleed).
    TightPadding,
}

impl ProblemKind {
    /// Whether the problem refuses the UVs (all but [`ProblemKind::TightPadding`]).
    pub fn is_error(self) -> bool {
        self != ProblemKind::TightPadding
    }
}

/// One problem of one mesh: how many, and a few triangle indices of the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// What is wrong.
    pub kind: ProblemKind,
    /// Triangles; overlap: triangle pairs; padding: texels; missing: TEXCOORD_1 entries.
    pub count: usize,
    /// Up to [`EXAMPLES`] triangles of the mesh.
    pub examples: Vec<u32>,
    /// Overlap: the triangle each example overlaps; empty otherwise.
    pub partners: Vec<u32>,
}

/// The check of one input mesh.
#[derive(Clone, Debug, Default)]
pub struct MeshCheck {
    /// The mesh's name.
    pub mesh: String,
    /// Its vertex count.
    pub vertices: usize,
    /// Its triangle count.
    pub triangles: usize,
    /// UV-connected components of TEXCOORD_1 (0 when not checked).
    pub islands: usize,
    /// The page size it was checked at; `None` when the basic checks failed.
    pub page: Option<(u32, u32)>,
    /// Shares its page with other meshes of its material.
    pub shared: bool,
    /// What the check found, by kind; empty when the UVs are fine.
    pub problems: Vec<Problem>,
}

/// The check of a scene's TEXCOORD_1, kept on the [`crate::Atlas`] in from-file mode.
#[derive(Clone, Debug, Default)]
pub struct Uv2Report {
    /// The file the UVs came from (or the scene's name).
    pub source: String,
    /// One check per input mesh, in scene order.
    pub meshes: Vec<MeshCheck>,
    /// Pages the file's UVs need.
    pub pages: usize,
    /// The UVs were refused and the scene laid out by a generated layout instead.
    pub fell_back: bool,
}

impl Uv2Report {
    /// Problems that refuse the UVs, over all meshes.
    pub fn errors(&self) -> usize {
        self.problems().filter(|(_, p)| p.kind.is_error()).count()
    }

    /// Problems that only warn ([`ProblemKind::TightPadding`]), over all meshes.
    pub fn warnings(&self) -> usize {
        self.problems().filter(|(_, p)| !p.kind.is_error()).count()
    }

    fn problems(&self) -> impl Iterator<Item = (&MeshCheck, &Problem)> {
        self.meshes.iter().flat_map(|m| m.problems.iter().map(move |p| (m, p)))
    }

    /// The problem of this kind of the mesh of this name, if any.
    pub fn problem(&self, mesh: &str, kind: ProblemKind) -> Option<&Problem> {
        self.problems().find(|(m, p)| m.mesh == mesh && p.kind == kind).map(|(_, p)| p)
    }

    /// One line per problem: "mesh 'X': …", errors first.
    pub fn lines(&self) -> Vec<String> {
        let mut out: Vec<(bool, String)> = self
            .problems()
            .map(|(m, p)| (!p.kind.is_error(), format!("mesh '{}': {}", m.mesh, describe(m, p))))
            .collect();
        out.sort_by_key(|(warning, _)| *warning);
        out.into_iter().map(|(_, l)| l).collect()
    }

    /// One line for `lumel info`.
    pub fn summary(&self) -> String {
        let (e, w) = (plural(self.errors(), "error"), plural(self.warnings(), "warning"));
        let meshes = plural(self.meshes.len(), "mesh");
        if self.fell_back {
            format!("{meshes}, {e}, {w}: refused, generated layout used")
        } else {
            format!("{meshes} on {}, {e}, {w}: used", plural(self.pages, "page"))
        }
    }

    /// Every mesh's errors, `; `-joined: the first 8, and how many more there are.
    pub fn errors_text(&self) -> String {
        let errors: Vec<String> = self
            .problems()
            .filter(|(_, p)| p.kind.is_error())
            .map(|(m, p)| format!("mesh '{}': {}", m.mesh, describe(m, p)))
            .collect();
        first(errors, 8)
    }

    /// What the user should be told on stderr even when the layout went ahead.
    pub fn warning_lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.fell_back {
            out.push(format!(
                "{}: TEXCOORD_1 is not a usable lightmap UV ({}); laid out with a generated UV2 instead",
                self.source,
                first(self.lines(), 3)
            ));
        } else {
            for (m, p) in self.problems().filter(|(_, p)| !p.kind.is_error()) {
                out.push(format!("{}: mesh '{}': {}", self.source, m.mesh, describe(m, p)));
            }
        }
        out
    }
}

/// The error: every mesh's errors, and what to do.
impl fmt::Display for Uv2Report {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{}: TEXCOORD_1 cannot be used as the lightmap UV (AtlasSettings::FromFile): {}; fix the \
             UVs (e.g. Blender's Lightmap Pack), or fall back to a generated layout \
             (OnInvalid::Fallback) or generate one (AtlasSettings::Charts)",
            self.source,
            self.errors_text()
        )
    }
}

/// The first `n` lines joined, and how many more there are.
fn first(lines: Vec<String>, n: usize) -> String {
    let more = lines.len().saturating_sub(n);
    let mut text = lines.into_iter().take(n).collect::<Vec<_>>().join("; ");
    if more > 0 {
        text += &format!("; and {more} more");
    }
    text
}

fn describe(m: &MeshCheck, p: &Problem) -> String {
    let list = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
    let eg = if p.examples.is_empty() {
        String::new()
    } else {
        format!(" (e.g. triangles {})", list(&p.examples))
    };
    let at = m.page.map_or(String::new(), |(w, h)| format!(" at {w}x{h}"));
    match p.kind {
        ProblemKind::Missing if p.count == 0 => "has no TEXCOORD_1".into(),
        ProblemKind::Missing => format!("TEXCOORD_1 has {} entries for {} vertices", p.count, m.vertices),
        ProblemKind::NotFinite => format!("{} with NaN or infinite UVs{eg}", plural(p.count, "triangle")),
        ProblemKind::OutOfRange => format!("{} with UVs outside [0,1]{eg}", plural(p.count, "triangle")),
        ProblemKind::ZeroArea => {
            format!("{} with zero area in UV but not in 3D{eg}", plural(p.count, "triangle"))
        }
        ProblemKind::Overlap => {
            let pairs: Vec<String> =
                p.examples.iter().zip(&p.partners).map(|(a, b)| format!("{a} and {b}")).collect();
            let n = plural(p.count, "triangle pair");
            format!("{n} overlapping in UV{at} (e.g. triangles {})", pairs.join(", "))
        }
        ProblemKind::TightPadding => format!(
            "UV islands closer than bilinear filtering needs{at} (about 2 texels): {} \
             wanted by two islands, light may bleed between them{}",
            plural(p.count, "texel"),
            if p.examples.is_empty() {
                String::new()
            } else {
                format!(" (e.g. near triangles {})", list(&p.examples))
            }
        ),
    }
}

/// "1 mesh", "2 meshes".
fn plural(n: usize, word: &str) -> String {
    match (n, word.ends_with('h')) {
        (1, _) => format!("1 {word}"),
        (_, true) => format!("{n} {word}es"),
        _ => format!("{n} {word}s"),
    }
}
