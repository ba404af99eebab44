//! Lightmap encodings: BC6H in KTX2 (with and without Zstandard), RGBM and the f16 EXR,
//! each against a page shaped like a baked one, with controls that must fail.

mod common;

use common::baked_like_page;
use lumel_io::codec::psnr::{hdr_psnr, to_f16, Psnr};
use lumel_io::{codec::bc6h, codec::hdr, codec::rgbm};
use lumel_scene::{EncodedPage, Lightmap};

fn f16_source(lm: &Lightmap) -> Vec<[f32; 3]> {
    lm.texels.iter().map(|&t| to_f16(t)).collect()
}

fn psnr(source: &[[f32; 3]], decoded: &[[f32; 3]]) -> Psnr {
    hdr_psnr(&[(source, decoded)])
}

#[test]
fn bc6h_ktx2_round_trip_is_within_the_stated_psnr() {
    let lm = baked_like_page();
    let source = f16_source(&lm);
    let dir = tempfile::tempdir().unwrap();
    for zstd in [true, false] {
        let path = dir.path().join(format!("page-{zstd}.ktx2"));
        bc6h::write_ktx2(&path, &lm, zstd).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        // The container as the ktx2 crate reads it: one BC6H level, scheme 2 when zstd.
        let reader = ktx2::Reader::new(&bytes[..]).unwrap();
        let header = reader.header();
        assert_eq!(header.format, Some(ktx2::Format::BC6H_UFLOAT_BLOCK));
        assert_eq!((header.pixel_width, header.pixel_height, header.level_count), (61, 45, 1));
        let scheme = header.supercompression_scheme;
        assert_eq!(scheme, zstd.then_some(ktx2::SupercompressionScheme::Zstandard));
        assert_eq!(scheme.map(|s| s.value()), zstd.then_some(2));
        let blocks = 16 * 12 * 16; // ⌈61/4⌉ × ⌈45/4⌉ blocks of 16 bytes
        assert_eq!(reader.levels().next().unwrap().uncompressed_byte_length, blocks);

        let back = bc6h::read_ktx2(&path).unwrap();
        assert_eq!((back.width, back.height), (61, 45));
        let Some(EncodedPage::Bc6h(b)) = &back.encoded else { panic!("blocks kept") };
        assert_eq!(b.len() as u64, blocks);
        let p = psnr(&source, &back.texels);
        // BC6H keeps about 3 significant bits' worth less than f16 in busy blocks; on this
        // smooth page both figures stay far above what 8-bit encodings reach.
        assert!(p.mpsnr > 45.0, "mPSNR {p:?}");
        assert!(p.peak_psnr > 50.0, "peak PSNR {p:?}");
        assert_eq!(p.texels, 57 * 45);
        // Written again from its own blocks, the page is bit for bit the same file.
        let again = bc6h::encode_ktx2(&back, zstd).unwrap();
        assert_eq!(again, bytes);
    }
    let raw = std::fs::metadata(dir.path().join("page-false.ktx2")).unwrap().len();
    let zstd = std::fs::metadata(dir.path().join("page-true.ktx2")).unwrap().len();
    assert!(zstd < raw, "Zstandard {zstd} B, raw {raw} B");
}

#[test]
fn zeroed_or_shuffled_blocks_are_far_off() {
    let lm = baked_like_page();
    let source = f16_source(&lm);
    let blocks = bc6h::encode_blocks(&lm).unwrap();
    let good = psnr(&source, &bc6h::decode_blocks(61, 45, &blocks));
    // The control: the same measure on a zeroed block stream and on blocks one block off.
    let zeroed = psnr(&source, &bc6h::decode_blocks(61, 45, &vec![0; blocks.len()]));
    let mut shifted = blocks[16..].to_vec();
    shifted.extend_from_slice(&blocks[..16]);
    let off = psnr(&source, &bc6h::decode_blocks(61, 45, &shifted));
    assert!(zeroed.mpsnr < 10.0, "zeroed {zeroed:?}");
    assert!(off.mpsnr < good.mpsnr - 20.0, "shifted {off:?} vs {good:?}");
}

