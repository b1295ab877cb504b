#!/usr/bin/env bash
# Fuzz the batch step for a bounded time: fuzz/fuzz_targets/batch_step.rs (libFuzzer via
# cargo-fuzz) feeds arbitrary bytes, decoded into vehicle parameters, task options, inputs and
# actions (fuzz/src/lib.rs), to Batch::step and TaskBatch::step and asserts: no panic, refused
# calls change nothing, outputs finite. Findings land in fuzz/artifacts/batch_step/.
#
#   scripts/fuzz.sh [SECONDS]      (default 300)
#
# -len_control=0: inputs up to 1024 bytes from the start (a short input leaves most of the
# decoded parameters at their defaults). cargo-fuzz passes nightly-only flags
# (-Zsanitizer=address, sancov); RUSTC_BOOTSTRAP=1 lets the stable toolchain accept them. Without cargo-fuzz (`cargo install cargo-fuzz`) the same harness
# runs as a stable-Rust random-input loop (fuzz/tests/stable.rs: no coverage guidance).
set -euo pipefail
secs="${1:-300}"
cd "$(dirname "$0")/../fuzz"
if command -v cargo-fuzz >/dev/null 2>&1; then
    mkdir -p corpus/batch_step
    RUSTC_BOOTSTRAP=1 cargo fuzz run batch_step corpus/batch_step -- \
        -max_total_time="$secs" -max_len=1024 -len_control=0 -print_final_stats=1
else
    echo "cargo-fuzz is not installed: running the stable harness (fuzz/tests/stable.rs)" >&2
    FUZZ_SECONDS="$secs" cargo test --release --test stable -- --ignored --nocapture
fi
