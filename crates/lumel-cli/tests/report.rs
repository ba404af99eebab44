//! `lumel bake --report DIR`: the page, its images, chart ids, densities and timings.

use lumel_atlas::{AtlasSettings, ChartSettings};
use std::collections::{BTreeSet, HashMap};
use std::path::Path;
use std::process::Command;

/// World units per texel of the test bakes (the box is 0.55 m: about 6 000 texels).
const TEXEL: &str = "0.02";

fn lumel(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// A cheap bake of the Cornell box (one sample a texel) with `--report` and `extra`; the
/// parsed `report.json`.
fn bake_with_report(dir: &Path, report: &Path, extra: &[&str]) -> serde_json::Value {
    let out = dir.join("cornell.glb");
    let mut args = vec!["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "--report"];
    args.push(report.to_str().unwrap());
    args.extend(["--samples", "1", "--indirect-samples", "1", "--threads", "2", "-q"]);
    args.extend(extra);
    let (ok, err) = lumel(&args);
    assert!(ok, "bake failed: {err}");
    assert!(out.exists());
    let json = std::fs::read_to_string(report.join("report.json")).unwrap();
    serde_json::from_str(&json).unwrap()
}

/// The image files `index.html` names, in order.
fn images_named(html: &str) -> Vec<String> {
    html.split("src=\"").skip(1).map(|s| s[..s.find('"').unwrap()].to_string()).collect()
}

/// No staging folder or file may be left beside or inside the report.
fn assert_no_staging_left(dirs: &[&Path]) {
    for d in dirs {
        let names: Vec<String> =
            std::fs::read_dir(d).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into()).collect();
        assert!(!names.iter().any(|n| n.ends_with(".tmp")), "staging left in {}: {names:?}", d.display());
    }
}

#[test]
fn report_of_a_chart_bake() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    let doc = bake_with_report(dir.path(), &report, &["--texel-size", TEXEL, "--bounces", "1"]);
    assert_no_staging_left(&[dir.path(), &report]);

    // The page names every page image, and each exists.
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(!html.contains("<script") && !html.contains("http"), "self-contained, no script");
    let named = images_named(&html);
    let pages = doc["pages"].as_array().unwrap();
    assert!(!pages.is_empty());
    assert_eq!(named.len(), 3 * pages.len(), "baked, charts and density per page: {named:?}");
    for n in &named {
        assert!(report.join(n).is_file(), "{n} is named but missing");
    }
    for p in pages {
        for k in ["outlines_image", "charts_image", "density_image"] {
            assert!(named.contains(&p[k].as_str().unwrap().to_string()), "{k} of {p} not in the page");
        }
        let plain = p["image"].as_str().unwrap();
        assert!(html.contains(&format!("href=\"{plain}\"")) && report.join(plain).is_file(), "{plain}");
    }
    // Every flag is listed, with its value.
    for flag in ["--texel-size", "--bounces", "--samples", "--atlas", "--max-page-size", "--threads", "--sky"]
    {
        assert!(doc["settings"][flag].is_string(), "{flag} missing from the settings");
        assert!(html.contains(&format!("<code>{flag}</code>")), "{flag} missing from the page");
    }
    assert_eq!(doc["settings"]["--texel-size"], "0.02");
    assert_eq!(doc["settings"]["--bounces"], "1");

    // The same layout as the CLI's: the chart image's colours are the atlas's charts.
    let scene = lumel_io::load("builtin:cornell").unwrap();
    let settings = ChartSettings { texel_size: Some(TEXEL.parse().unwrap()), ..Default::default() };
    let atlas = lumel_atlas::layout(&scene, &AtlasSettings::Charts(settings)).unwrap();
    assert_eq!(atlas.pages.len(), pages.len());
    assert_eq!(doc["charts"].as_u64().unwrap() as usize, atlas.charts);
    let mut charts_total = 0;
    for (i, (page, p)) in atlas.pages.iter().zip(pages).enumerate() {
        let img = image::open(report.join(p["charts_image"].as_str().unwrap())).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), (page.width, page.height));
        // Colour ↔ chart id is one to one over the owned texels.
        let (mut chart_of, mut colour_of) = (HashMap::new(), HashMap::new());
        for y in 0..page.height {
            for x in 0..page.width {
                let c = img.get_pixel(x, y).0;
                let Some(t) = page.owner(x, y) else {
                    assert_eq!(c, [0, 0, 0], "page {i} texel {x},{y} has no owner");
                    continue;
                };
                let id = page.chart(t);
                assert_eq!(*chart_of.entry(c).or_insert(id), id, "page {i}: colour {c:?} on two charts");
                assert_eq!(*colour_of.entry(id).or_insert(c), c, "page {i}: chart {id} in two colours");
            }
        }
        let ids: BTreeSet<u32> = (0..page.footprints.len() as u32).map(|t| page.chart(t)).collect();
        assert_eq!(colour_of.len(), ids.len(), "page {i}: every chart owns texels");
        assert_eq!(p["charts"].as_u64().unwrap() as usize, ids.len());
        charts_total += ids.len();
        assert_outlines_follow_the_charts(page, &report.join(p["outlines_image"].as_str().unwrap()), true);
    }
    assert_eq!(charts_total, atlas.charts);

    // The box's charts are planar: every triangle gets the texel size asked for.
    for p in pages {
        let d = &p["density"];
        assert_eq!(d["against"], "target");
        for k in ["min", "median", "max"] {
            let v = d[k].as_f64().unwrap();
            assert!((v - 1.0).abs() < 1e-3, "density {k} {v} (tolerance 1e-3)");
        }
        let img = image::open(report.join(p["density_image"].as_str().unwrap())).unwrap().to_rgb8();
        assert!(img.pixels().any(|px| px.0 == [247, 247, 247]), "ratio 1 is white");
    }

    // The stages, measured one after the other, fit in the total.
    let stages = doc["stages"].as_array().unwrap();
    let names: Vec<&str> = stages.iter().map(|s| s["name"].as_str().unwrap()).collect();
    for want in
        ["load", "layout", "BVH build", "bounce 1", "denoise", "seam stitching", "report images", "export"]
    {
        assert!(names.contains(&want), "stage {want} missing: {names:?}");
    }
    assert!(names.iter().any(|n| n.starts_with("direct light")), "{names:?}");
    let sum: f64 = stages.iter().map(|s| s["seconds"].as_f64().unwrap()).sum();
    let total = doc["total_seconds"].as_f64().unwrap();
    assert!(stages.iter().all(|s| s["seconds"].as_f64().unwrap() >= 0.0));
    assert!(sum <= total, "stages {sum} s > total {total} s");
    assert_eq!(doc["bake"]["pages"].as_u64().unwrap() as usize, pages.len());
    assert!(doc["bake"]["rays"].as_u64().unwrap() > 0);
}

