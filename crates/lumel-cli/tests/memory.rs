//! `--max-memory` bounds the bake: a budget below one page's working set fails before the bake
//! with a clear error and no output; a budget between that and the all-at-once peak bakes the
//! pages in groups, with the same bytes as an unbounded bake and a peak RSS under the budget.
//! And the generated city renders with one draw call per (material, page) batch.

use std::path::Path;
use std::process::{Command, Output};

/// A small generated city: about 0.4 M texels on some 30 pages of at most 128².
const CITY: [&str; 6] = ["builtin:city-10k", "--texel-size", "2", "--max-page-size", "128", "--paper-bake"];

fn lumel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap()
}

/// `lumel [--max-memory B] bake CITY -o dir/city.glb --json`.
fn bake(dir: &Path, budget: Option<u64>) -> Output {
    let out = dir.join("city.glb");
    let budget = budget.map(|b| b.to_string());
    let mut args: Vec<&str> = budget.iter().flat_map(|b| ["--max-memory", b.as_str()]).collect();
    args.extend(["bake", "-q", "--json", "-o", out.to_str().unwrap()]);
    args.extend(CITY);
    lumel(&args)
}

fn report(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "bake failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn number(r: &serde_json::Value, key: &str) -> u64 {
    r[key].as_u64().unwrap_or_else(|| panic!("no {key} in {r}"))
}

/// Every file of a folder, by name, with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut f: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    f.sort();
    f
}

#[test]
fn budget_groups_pages_with_identical_bytes_or_fails_before_baking() {
    let (free, bounded, small) =
        (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let r = report(&bake(free.path(), None));
    assert_eq!(number(&r, "page_groups"), 1, "the default 4G holds every page at once");
    assert!(number(&r, "pages") >= 16, "{r}");
    let (min, peak) = (number(&r, "model_min_bytes"), number(&r, "model_peak_bytes"));
    assert!(min < peak, "one page in work needs less than all of them: {min} vs {peak}");

    // Room for about a third of the pages' work at a time.
    let budget = min + (peak - min) / 3;
    let g = report(&bake(bounded.path(), Some(budget)));
    let groups = number(&g, "page_groups");
    assert!(groups >= 3, "{groups} page groups under {budget} bytes");
    let rss = number(&g, "peak_rss_bytes");
    assert!(rss > 0 && rss < budget, "peak RSS {rss} over the budget {budget}");
    assert!(number(&g, "model_peak_bytes") <= budget);
    let (a, b) = (files(free.path()), files(bounded.path()));
    assert!(a.len() > 2, "a .glb and its EXR pages: {:?}", a.iter().map(|f| &f.0).collect::<Vec<_>>());
    assert_eq!(a.len(), b.len());
    for ((na, da), (nb, db)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(da == db, "{na} differs between the unbounded and the grouped bake");
    }

    // One byte under what one page needs: an error naming the budget and the need, no output.
    let out = bake(small.path(), Some(min - 1));
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("--max-memory {}", lumel_bake::memory::bytes(min - 1))), "{err}");
    assert!(err.contains(&format!("needs at least {}", lumel_bake::memory::bytes(min))), "{err}");
    assert!(err.contains("largest page") && !err.contains("panicked"), "{err}");
    assert!(files(small.path()).is_empty(), "no output may be left");
}

#[test]
fn generated_city_draws_one_call_per_material_page_batch() {
    let dir = tempfile::tempdir().unwrap();
    let info = lumel(&["info", "--json", CITY[0], CITY[1], CITY[2], CITY[3], CITY[4]]);
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    let info: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let (batches, pages) = (number(&info, "batches"), number(&info, "pages"));
    assert_eq!(batches, pages, "a batch is one (material, page)");
    assert_eq!(number(&info, "materials"), 6);
    let shot = dir.path().join("city.png");
    let mut args = vec!["render", "--size", "64x48", "-o", shot.to_str().unwrap()];
    args.extend(CITY);
    let out = lumel(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains(&format!("{batches} draw calls")), "expected {batches} draw calls: {err}");
    assert!(shot.exists());
}
