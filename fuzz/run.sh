#!/usr/bin/env bash
# Runs every fuzz target over its committed corpus for SECONDS each (default 20; CI's bound),
# starting from fuzz/corpus/TARGET (left unchanged unless FUZZ_GROW=1). A crash fails the run and
# leaves the reproducer under fuzz/artifacts/TARGET/.
# The libFuzzer seed is fixed (FUZZ_SEED, default 1) so a CI run can be repeated; vary it to explore.
# Longer on demand: `bash fuzz/run.sh 3600`, or one target: `bash fuzz/run.sh 600 log_parser`.
set -euo pipefail
cd "$(dirname "$0")"
secs="${1:-20}"
shift || true
export RUSTC_BOOTSTRAP=1
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --version 0.13.2
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo fuzz list)
fi
cargo fuzz build -O
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t"
  # New inputs go to a scratch directory (the first one given), so a run leaves the committed
  # corpus as it is; FUZZ_GROW=1 adds them to fuzz/corpus/TARGET instead.
  if [ "${FUZZ_GROW:-0}" = 1 ]; then dirs=("corpus/$t"); else
    scratch="target/scratch-corpus/$t"; rm -rf "$scratch"; mkdir -p "$scratch"; dirs=("$scratch" "corpus/$t"); fi
  echo "fuzz: $t for ${secs}s"
  cargo fuzz run -O "$t" "${dirs[@]}" -- -seed="${FUZZ_SEED:-1}" -max_total_time="$secs" -max_len=4096 -print_final_stats=1 2>&1 \
    | grep -E '^(stat::number_of_executed_units|stat::new_units_added|SUMMARY|==[0-9]+==|thread .* panicked)' || true
  if [ -n "$(ls -A "artifacts/$t" 2>/dev/null)" ]; then
    echo "fuzz: $t found a crash: fuzz/artifacts/$t" >&2
    exit 1
  fi
done
echo "fuzz: ${#targets[@]} targets clean"
