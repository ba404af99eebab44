#!/usr/bin/env bash
# The barrier after one pass of a sharded lumel bake: merges the parts of pass PASS in WORK
# into OUT (the state the next pass reads, or after the last pass the .glb and its lightmaps).
# submit.sh queues it after the pass's array with --dependency=afterok.
#SBATCH --job-name=lumel-merge
#SBATCH --cpus-per-task=8
#SBATCH --mem=8G
#SBATCH --output=lumel-merge-%j.log
set -euo pipefail
"${LUMEL:-lumel}" merge "$WORK"/pass"$PASS"-*.lumelpart --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet -o "$OUT"
