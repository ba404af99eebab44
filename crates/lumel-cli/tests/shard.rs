//! Sharded bakes through the `lumel` binary: `bake --shard` then `merge` gives the bytes of an
//! unsharded bake; a missing, repeated or foreign part stops the merge cleanly; a killed
//! shard run again alone completes the set.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The Cornell box, small: 29 tiles of 16², two bounces at most, AO and directional pages.
const SETTINGS: &[&str] = &[
    "--texel-size",
    "0.02",
    "--bounces",
    "2",
    "--samples",
    "2",
    "--indirect-samples",
    "4",
    "--ao-distance",
    "0.3",
    "--directional",
    "--tile-size",
    "16",
];

/// One pass, no bounces: a single step.
const DIRECT: &[&str] = &["--texel-size", "0.03", "--bounces", "0", "--samples", "2", "--tile-size", "16"];

fn lumel(dir: &Path, args: &[&str]) -> Output {
    let out =
        Command::new(env!("CARGO_BIN_EXE_lumel")).current_dir(dir).args(args).arg("-q").output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "lumel {args:?} panicked: {err}");
    out
}

fn ok(dir: &Path, args: &[&str]) {
    let out = lumel(dir, args);
    assert!(out.status.success(), "lumel {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// Runs `args` expecting failure; returns stderr.
fn fails(dir: &Path, args: &[&str]) -> String {
    let out = lumel(dir, args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "lumel {args:?} should fail: {err}");
    err
}

fn bake(dir: &Path, scene: &str, settings: &[&str], extra: &[&str]) {
    let mut args = vec!["bake", scene];
    args.extend(settings);
    args.extend(extra);
    ok(dir, &args);
}

/// Every file of a folder, by name, with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    out.sort();
    out
}

fn unsharded(root: &Path, scene: &str, settings: &[&str]) -> Vec<(String, Vec<u8>)> {
    let dir = root.join("single");
    std::fs::create_dir_all(&dir).unwrap();
    bake(&dir, scene, settings, &["-o", "out.glb"]);
    files(&dir)
}

/// Runs the job chain with `n` shards in `work/`, the merged output into `out/`; returns
/// out/'s files.
fn sharded(root: &Path, scene: &str, settings: &[&str], n: u32) -> Vec<(String, Vec<u8>)> {
    let dir = root.join(format!("n{n}"));
    std::fs::create_dir_all(dir.join("out")).unwrap();
    let bounces: u32 =
        settings.iter().position(|a| *a == "--bounces").map_or(2, |i| settings[i + 1].parse().unwrap());
    // Direct light, then the final gather that holds every bounce.
    let last = bounces.min(1);
    for pass in 0..=last {
        let previous = format!("pass{}.lumelstate", pass.max(1) - 1);
        let mut parts = Vec::new();
        for i in 0..n {
            let (shard, part) = (format!("{i}/{n}"), format!("pass{pass}-{i}.lumelpart"));
            let mut extra = vec!["--shard", &shard, "-o", &part];
            if pass > 0 {
                extra.extend(["--previous", &previous]);
            }
            bake(&dir, scene, settings, &extra);
            parts.push(part);
        }
        let out = if pass == last { "out/out.glb".to_string() } else { format!("pass{pass}.lumelstate") };
        let mut args = vec!["merge"];
        args.extend(parts.iter().map(|s| s.as_str()));
        args.extend(["-o", &out]);
        ok(&dir, &args);
    }
    files(&dir.join("out"))
}

fn assert_same(a: &[(String, Vec<u8>)], b: &[(String, Vec<u8>)], what: &str) {
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b), "{what}: the same files");
    for ((name, x), (_, y)) in a.iter().zip(b) {
        assert!(x == y, "{what}: {name} differs ({} vs {} bytes)", x.len(), y.len());
    }
}

#[test]
fn one_three_and_eight_shards_give_the_unsharded_bytes() {
    let root = tempfile::tempdir().unwrap();
    let single = unsharded(root.path(), "builtin:cornell", SETTINGS);
    // The probes are baked from the merged pages: their extension in the .glb and their Bevy
    // volume beside it are the same bytes too.
    assert!(
        single.len() == 10,
        "a .glb, 4 lightmaps, 4 direction pages, 1 irradiance volume: {:?}",
        single.len()
    );
    for n in [1, 3, 8] {
        let merged = sharded(root.path(), "builtin:cornell", SETTINGS, n);
        assert_same(&single, &merged, &format!("{n} shards"));
    }
    // A shard run again writes the same part.
    let dir = root.path().join("n3");
    bake(
        &dir,
        "builtin:cornell",
        SETTINGS,
        &["--shard", "1/3", "--previous", "pass0.lumelstate", "-o", "again"],
    );
    assert!(
        std::fs::read(dir.join("again")).unwrap() == std::fs::read(dir.join("pass1-1.lumelpart")).unwrap()
    );
}

