//! `lumel bake --shard` and `lumel merge`: one bake as independent scheduler tasks.

use crate::args::{BakeOptions, MergeArgs, ShardArgs};
use crate::progress::BakeProgress;
use crate::steps::{check_output, dump_atlas, in_scene, layout, load_error, load_lit, summary};
use anyhow::{bail, Context, Result};
use lumel_bake::shard::{self, BakeId, PartHeader, ShardId};
use lumel_scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Environment variables that carry a task's index, in the order they are looked at.
const INDEX_VARS: [&str; 4] =
    ["LUMEL_SHARD_INDEX", "JOB_COMPLETION_INDEX", "SLURM_ARRAY_TASK_ID", "AWS_BATCH_JOB_ARRAY_INDEX"];

/// The shard `spec` names (`I/N` or `auto`), the environment read through `env`.
pub fn resolve(spec: &str, count: Option<u32>, env: &dyn Fn(&str) -> Option<String>) -> Result<ShardId> {
    let number = |what: &str, s: &str| -> Result<u32> {
        s.trim().parse().with_context(|| format!("{what} '{s}': expected a whole number"))
    };
    let id = if spec == "auto" {
        let Some((var, value)) = INDEX_VARS.iter().find_map(|v| env(v).map(|x| (*v, x))) else {
            bail!("--shard auto: no shard index in the environment (set one of {})", INDEX_VARS.join(", "));
        };
        let mut index = number(var, &value)?;
        if var == "SLURM_ARRAY_TASK_ID" {
            let min = env("SLURM_ARRAY_TASK_MIN").map(|m| number("SLURM_ARRAY_TASK_MIN", &m)).transpose()?;
            let step =
                env("SLURM_ARRAY_TASK_STEP").map(|s| number("SLURM_ARRAY_TASK_STEP", &s)).transpose()?;
            let (min, step) = (min.unwrap_or(0), step.unwrap_or(1).max(1));
            if index < min || (index - min) % step != 0 {
                bail!("SLURM_ARRAY_TASK_ID {index} is not in the array from {min} by {step}");
            }
            index = (index - min) / step;
        }
        let count = match count {
            Some(c) => c,
            None => match ["LUMEL_SHARD_COUNT", "SLURM_ARRAY_TASK_COUNT"]
                .iter()
                .find_map(|v| env(v).map(|x| (*v, x)))
            {
                Some((v, x)) => number(v, &x)?,
                None => bail!("--shard auto: give --shard-count N (or set LUMEL_SHARD_COUNT)"),
            },
        };
        if index >= count {
            bail!("--shard auto: {var}={value} gives shard {index}, not below the count {count} (a contiguous array of {count} tasks?)");
        }
        ShardId { index, count }
    } else {
        if count.is_some() {
            bail!("--shard-count goes with --shard auto (--shard {spec} names the count)");
        }
        let (i, n) =
            spec.split_once('/').with_context(|| format!("--shard '{spec}': expected I/N or auto"))?;
        let (index, count) = (number("--shard index", i)?, number("--shard count", n)?);
        if count == 0 || index >= count || count > shard::MAX_SHARDS {
            bail!("--shard {spec}: expected 0 ≤ I < N ≤ {}", shard::MAX_SHARDS);
        }
        ShardId { index, count }
    };
    Ok(id)
}

/// The scene as bakes see it: loaded, its sky replaced by --sky, its runtime lights marked
/// (--bake).
pub(crate) fn prepared(spec: &str, opts: &BakeOptions) -> Result<Scene> {
    let mut scene = load_lit(spec, opts)?;
    if let Some(sky) = &opts.sky {
        scene.sky = lumel_io::parse_sky(sky, opts.sky_intensity).map_err(load_error).context("--sky")?;
    }
    crate::steps::choose_runtime_lights(&mut scene, opts)?;
    Ok(scene)
}