/// The outlined page is the page scaled up by a whole factor, every chart is outlined, and
/// every yellow pixel lies near a chart's texels. With `at_boundaries`, where charts meet or
/// end: its texel's 5×5 neighbourhood has two owners, charts or none (a chart owns the texels
/// its edges touch, one beyond the outline). Not so on a grid page, whose cells' texels all
/// belong to the cell's triangle.
fn assert_outlines_follow_the_charts(page: &lumel_atlas::Page, path: &Path, at_boundaries: bool) {
    let img = image::open(path).unwrap().to_rgb8();
    let scale = (1024 / page.width.max(page.height)).max(1);
    assert_eq!(img.dimensions(), (page.width * scale, page.height * scale), "{}", path.display());
    let chart = |x: i64, y: i64| {
        let inside = x >= 0 && y >= 0 && x < page.width as i64 && y < page.height as i64;
        inside.then(|| page.owner(x as u32, y as u32).map(|t| page.chart(t))).flatten()
    };
    let mut outlined = BTreeSet::new();
    let mut yellow = 0;
    for (x, y, px) in img.enumerate_pixels() {
        if px.0 != lumel_atlas::chart_outline::OUTLINE {
            continue;
        }
        yellow += 1;
        let (tx, ty) = ((x / scale) as i64, (y / scale) as i64);
        let near: BTreeSet<Option<u32>> = (-2..=2)
            .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
            .map(|(dx, dy)| chart(tx + dx, ty + dy))
            .collect();
        let ok = if at_boundaries { near.len() >= 2 } else { near.iter().any(Option::is_some) };
        assert!(ok, "{}: outline pixel {x},{y} inside one chart or none", path.display());
        outlined.extend(near.into_iter().flatten());
    }
    let ids: BTreeSet<u32> = (0..page.footprints.len() as u32).map(|t| page.chart(t)).collect();
    assert!(
        yellow > 0 && outlined == ids,
        "{}: {} of {} charts outlined",
        path.display(),
        outlined.len(),
        ids.len()
    );
}

#[test]
fn report_into_an_existing_folder_of_a_grid_bake() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    std::fs::create_dir(&report).unwrap();
    std::fs::write(report.join("notes.txt"), "mine").unwrap();
    let doc = bake_with_report(dir.path(), &report, &["--atlas", "grid", "--bounces", "0", "--no-denoise"]);
    assert_no_staging_left(&[dir.path(), &report]);
    assert_eq!(std::fs::read_to_string(report.join("notes.txt")).unwrap(), "mine", "other files kept");
    let scene = lumel_io::load("builtin:cornell").unwrap();
    let atlas = lumel_atlas::layout(&scene, &AtlasSettings::Grid(Default::default())).unwrap();
    for (page, p) in atlas.pages.iter().zip(doc["pages"].as_array().unwrap()) {
        // G.L: one chart per triangle, and no target texel size.
        assert_eq!(p["charts"].as_u64().unwrap() as usize, page.footprints.len());
        assert_eq!(p["density"]["against"], "page median");
        let img = image::open(report.join(p["charts_image"].as_str().unwrap())).unwrap().to_rgb8();
        let colours: BTreeSet<[u8; 3]> = img.pixels().map(|c| c.0).filter(|c| *c != [0, 0, 0]).collect();
        assert_eq!(colours.len(), page.footprints.len());
        assert_outlines_follow_the_charts(page, &report.join(p["outlines_image"].as_str().unwrap()), false);
    }
    let names: Vec<&str> =
        doc["stages"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert!(!names.contains(&"denoise") && !names.iter().any(|n| n.starts_with("bounce")), "{names:?}");
}

#[test]
fn a_bad_report_location_is_refused_before_baking() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let missing = dir.path().join("no-such-folder").join("report");
    for (report, says) in [(&missing, "does not exist"), (&file, "is a file")] {
        let args = ["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "-q", "--report"];
        let (ok, err) = lumel(&[&args[..], &[report.to_str().unwrap()]].concat());
        assert!(!ok, "--report {} should fail", report.display());
        assert!(err.contains("--report") && err.contains(says), "{err}");
        assert!(err.contains(&report.display().to_string()), "names the location: {err}");
        assert!(!out.exists(), "nothing baked nor written");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(left.len(), 1, "no partial output: {left:?}");
}