/// The merge's report counts the bounces the indirect cache converged in, as a bake in one
/// process does.
#[test]
fn a_merged_bake_reports_the_bounces_of_an_unsharded_one() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    let json = |args: &[&str]| -> serde_json::Value {
        let out = lumel(dir, args);
        assert!(out.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("lumel {args:?}: {e}"))
    };
    let settings = ["--texel-size", "0.05", "--bounces", "64", "--samples", "1", "--indirect-samples", "2"];
    let single = json(&[&["bake", "builtin:cornell", "-o", "single.glb", "--json"][..], &settings].concat());
    let shard = ["bake", "builtin:cornell", "--shard", "0/1"];
    ok(dir, &[&shard[..], &["--pass", "0", "-o", "p0.lumelpart"], &settings].concat());
    ok(dir, &["merge", "p0.lumelpart", "-o", "p0.lumelstate"]);
    let pass1 = ["--pass", "1", "--previous", "p0.lumelstate", "-o", "p1.lumelpart"];
    ok(dir, &[&shard[..], &pass1, &settings].concat());
    let merged = json(&["merge", "p1.lumelpart", "-o", "merged.glb", "--json"]);
    let bounces = single["bounces"].as_u64().unwrap();
    assert!(bounces > 2, "every bounce until converged: {single}");
    assert_eq!(merged["bounces"].as_u64(), Some(bounces), "{merged}");
}

#[test]
fn a_bake_without_bounces_merges_in_one_step() {
    let root = tempfile::tempdir().unwrap();
    let single = unsharded(root.path(), "builtin:cornell", DIRECT);
    assert_same(&single, &sharded(root.path(), "builtin:cornell", DIRECT, 3), "3 shards, no bounces");
}

/// Checks a failed merge named `name` (and each of `expect`) and left no output behind.
fn assert_clean_failure(dir: &Path, err: &str, name: &str, expect: &[&str]) {
    assert!(err.contains(name), "the error should name {name}: {err}");
    for e in expect {
        assert!(err.to_lowercase().contains(e), "the error should say '{e}': {err}");
    }
    let left: Vec<String> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into())
        .collect();
    assert!(left.is_empty(), "no output may be left: {left:?}");
}