/// CPU seconds this process has used, all threads (Linux: /proc/self/stat's utime + stime,
/// in USER_HZ = 100 ticks a second); `None` elsewhere. For the benchmark's cost model.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// What a shard's part records as its settings. Through text, so an f32 is written as its
/// shortest form (0.03, not 0.029999999329447746), which reads back to the same value and
/// writes again the same.
pub(crate) fn settings_json(opts: &BakeOptions) -> Result<serde_json::Value> {
    Ok(serde_json::from_str(&serde_json::to_string(opts)?)?)
}

/// `lumel bake <scene> --shard I/N [--pass K --previous STATE] -o PART`.
pub fn bake(scene_spec: &str, args: &ShardArgs, opts: &BakeOptions, out: &Path, json: bool) -> Result<()> {
    let Some(spec) = &args.shard else { bail!("--shard is missing") };
    let id = resolve(spec, args.shard_count, &|v| std::env::var(v).ok())?;
    check_output(out)?;
    let settings = opts.bake_settings()?;
    match (args.pass, &args.previous) {
        (Some(k), _) if k >= settings.passes() => {
            let last = settings.passes() - 1;
            bail!("--pass {k}: a bake with {} bounces has passes 0 to {last}", settings.bounces)
        }
        (Some(k), None) if k > 0 => {
            bail!("pass {k} reads the merged state of pass {} (give --previous)", k - 1)
        }
        _ => {}
    }
    let (t, cpu) = (Instant::now(), cpu_seconds());
    let scene = prepared(scene_spec, opts)?;
    let load_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let hash = shard::scene_hash(&scene);
    let hash_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let atlas = layout(&scene, opts).map_err(in_scene(scene_spec))?;
    drop(scene);
    let layout_seconds = t.elapsed().as_secs_f64();
    let bake = BakeId::new(scene_spec, hash, settings_json(opts)?, settings.passes());
    let previous = match &args.previous {
        Some(path) => Some((path.as_path(), shard::read_state(path, &atlas, false)?)),
        None => None,
    };
    let pass = args.pass.or(previous.as_ref().map(|(_, s)| s.header.done)).unwrap_or(0);
    if !opts.quiet {
        eprintln!("shard {id}, pass {pass} (passes 0 to {}): {scene_spec}", settings.passes() - 1);
    }
    let setup_cpu = cpu_seconds().zip(cpu).map(|(b, a)| b - a);
    let progress = BakeProgress::new(opts.quiet);
    let prev = previous.as_ref().map(|(p, s)| (*p, s));
    let cpu = cpu_seconds();
    let job = shard::Job { atlas: &atlas, settings: &settings, resources: &opts.resources(), bake: &bake };
    let report = shard::bake_shard(&job, id, pass, prev, out, &|d, t| progress.update(d, t));
    progress.finish();
    let report = report?;
    let bake_cpu = cpu_seconds().zip(cpu).map(|(b, a)| b - a);
    if json {
        let mut v = serde_json::to_value(&report)?;
        if let Some(m) = v.as_object_mut() {
            m.insert("load_seconds".into(), load_seconds.into());
            m.insert("hash_seconds".into(), hash_seconds.into());
            m.insert("layout_seconds".into(), layout_seconds.into());
            // Load, hash, layout and the previous state; then BVH, bake and write.
            m.insert("setup_cpu_seconds".into(), setup_cpu.into());
            m.insert("bake_cpu_seconds".into(), bake_cpu.into());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if !opts.quiet {
        eprintln!(
            "shard {id}, pass {pass}: {} of {} tiles ({:.1}% of the estimated cost), {} rays; load {:.2} s, \
             layout {:.2} s, BVH {:.2} s, bake {:.2} s on {} threads",
            report.tiles,
            report.total_tiles,
            100.0 * report.cost_share,
            report.rays,
            load_seconds + hash_seconds,
            layout_seconds,
            report.bvh_seconds,
            report.bake_seconds,
            report.threads
        );
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// `lumel merge PARTS… -o OUT`.
pub fn merge(a: MergeArgs, load: &lumel_io::LoadOptions) -> Result<()> {
    let start = Instant::now();
    check_output(&a.output)?;
    let mut parts = Vec::with_capacity(a.parts.len());
    for p in &a.parts {
        parts.push((p.clone(), shard::read_part_header(p)?));
    }
    shard::check_set(&parts)?;
    let (first_path, h): &(PathBuf, PartHeader) = &parts[0];
    let last = h.pass.checked_add(1) == Some(h.bake.passes);
    let glb = a.output.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if !last && a.dump_atlas.is_some() {
        bail!(
            "--dump-atlas: pass {} is not the last; dump the atlas when merging pass {}",
            h.pass,
            h.bake.passes.saturating_sub(1)
        );
    }
    if !last && glb {
        bail!(
            "{}: pass {} of 0..={} is not the last: merge writes the state the next pass reads, not a .glb \
             (name it e.g. pass{}.lumelstate)",
            a.output.display(),
            h.pass,
            h.bake.passes.saturating_sub(1),
            h.pass
        );
    }
    if last && !glb {
        bail!(
            "{}: pass {} is the last: merge writes the baked scene as binary glTF (name it e.g. out.glb)",
            a.output.display(),
            h.pass
        );
    }
    let mut opts: BakeOptions = serde_json::from_value(h.bake.settings.clone())
        .map_err(|e| anyhow::anyhow!("{}: settings this lumel cannot read: {e}", first_path.display()))?;
    if settings_json(&opts)? != h.bake.settings {
        bail!("{}: settings this lumel does not read back the same", first_path.display());
    }
    (opts.threads, opts.quiet, opts.load) = (a.threads, a.quiet, load.clone());
    let settings = opts.bake_settings().with_context(|| format!("{}: settings", first_path.display()))?;
    let scene_spec = a.scene.as_deref().unwrap_or(&h.bake.scene);
    let scene = prepared(scene_spec, &opts)
        .context("the scene the parts were baked from (give --scene if it moved)")?;
    let hash = shard::scene_hash(&scene);
    if hash != h.bake.scene_hash {
        bail!(
            "{scene_spec}: not the scene the parts were baked from (content hash {}…, parts have {}…)",
            shard::short(&hash),
            shard::short(&h.bake.scene_hash)
        );
    }
    let atlas = layout(&scene, &opts).map_err(in_scene(scene_spec))?;
    drop(scene);
    let previous_path = match h.pass {
        0 => None,
        _ => a.previous.clone().or(h.previous.as_ref().map(|p| PathBuf::from(&p.file))),
    };
    let state = previous_path.as_ref().map(|p| shard::read_state(p, &atlas, true)).transpose()?;
    let passes = shard::merge(&atlas, &settings, &parts, previous_path.as_deref().zip(state))?;
    if !last {
        let id = shard::write_state(&a.output, &h.bake, &passes)?;
        if a.json {
            let json = serde_json::json!({ "pass": h.pass, "shards": h.shards, "state": a.output, "id": id,
                "seconds": start.elapsed().as_secs_f64(), "cpu_seconds": cpu_seconds() });
            println!("{}", serde_json::to_string_pretty(&json)?);
        } else if !a.quiet {
            eprintln!(
                "merged pass {} of {} shards; next: lumel bake {} --shard I/{} --previous {} -o PART",
                h.pass,
                h.shards,
                h.bake.scene,
                h.shards,
                a.output.display()
            );
            eprintln!("wrote {}", a.output.display());
        }
        return Ok(());
    }
    let (pages, report) = shard::finish(&atlas, &settings, &opts.resources(), passes)?;
    let (baked, mut report) = lumel_bake::finish_scene(&atlas, pages, report, &settings);
    if let Some(dir) = &a.dump_atlas {
        dump_atlas(&baked, dir)?;
    }
    lumel_io::gltf::export::write_glb_with(&baked, &a.output, &a.encoding.export())?;
    report.seconds = start.elapsed().as_secs_f64();
    if a.json {
        let mut v = serde_json::to_value(&report)?;
        if let Some(m) = v.as_object_mut() {
            m.insert("cpu_seconds".into(), cpu_seconds().into());
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if !a.quiet {
        eprintln!("{}", summary(&report));
        eprintln!("wrote {}", a.output.display());
    }
    Ok(())
}
