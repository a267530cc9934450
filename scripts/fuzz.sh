#!/usr/bin/env bash
# Coverage-guided fuzzing of FARE's decoders of untrusted bytes with AFL++ (cargo-afl, on the
# stable toolchain). The targets are in tests/fuzz/src/lib.rs, their seeds in
# tests/fuzz/corpus/<target>/.
#
#   scripts/fuzz.sh [TARGET…]    fuzz each target (default: all) for about FARE_FUZZ_EXECS
#                                inputs (default 1000000), one after the other, then print a
#                                table: executions, crashes, hangs, corpus size, seconds
#   scripts/fuzz.sh --list       the targets
#
# Installs cargo-afl (crates.io; ≈ 1 min, it builds AFL++ from its bundled source) if missing. Findings stay in
# $FARE_FUZZ_OUT/<target>/default/{crashes,hangs}/ (default: target/fuzz-out): replay one with
#   $FARE_FUZZ_TARGET_DIR/debug/fare-fuzz TARGET < FILE
# The instrumented build has its own target dir (FARE_FUZZ_TARGET_DIR, default target/afl) so
# it never invalidates the normal build. Not part of scripts/test.sh; `cargo test -p fare-fuzz`
# is the seconds-long smoke run of every target that is.
set -euo pipefail
cd "$(dirname "$0")/.."

AFL_VERSION=0.18.2
execs="${FARE_FUZZ_EXECS:-1000000}"
out="${FARE_FUZZ_OUT:-target/fuzz-out}"
build="${FARE_FUZZ_TARGET_DIR:-target/afl}"

if ! cargo afl --version 2>/dev/null | grep -q "$AFL_VERSION"; then
  echo "== installing cargo-afl $AFL_VERSION"
  cargo install cargo-afl --version "$AFL_VERSION" --locked
fi
# Installing cargo-afl builds its AFL++ for the current rustc; after a toolchain change, rebuild.
# (`afl-fuzz -h` exits 1: read its text, not its status.)
if ! { cargo afl fuzz -h 2>&1 || true; } | grep -q "afl-fuzz.*options"; then
  echo "== building AFL++ for cargo-afl"
  cargo afl config --build --force
fi

echo "== instrumented build (dev profile: overflow checks and debug assertions on)"
CARGO_TARGET_DIR="$build" cargo afl build -p fare-fuzz --features afl --bin fare-fuzz
bin="$build/debug/fare-fuzz"

if [ "${1:-}" = "--list" ]; then
  "$bin" --list
  exit 0
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(ls tests/fuzz/corpus)
fi

# A shared machine: no CPU pinning, no frequency check, no core_pattern change needed.
export AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_NO_AFFINITY=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1
mkdir -p "$out"
report="$out/report.tsv"
printf 'target\texecs_done\tcrashes\thangs\tcorpus\tseconds\texecs_per_sec\n' >"$report"
for t in "${targets[@]}"; do
  [ -d "tests/fuzz/corpus/$t" ] || { echo "fuzz: no target $t (see --list)" >&2; exit 2; }
  echo "== $t: about $execs inputs"
  rm -rf "${out:?}/$t"
  mkdir -p "$out/$t/scratch"
  start=$(date +%s)
  FARE_FUZZ_SCRATCH="$out/$t/scratch" \
    cargo afl fuzz -E "$execs" -i "tests/fuzz/corpus/$t" -o "$out/$t" -- "$bin" "$t" \
    >"$out/$t/afl.log" 2>&1 || { tail -30 "$out/$t/afl.log"; exit 1; }
  stats="$out/$t/default/fuzzer_stats"
  get() { awk -F' *: *' -v k="$1" '$1 == k { print $2 }' "$stats"; }
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "$(get execs_done)" "$(get saved_crashes)" \
    "$(get saved_hangs)" "$(get corpus_count)" "$(($(date +%s) - start))" "$(get execs_per_sec)" |
    tee -a "$report"
done
echo "== report: $report"
column -t -s $'\t' "$report"