#[test]
fn merge_refuses_missing_repeated_and_foreign_parts() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    std::fs::create_dir(dir.join("out")).unwrap();
    for i in 0..3 {
        bake(
            dir,
            "builtin:cornell",
            DIRECT,
            &["--shard", &format!("{i}/3"), "-o", &format!("p{i}.lumelpart")],
        );
    }
    let merge = |parts: &[&str]| {
        let mut args = vec!["merge"];
        args.extend(parts);
        args.extend(["-o", "out/out.glb"]);
        fails(dir, &args)
    };
    let err = merge(&["p0.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "shard 1 of 3 missing", &["p0.lumelpart", "p2.lumelpart"]);

    std::fs::copy(dir.join("p1.lumelpart"), dir.join("copy.lumelpart")).unwrap();
    let err = merge(&["p0.lumelpart", "p1.lumelpart", "copy.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "copy.lumelpart", &["twice", "p1.lumelpart"]);

    // Another scene, then other settings, for shard 1.
    bake(dir, "builtin:cornell-points", DIRECT, &["--shard", "1/3", "-o", "scene.lumelpart"]);
    let err = merge(&["p0.lumelpart", "scene.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "scene.lumelpart", &["different scene", "builtin:cornell-points"]);
    let mut other = DIRECT.to_vec();
    other[5] = "3";
    bake(dir, "builtin:cornell", &other, &["--shard", "1/3", "-o", "settings.lumelpart"]);
    let err = merge(&["p0.lumelpart", "settings.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "settings.lumelpart", &["different settings", "samples: 3, not 2"]);
    // The same shard count is part of the set.
    bake(dir, "builtin:cornell", DIRECT, &["--shard", "1/4", "-o", "four.lumelpart"]);
    let err = merge(&["p0.lumelpart", "four.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "four.lumelpart", &["4 shards, not 3"]);

    // A cut-off or damaged part.
    let bytes = std::fs::read(dir.join("p1.lumelpart")).unwrap();
    std::fs::write(dir.join("cut.lumelpart"), &bytes[..bytes.len() - 100]).unwrap();
    let err = merge(&["p0.lumelpart", "cut.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "cut.lumelpart", &["truncated"]);
    let mut flipped = bytes.clone();
    let at = flipped.len() - 200;
    flipped[at] ^= 1;
    std::fs::write(dir.join("flipped.lumelpart"), &flipped).unwrap();
    let err = merge(&["p0.lumelpart", "flipped.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "flipped.lumelpart", &["checksum"]);
    std::fs::write(dir.join("junk.lumelpart"), b"not a part at all").unwrap();
    let err = merge(&["p0.lumelpart", "junk.lumelpart", "p2.lumelpart"]);
    assert_clean_failure(dir, &err, "junk.lumelpart", &["not a lumel part file"]);

    // The last pass's merge writes the .glb, under a .glb name only.
    let err = fails(dir, &["merge", "p2.lumelpart", "p0.lumelpart", "p1.lumelpart", "-o", "out/out.gltf"]);
    assert_clean_failure(dir, &err, "out.gltf", &["is the last", ".glb"]);

    // The whole set merges.
    ok(dir, &["merge", "p2.lumelpart", "p0.lumelpart", "p1.lumelpart", "-o", "out/out.glb"]);
    assert!(dir.join("out/out.glb").is_file());
}

#[test]
fn chain_mistakes_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    std::fs::create_dir(dir.join("out")).unwrap();
    for i in 0..2 {
        bake(dir, "builtin:cornell", SETTINGS, &["--shard", &format!("{i}/2"), "-o", &format!("p{i}")]);
    }
    // Pass 0 of 2 is not the last: no .glb.
    let err = fails(dir, &["merge", "p0", "p1", "-o", "out/out.glb"]);
    assert_clean_failure(dir, &err, "out.glb", &["not the last"]);
    ok(dir, &["merge", "p0", "p1", "-o", "s0"]);
    // Pass 1 needs the state of pass 0; a state is not a part; there is no pass 2 (the final
    // gather holds every bounce).
    let err = fails(dir, &["bake", "builtin:cornell", "--shard", "0/2", "--pass", "1", "-o", "out/x"]);
    assert!(err.contains("pass 1 reads the merged state of pass 0"), "{err}");
    let err = fails(dir, &["merge", "s0", "-o", "out/x"]);
    assert_clean_failure(dir, &err, "s0", &["merged state file, not a lumel part file"]);
    let mut args = vec!["bake", "builtin:cornell"];
    args.extend(SETTINGS);
    args.extend(["--shard", "0/2", "--pass", "2", "--previous", "s0", "-o", "out/x"]);
    let err = fails(dir, &args);
    assert_clean_failure(dir, &err, "--pass 2", &["passes 0 to 1"]);
    // A state of other settings.
    let mut other = SETTINGS.to_vec();
    other[3] = "1";
    let mut args = vec!["bake", "builtin:cornell"];
    args.extend(&other);
    args.extend(["--shard", "0/2", "--previous", "s0", "-o", "out/x"]);
    let err = fails(dir, &args);
    assert_clean_failure(dir, &err, "s0", &["different settings", "bounces: 2, not 1"]);
}

#[test]
fn a_killed_shard_run_again_alone_completes_the_set() {
    // Larger than the others so that shard 1 is still baking when it is killed.
    let settings = ["--texel-size", "0.01", "--bounces", "0", "--samples", "16", "--tile-size", "16"];
    let root = tempfile::tempdir().unwrap();
    let single = unsharded(root.path(), "builtin:cornell", &settings);
    let dir = root.path().join("shards");
    std::fs::create_dir_all(dir.join("out")).unwrap();
    for i in [0, 2] {
        bake(&dir, "builtin:cornell", &settings, &["--shard", &format!("{i}/3"), "-o", &format!("p{i}")]);
    }
    // Shard 1 says which shard it is once it has laid the scene out, then bakes: kill it there.
    let mut child = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .current_dir(&dir)
        .args(["bake", "builtin:cornell"])
        .args(settings)
        .args(["--shard", "1/3", "-o", "p1"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap()).read_line(&mut line).unwrap();
    assert!(line.starts_with("shard 1/3, pass 0"), "{line}");
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let part: PathBuf = dir.join("p1");
    if status.success() {
        // It finished before the kill landed: drop its part as a lost task would.
        std::fs::remove_file(&part).unwrap();
    }
    assert!(!part.exists(), "a killed shard leaves no part");
    let err = fails(&dir, &["merge", "p0", "p2", "-o", "out/out.glb"]);
    assert_clean_failure(&dir, &err, "shard 1 of 3 missing", &[]);
    bake(&dir, "builtin:cornell", &settings, &["--shard", "1/3", "-o", "p1"]);
    ok(&dir, &["merge", "p0", "p1", "p2", "-o", "out/out.glb"]);
    assert_same(&single, &files(&dir.join("out")), "after the re-run");
}

#[test]
fn the_shard_index_comes_from_the_scheduler() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    let run = |env: &[(&str, &str)], extra: &[&str]| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_lumel"));
        cmd.current_dir(dir)
            .args(["bake", "builtin:cornell"])
            .args(DIRECT)
            .args(["--shard", "auto", "--json", "-o", "p"]);
        for v in [
            "LUMEL_SHARD_INDEX",
            "LUMEL_SHARD_COUNT",
            "JOB_COMPLETION_INDEX",
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_STEP",
            "SLURM_ARRAY_TASK_COUNT",
            "AWS_BATCH_JOB_ARRAY_INDEX",
        ] {
            cmd.env_remove(v);
        }
        let out = cmd.envs(env.iter().copied()).args(extra).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        (out.status.success(), text, String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let shard = |json: &str| {
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        (v["shard"].as_u64().unwrap(), v["shards"].as_u64().unwrap())
    };
    let (ok, out, err) = run(&[("JOB_COMPLETION_INDEX", "2")], &["--shard-count", "4"]);
    assert!(ok, "{err}");
    assert_eq!(shard(&out), (2, 4), "Kubernetes");
    let slurm =
        [("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_MIN", "3"), ("SLURM_ARRAY_TASK_COUNT", "4")];
    let (ok, out, err) = run(&slurm, &[]);
    assert!(ok, "{err}");
    assert_eq!(shard(&out), (2, 4), "Slurm counts from SLURM_ARRAY_TASK_MIN");
    let stepped = [
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_STEP", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ];
    let (ok, out, err) = run(&stepped, &[]);
    assert!(ok, "{err}");
    assert_eq!(shard(&out), (2, 3), "Slurm --array=1-7:3");
    let (ok, out, err) = run(&[("AWS_BATCH_JOB_ARRAY_INDEX", "0"), ("LUMEL_SHARD_COUNT", "3")], &[]);
    assert!(ok, "{err}");
    assert_eq!(shard(&out), (0, 3), "AWS Batch");
    let (ok, _, err) = run(&[("JOB_COMPLETION_INDEX", "1")], &[]);
    assert!(!ok && err.contains("--shard-count"), "{err}");
    let (ok, _, err) = run(&[], &["--shard-count", "2"]);
    assert!(!ok && err.contains("no shard index in the environment"), "{err}");
    let (ok, _, err) = run(&[("SLURM_ARRAY_TASK_ID", "9"), ("SLURM_ARRAY_TASK_COUNT", "4")], &[]);
    assert!(!ok && err.contains("not below the count 4"), "{err}");
}

#[cfg(unix)]
#[test]
fn the_local_example_script_runs() {
    let root = tempfile::tempdir().unwrap();
    let settings = ["--texel-size", "0.03", "--samples", "2", "--indirect-samples", "2", "--tile-size", "16"];
    let mut with_bounces = settings.to_vec();
    with_bounces.extend(["--bounces", "1"]);
    let single = unsharded(root.path(), "builtin:cornell", &with_bounces);
    let dir = root.path().join("local");
    std::fs::create_dir_all(&dir).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cluster/local.sh");
    let out = Command::new("bash")
        .arg(script)
        .args(["builtin:cornell", "3", "out.glb"])
        .args(settings)
        .current_dir(&dir)
        .env("LUMEL", env!("CARGO_BIN_EXE_lumel"))
        .env("BOUNCES", "1")
        .env("THREADS", "1")
        .output()
        .unwrap();
    assert!(out.status.success(), "local.sh failed: {}", String::from_utf8_lossy(&out.stderr));
    let mut merged = files(&dir);
    merged.retain(|(name, _)| name.starts_with("out."));
    assert_same(&single, &merged, "local.sh, 3 shards");
    assert!(dir.join("out.parts/pass0.lumelstate").is_file());
}
