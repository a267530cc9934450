#!/usr/bin/env bash
# Sets up everything the tests need and runs the whole suite. Safe to run on a fresh machine
# with a Rust toolchain: it installs what is missing and reuses what is there.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== build (binaries, examples, benchmarks)"
cargo build --workspace --bins --examples --benches

echo "== tests"
cargo test --workspace