#[test]
fn truncated_or_garbled_ktx2_is_an_error_naming_the_file() {
    let lm = baked_like_page();
    let bytes = bc6h::encode_ktx2(&lm, true).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("truncated.ktx2", bytes[..bytes.len() - 40].to_vec(), "not a valid KTX2 file"),
        ("header.ktx2", bytes[..50].to_vec(), "not a valid KTX2 file"),
        ("magic.ktx2", [b"KTX 11".as_slice(), &bytes[6..]].concat(), "not a valid KTX2 file"),
        ("empty.ktx2", Vec::new(), "not a valid KTX2 file"),
        ("zstd.ktx2", garble_level(&bytes), "not valid Zstandard data"),
        ("format.ktx2", with_format(&bytes, 97), "lumel's lightmap pages are BC6H_UFLOAT_BLOCK"),
    ];
    for (name, data, want) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, data).unwrap();
        let e = bc6h::read_ktx2(&path).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains(want), "{name}: {e}");
    }
    let missing = bc6h::read_ktx2(&dir.path().join("missing.ktx2")).unwrap_err().to_string();
    assert!(missing.contains("missing.ktx2"), "{missing}");
}

/// The file with the bytes of its (one) level overwritten.
fn garble_level(bytes: &[u8]) -> Vec<u8> {
    let reader = ktx2::Reader::new(bytes).unwrap();
    let offset = u64::from_le_bytes(bytes[80..88].try_into().unwrap()) as usize;
    let len = reader.levels().next().unwrap().data.len();
    let mut out = bytes.to_vec();
    out[offset..offset + len].iter_mut().enumerate().for_each(|(i, b)| *b = (i * 37) as u8);
    out
}

/// The file with its header's vkFormat replaced.
fn with_format(bytes: &[u8], vk_format: u32) -> Vec<u8> {
    let mut out = bytes.to_vec();
    out[12..16].copy_from_slice(&vk_format.to_le_bytes());
    out
}

#[test]
fn rgbm_round_trip_and_the_range_it_records() {
    let lm = baked_like_page();
    let source = f16_source(&lm);
    let (rgba, range) = rgbm::encode_rgbm(&lm);
    assert_eq!(range, hdr::page_intensity(&lm));
    assert_eq!(rgba.len(), 61 * 45 * 4);
    let back = rgbm::decode_rgbm(&rgba, range);
    // Each texel within one step of its multiplier: |E − E'| ≤ a·range/255 · (sRGB step).
    for (s, d) in lm.texels.iter().zip(&back) {
        let m = s[0].max(s[1]).max(s[2]);
        for c in 0..3 {
            assert!((s[c] - d[c]).abs() <= 0.01 * m + range / 65025.0, "{s:?} → {d:?}");
        }
    }
    let p = psnr(&source, &back);
    assert!(p.mpsnr > 35.0, "RGBM {p:?}");
    // The brightest texel comes back within a step of 1/255 of the range.
    let peak = back.iter().flatten().copied().fold(0.0f32, f32::max);
    assert!((peak - range).abs() <= range / 255.0, "{peak} vs {range}");
    // The control: decoding RGBM bytes as RGBD (the other alpha convention) is far off.
    let wrong = psnr(&source, &rgbm::decode_rgbd(&rgba, range));
    assert!(wrong.mpsnr < p.mpsnr - 15.0, "{wrong:?} vs {p:?}");
}

#[test]
fn f16_exr_is_the_f16_source_exactly() {
    let lm = baked_like_page();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("half.exr");
    hdr::write_exr_as(&path, &lm, true).unwrap();
    let back = hdr::read_exr(&path).unwrap();
    assert_eq!(back.texels, f16_source(&lm));
    assert_eq!(psnr(&f16_source(&lm), &back.texels).mpsnr, f64::INFINITY);
    let full = hdr::encode_exr(&lm, false).unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < full.len() as u64);
}
