#!/usr/bin/env bash
# Runs each cargo-fuzz target (tools/fuzz/fuzz_targets) for a bounded time on stable Rust
# (--sanitizer none), seeded with the shipped scenarios, the bad-input catalogue and a short trace.
# Usage: tools/fuzz.sh [SECONDS_PER_TARGET]   (default 60). A crash is written by libFuzzer to
# tools/fuzz/artifacts/<target>/; turn each into a regression test (tests/tests/it/reliability.rs).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
per="${1:-60}"
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
cd "$root/tools/fuzz"
mkdir -p corpus/scenario corpus/trace "$root/target"
cp "$root"/scenarios/*.ron "$root"/tests/bad_inputs/*.ron corpus/scenario/
if [ ! -s corpus/trace/seed.mcap ]; then
  cargo run --release -q --manifest-path "$root/Cargo.toml" -- run "$root/scenarios/case_b.ron" \
    --until 2 --trace corpus/trace/seed.mcap >/dev/null
fi
for t in scenario trace; do
  echo "== $t (${per} s)"
  cargo fuzz run --fuzz-dir . "$t" --sanitizer none "corpus/$t" -- \
    -max_total_time="$per" -max_len=262144 -rss_limit_mb=4096 2>&1 | tee "$root/target/fuzz-$t.log" \
    | grep -E '^Done|SUMMARY|panicked|deadly signal|out-of-memory' || true
done
