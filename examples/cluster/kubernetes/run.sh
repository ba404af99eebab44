#!/usr/bin/env bash
# Runs a sharded lumel bake on Kubernetes: per pass the Indexed Job of shards.yaml, a wait for
# it, then the Job of merge.yaml (the barrier between bounces). Needs kubectl, an image with
# `lumel` on its PATH and a ReadWriteMany volume claim holding the scene, mounted at /data.
#
#   IMAGE=registry.example/lumel:0.1 examples/cluster/kubernetes/run.sh SCENE SHARDS [bake flags…]
#   IMAGE=registry.example/lumel:0.1 examples/cluster/kubernetes/run.sh /data/scenes/city.glb 16 --samples 8
#
# The bake flags (plain words: they go into the pods' command line) reach every shard; the
# merges read them from the parts. Environment: IMAGE (required), BOUNCES (default 2), CPUS per
# pod (default 4), CLAIM (the volume claim; default lumel-data), BAKE (a name for this bake: Job
# names and the folder /data/BAKE; default bake), FROM (the first pass to run, to resume a
# chain; default 0), DRY_RUN=1 prints the manifests instead of applying them. Output:
# /data/BAKE/out.glb.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if (($# < 2)); then
  sed -n '6p' "$0" >&2
  exit 2
fi
scene=$1 shards=$2
shift 2
flags=$*
bounces=${BOUNCES:-2} cpus=${CPUS:-4} claim=${CLAIM:-lumel-data} bake=${BAKE:-bake}
image=${IMAGE:?set IMAGE to an image with lumel on its PATH}

fill() { # manifest pass previous-flag output
  sed -e "s|@BAKE@|$bake|g" -e "s|@PASS@|$2|g" -e "s|@SHARDS@|$shards|g" -e "s|@IMAGE@|$image|g" \
    -e "s|@SCENE@|$scene|g" -e "s|@BOUNCES@|$bounces|g" -e "s|@CPUS@|$cpus|g" -e "s|@CLAIM@|$claim|g" \
    -e "s|@PREVIOUS@|$3|g" -e "s|@OUTPUT@|$4|g" -e "s|@FLAGS@|$flags|g" "$here/$1"
}

# Waits until Job $1 is Complete; fails when it is Failed.
wait_job() {
  [[ ${DRY_RUN:-} ]] && return
  while true; do
    local state
    state=$(kubectl get job "$1" -o jsonpath='{.status.conditions[?(@.status=="True")].type}')
    case " $state " in
      *" Complete "*) return ;;
      *" Failed "*) echo "job $1 failed: kubectl describe job $1" >&2; exit 1 ;;
    esac
    sleep 10
  done
}

apply() {
  if [[ ${DRY_RUN:-} ]]; then cat; echo "---"; else kubectl apply -f -; fi
}

for ((pass = ${FROM:-0}; pass <= bounces; pass++)); do
  previous=""
  ((pass > 0)) && previous="--previous /data/$bake/pass$((pass - 1)).lumelstate"
  if ((pass < bounces)); then output=/data/$bake/pass$pass.lumelstate; else output=/data/$bake/out.glb; fi
  fill shards.yaml "$pass" "$previous" "$output" | apply
  wait_job "lumel-$bake-pass$pass"
  fill merge.yaml "$pass" "$previous" "$output" | apply
  wait_job "lumel-$bake-merge$pass"
done
echo "baked /data/$bake/out.glb" >&2
