#!/usr/bin/env bash
# Reports the flash and static RAM the MinIMU-9 drivers cost on an ATmega: builds src/bin/avr_size.rs
# (MinImu9::init with detection and the seed's settings, then MinImu9::read in SI units, over a stand-in bus)
# for avr-none and runs avr-size on it, for each MCU given (default: atmega328p atmega168).
# Needs gcc-avr, avr-libc, binutils-avr and rust-src.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target_dir="$root/target/avr-sensors"
for m in ${@:-atmega328p atmega168}; do
  RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$target_dir/$m" \
    RUSTFLAGS="-C target-cpu=$m -C panic=abort" CARGO_PROFILE_RELEASE_LTO=true CARGO_PROFILE_RELEASE_OPT_LEVEL=s \
    cargo build --manifest-path "$root/Cargo.toml" -p archytas-sensors --bin avr_size --features avr-size --release \
    --target avr-none -Z build-std=core -q
  elf="$target_dir/$m/avr-none/release/avr_size.elf"
  echo "archytas-sensors on $m (MinImu9 detect + seed init + SI read):"
  avr-size "$elf"
  soft=$(avr-nm "$elf" | grep -c compiler_builtins5float || true)
  echo "compiler-builtins soft-float symbols linked: $soft"
done
