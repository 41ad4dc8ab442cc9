#!/usr/bin/env bash
# Coverage-guided fuzzing (nightly libFuzzer, cargo-fuzz), a bounded time per
# target. The seed corpus in codegen/fuzz/corpus is read; new inputs go to a
# temporary directory (copy the interesting ones into the corpus by hand).
# The parse corpus is replayed on stable by `cargo test` (codegen/tests/suite/reliability.rs).
#   FUZZ_SECONDS=300 scripts/fuzz.sh      # default 30 s per target
# Not part of `.ci/run` by default (two ASAN builds of the whole graph take
# longer than CI's budget); `.ci/run` calls it when FUZZ_SECONDS is set.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
fuzz_seconds="${FUZZ_SECONDS:-30}"
fuzz_out="$(mktemp -d)"
trap 'rm -rf "$fuzz_out"' EXIT
cd codegen/fuzz
cargo +nightly fuzz build parse
cargo +nightly fuzz build generate_compare
mkdir -p "$fuzz_out/parse" "$fuzz_out/generate_compare"
cargo +nightly fuzz run parse "$fuzz_out/parse" corpus/parse -- -max_total_time="$fuzz_seconds"
cargo +nightly fuzz run generate_compare "$fuzz_out/generate_compare" corpus/generate_compare -- \
    -max_total_time="$fuzz_seconds" -max_len=17
