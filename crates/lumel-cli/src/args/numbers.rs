//! The value parsers of the number flags: each refuses a value that is not a number, not
//! finite (`inf`, `nan`, `1e39`) or out of its range, and says the range; clap names the flag
//! (`invalid value 'inf' for '--texel-size <TEXEL_SIZE>': inf is not in [1e-5, 1000] metres`).

/// `s` as a finite f32 in `lo..=hi` (`lo` itself refused when `open`), else a message that
/// says `range`.
fn real(s: &str, lo: f32, hi: f32, open: bool, range: &str) -> Result<f32, String> {
    let x: f32 = s.trim().parse().map_err(|_| format!("\"{s}\" is not a number (expected {range})"))?;
    if x.is_finite() && x <= hi && (x > lo || (!open && x == lo)) {
        Ok(x)
    } else {
        Err(format!("{s} is not {range}"))
    }
}

/// `s` as an integer in `lo..=hi`, else a message that says the range.
fn count(s: &str, lo: u32, hi: u32) -> Result<u32, String> {
    let range =
        if hi == u32::MAX { format!("an integer ≥ {lo}") } else { format!("an integer in [{lo}, {hi}]") };
    match s.trim().parse::<u32>() {
        Ok(n) if (lo..=hi).contains(&n) => Ok(n),
        _ => Err(format!("{s} is not {range}")),
    }
}

/// Any finite number (`--time`).
pub fn finite(s: &str) -> Result<f32, String> {
    real(s, f32::MIN, f32::MAX, false, "a finite number")
}

/// A finite number ≥ 0 (`--sky-intensity`).
pub fn non_negative(s: &str) -> Result<f32, String> {
    real(s, 0.0, f32::MAX, false, "a finite number ≥ 0")
}

/// A finite number > 0 (`--ao-distance`, `--probe-spacing`, `--exposure`).
pub fn positive(s: &str) -> Result<f32, String> {
    real(s, 0.0, f32::MAX, true, "a finite number > 0")
}

/// A number in [0, 1] (`--ao-strength`).
pub fn unit(s: &str) -> Result<f32, String> {
    real(s, 0.0, 1.0, false, "in [0, 1]")
}

/// Metres per texel in [1e-5, 1000], as glTF's `lumel_texel_size` (`--texel-size`).
pub fn texel_size(s: &str) -> Result<f32, String> {
    real(s, 1e-5, 1000.0, false, "in [1e-5, 1000] metres")
}

/// Texels per metre in [0.001, 100000], the inverses of the texel sizes (`--texels-per-metre`).
pub fn texels_per_metre(s: &str) -> Result<f32, String> {
    real(s, 1e-3, 1e5, false, "in [0.001, 100000] texels per metre")
}

/// A vertical field of view in (0, 180) degrees (`--fov`).
pub fn fov(s: &str) -> Result<f32, String> {
    real(s, 0.0, 179.9, true, "in (0, 180) degrees")
}

/// A page side in [16, 16384] texels (`--max-page-size`).
pub fn page_size(s: &str) -> Result<u32, String> {
    count(s, 16, 16_384)
}

/// Samples per texel in [1, 65536] (`--samples`, `--indirect-samples`).
pub fn samples(s: &str) -> Result<u32, String> {
    count(s, 1, 65_536)
}

/// A tile, cell or grid page side in [1, 16384] texels (`--tile-size`, `--cell-texels`,
/// `--atlas-size`).
pub fn texels(s: &str) -> Result<u32, String> {
    count(s, 1, 16_384)
}

/// An integer ≥ 1 (`--max-pages`, `--shard-count`, `--frames`).
pub fn at_least_one(s: &str) -> Result<u32, String> {
    count(s, 1, u32::MAX)
}

/// Supersampling in [1, 64] (`--supersample`).
pub fn supersample(s: &str) -> Result<u32, String> {
    count(s, 1, 64)
}

/// A thread count ≥ 1 (`--threads`).
pub fn threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("{s} is not an integer ≥ 1")),
    }
}

/// Decibels, any finite number (`--min-psnr`).
pub fn decibels(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{s} is not a finite number of dB")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers_refuse_what_is_out_of_range_and_say_the_range() {
        assert_eq!(texel_size("0.02"), Ok(0.02));
        assert_eq!(texel_size("0"), Err("0 is not in [1e-5, 1000] metres".into()));
        assert_eq!(texels_per_metre("inf"), Err("inf is not in [0.001, 100000] texels per metre".into()));
        assert_eq!(non_negative("-1"), Err("-1 is not a finite number ≥ 0".into()));
        assert_eq!(positive("nan"), Err("nan is not a finite number > 0".into()));
        assert_eq!(positive("1e39"), Err("1e39 is not a finite number > 0".into()));
        assert_eq!(finite("x"), Err("\"x\" is not a number (expected a finite number)".into()));
        assert_eq!(page_size("3"), Err("3 is not an integer in [16, 16384]".into()));
        assert_eq!(samples("0"), Err("0 is not an integer in [1, 65536]".into()));
        assert_eq!(threads("0"), Err("0 is not an integer ≥ 1".into()));
        assert_eq!((unit("1"), fov("50"), page_size("2048")), (Ok(1.0), Ok(50.0), Ok(2048)));
    }
}
