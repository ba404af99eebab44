//! The ranges of a manifest's numbers, checked where they are read (`Reader::number`): the
//! error names the line and column, the table and key (`lights[0].intensity`), the value and
//! the range. TOML reads `nan`, `inf` and numbers beyond f32 (`1e39`, read as infinite): none
//! is ever legal.

/// The values a manifest number may take, and the words a message says them in.
#[derive(Clone, Copy)]
pub(super) struct Legal {
    lo: f32,
    hi: f32,
    /// `lo` itself is not legal.
    open: bool,
    /// The legal values in words, as a message says them.
    pub(super) says: &'static str,
}

impl Legal {
    /// `[lo, hi]`, said as `says`.
    pub(super) const fn between(lo: f32, hi: f32, says: &'static str) -> Legal {
        Legal { lo, hi, open: false, says }
    }

    /// Whether `x` is legal.
    pub(super) fn admits(self, x: f32) -> bool {
        x.is_finite() && x <= self.hi && (x > self.lo || (!self.open && x == self.lo))
    }
}

/// Any finite number.
pub(super) const FINITE: Legal = Legal::between(f32::MIN, f32::MAX, "a finite number");
/// A finite number ≥ 0.
pub(super) const NON_NEGATIVE: Legal = Legal::between(0.0, f32::MAX, "a finite number ≥ 0");
/// A finite number > 0.
pub(super) const POSITIVE: Legal = Legal { lo: 0.0, hi: f32::MAX, open: true, says: "a finite number > 0" };
/// A number in [0, 1].
pub(super) const UNIT: Legal = Legal::between(0.0, 1.0, "in [0, 1]");
