#!/usr/bin/env bash
# Queues a whole sharded lumel bake on Slurm at once: per pass a job array of SHARDS tasks
# (shard.sbatch) and a merge (merge.sbatch), each waiting on the one before with
# --dependency=afterok. Run it from a folder every node sees.
#
#   examples/cluster/slurm/submit.sh SCENE SHARDS OUT.glb [bake flags…]
#
# The bake flags go to every shard (the merges read them from the parts); give the bounces
# by BOUNCES. Environment: BOUNCES (default 2), WORK (the folder of parts and states; default
# lumel-work), FROM (the first pass to queue, to resume a chain; default 0), LUMEL (the binary
# on the nodes). A task that failed is run again alone with
#   sbatch --array=I --export=ALL,SCENE=…,PASS=…,BOUNCES=…,WORK=… shard.sbatch [bake flags…]
# and then FROM=PASS submit.sh … queues the merge and the passes after it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if (($# < 3)); then
  sed -n '6p' "$0" >&2
  exit 2
fi
scene=$1 shards=$2 out=$3
shift 3
bounces=${BOUNCES:-2} work=${WORK:-lumel-work}
mkdir -p "$work" "$(dirname "$out")"
after=()
for ((pass = ${FROM:-0}; pass <= bounces; pass++)); do
  if ((pass < bounces)); then target=$work/pass$pass.lumelstate; else target=$out; fi
  array=$(sbatch --parsable "${after[@]}" --array=0-$((shards - 1)) \
    --export=ALL,SCENE="$scene",PASS="$pass",BOUNCES="$bounces",WORK="$work" "$here/shard.sbatch" "$@")
  merge=$(sbatch --parsable --dependency=afterok:"${array%%;*}" \
    --export=ALL,PASS="$pass",WORK="$work",OUT="$target" "$here/merge.sbatch")
  after=(--dependency=afterok:"${merge%%;*}")
  echo "pass $pass: shards job ${array%%;*}, merge job ${merge%%;*}"
done
echo "output: $out once job ${merge%%;*} completes"
