#!/usr/bin/env bash
# Wall and CPU time of a scene baked unsharded and as 1, 2, 4, 8 local shard processes
# (local.sh), each sharded output compared byte for byte with the unsharded one, and the
# per-step figures the cost model in BENCHMARKS.md reads (each shard's load, hash, layout, BVH
# and bake seconds, each merge's seconds).
#
#   examples/cluster/bench.sh [SCENE] [DIR]      (defaults: builtin:cloister, ./shard-bench)
#
# Environment: LUMEL (the binary; build it with `cargo build --release -p lumel-cli`), SHARDS
# (default "1 2 4 8"), ROUNDS (default 1), KEEP=1 keeps each run's parts and states.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
scene=${1:-builtin:cloister}
dir=${2:-shard-bench}
export LUMEL=${LUMEL:-lumel}
TIMEFORMAT='%R %U %S'
mkdir -p "$dir/single"

# Runs "$@" quietly; prints "wall user+sys" seconds (children included).
timed() {
  local t
  t=$({ time "$@" >/dev/null 2>&1; } 2>&1)
  read -r wall user sys <<<"$t"
  python3 -c "print(f'{$wall:.1f} s wall, {$user + $sys:.1f} s CPU')"
}

for ((round = 1; round <= ${ROUNDS:-1}; round++)); do
  echo "round $round: unsharded: $(timed "$LUMEL" bake "$scene" -o "$dir/single/out.glb" --quiet)"
  for n in ${SHARDS:-1 2 4 8}; do
    out=$dir/n$n
    rm -rf "$out"
    mkdir -p "$out"
    t=$(WORK=$out/work timed "$here/local.sh" "$scene" "$n" "$out/out.glb")
    same=identical
    for f in "$dir"/single/out.*; do
      cmp -s "$f" "$out/$(basename "$f")" || same="DIFFERENT ($(basename "$f"))"
    done
    python3 - "$out/work" "$n" "$t" "$same" <<'PY'
import glob, json, os, sys
work, n, t, same = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
steps = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(work, "pass*-*.json")))]
merges = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(work, "merge*.json")))]
passes = sorted({s["pass"] for s in steps})
setup = sum(s["setup_cpu_seconds"] + s["bvh_seconds"] for s in steps) / len(steps)
cpu = " / ".join(f"{sum(s['bake_cpu_seconds'] for s in steps if s['pass'] == p):.1f}" for p in passes)
wall = " / ".join(f"{max(s['bake_seconds'] for s in steps if s['pass'] == p):.1f}" for p in passes)
merge = " + ".join(f"{m['seconds']:.1f}" for m in merges)
merge_cpu = " + ".join(f"{m['cpu_seconds']:.1f}" for m in merges)
print(f"  {n} shards: {t}, outputs {same}; per shard step {setup:.2f} s CPU to load, hash, lay out, "
      f"build the BVH; passes {passes[0]}-{passes[-1]}: bake {cpu} s CPU (all shards), slowest shard "
      f"{wall} s wall; merges {merge} s wall ({merge_cpu} s CPU)")
PY
    [[ ${KEEP:-} ]] || rm -rf "$out/work"
  done
done
