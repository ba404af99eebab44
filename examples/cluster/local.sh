#!/usr/bin/env bash
# A sharded bake on one machine: per pass, SHARDS `lumel bake --shard` processes in the
# background, then `lumel merge` (the barrier between bounces). The same job chain as the
# Kubernetes and Slurm examples, with plain processes.
#
#   examples/cluster/local.sh SCENE SHARDS OUT.glb [bake flags…]
#   examples/cluster/local.sh builtin:cloister 4 cloister.glb --samples 4
#
# Environment: LUMEL (the binary; default `lumel`), BOUNCES (default 2, as `lumel bake`; give
# it here, not as a flag), THREADS (per shard; default cores / SHARDS, at least 1), WORK (the
# folder of parts, states and each step's --json report; default OUT.parts). A shard that
# fails is run once more on its own; the merge refuses an incomplete set, so a lost shard never
# goes unnoticed.
#
# With GNU parallel, one pass is:
#   parallel lumel bake SCENE --shard {}/N -o work/pass0-{}.lumelpart ::: $(seq 0 $((N - 1)))
set -euo pipefail

if (($# < 3)); then
  sed -n '6,7p' "$0" >&2
  exit 2
fi
scene=$1 shards=$2 out=$3
shift 3
lumel=${LUMEL:-lumel}
bounces=${BOUNCES:-2}
cores=$(nproc)
threads=${THREADS:-$((cores / shards > 1 ? cores / shards : 1))}
work=${WORK:-${out%.glb}.parts}
mkdir -p "$work"

shard() { # pass index
  local previous=()
  (($1 > 0)) && previous=(--previous "$work/pass$(($1 - 1)).lumelstate")
  "$lumel" bake "$scene" --bounces "$bounces" --threads "$threads" --quiet \
    --shard "$2/$shards" "${previous[@]}" -o "$work/pass$1-$2.lumelpart" --json "${flags[@]}" \
    >"$work/pass$1-$2.json"
}
flags=("$@")

for ((pass = 0; pass <= bounces; pass++)); do
  pids=()
  for ((i = 0; i < shards; i++)); do
    shard "$pass" "$i" &
    pids+=($!)
  done
  for i in "${!pids[@]}"; do
    if ! wait "${pids[$i]}"; then
      echo "pass $pass: shard $i/$shards failed; running it again" >&2
      shard "$pass" "$i"
    fi
  done
  parts=()
  for ((i = 0; i < shards; i++)); do parts+=("$work/pass$pass-$i.lumelpart"); done
  if ((pass < bounces)); then target=$work/pass$pass.lumelstate; else target=$out; fi
  "$lumel" merge "${parts[@]}" --quiet -o "$target" --json >"$work/merge$pass.json"
done
echo "wrote $out"
