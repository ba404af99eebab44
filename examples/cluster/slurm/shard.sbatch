#!/usr/bin/env bash
# One pass of a sharded lumel bake as a Slurm job array: task i bakes shard i of the array
# (`--shard auto` reads SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT,
# so --array=1-16 works as well as 0-15). submit.sh passes SCENE, PASS, BOUNCES and WORK (a
# folder every node sees), and the bake flags as arguments, and chains it with merge.sbatch;
# see docs/cluster.md.
#SBATCH --job-name=lumel-shard
#SBATCH --cpus-per-task=8
#SBATCH --mem=4G
#SBATCH --requeue
#SBATCH --output=lumel-shard-%A_%a.log
set -euo pipefail
previous=()
if ((PASS > 0)); then
  previous=(--previous "$WORK/pass$((PASS - 1)).lumelstate")
fi
"${LUMEL:-lumel}" bake "$SCENE" --bounces "$BOUNCES" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --shard auto "${previous[@]}" -o "$WORK/pass$PASS-$SLURM_ARRAY_TASK_ID.lumelpart" "$@"
