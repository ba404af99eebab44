#!/usr/bin/env bash
# Runs one fuzz target: fuzz/run.sh TARGET [RUNS] [libFuzzer flags…] (RUNS default 10 million).
# New inputs go to fuzz/corpus/TARGET (not committed), failures to fuzz/artifacts/TARGET; the
# committed seeds in fuzz/seeds/TARGET start it. SANITIZER=none builds without AddressSanitizer
# (faster; the campaign in README.md), the default is address. Needs cargo-fuzz and nightly.
set -euo pipefail
cd "$(dirname "$0")"
target=$1
runs=${2:-10000000}
shift $(( $# > 1 ? 2 : 1 ))
len=4096
[ "$target" = gltf ] && len=8192
mkdir -p "corpus/$target" "artifacts/$target"
exec cargo +nightly fuzz run -s "${SANITIZER:-address}" "$target" "corpus/$target" "seeds/$target" -- \
  -runs="$runs" -max_len="$len" -rss_limit_mb=2048 -timeout=10 -artifact_prefix="artifacts/$target/" \
  -print_final_stats=1 "$@"
