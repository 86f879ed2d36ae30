#!/usr/bin/env bash
# Reports the flash and static RAM the math core costs on an ATmega (avr-libc float backend):
# builds src/bin/avr_size.rs for avr-none and runs avr-size on it, for each MCU given
# (default: atmega328p atmega168). Needs gcc-avr, avr-libc, binutils-avr and rust-src.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target_dir="$root/target/avr-math"
for mcu in "${@:-atmega328p atmega168}"; do
  for m in $mcu; do
    RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$target_dir/$m" \
      RUSTFLAGS="-C target-cpu=$m -C panic=abort" CARGO_PROFILE_RELEASE_LTO=true CARGO_PROFILE_RELEASE_OPT_LEVEL=s \
      cargo build --manifest-path "$root/Cargo.toml" -p archytas-math --bin avr_size --features avr-size --release \
      --target avr-none -Z build-std=core -q
    elf="$target_dir/$m/avr-none/release/avr_size.elf"
    echo "archytas-math on $m (quaternion step, DCM step + Normalize, Euler from both, compass heading, wrap):"
    avr-size "$elf"
    soft=$(avr-nm "$elf" | grep -c compiler_builtins5float || true)
    echo "compiler-builtins soft-float symbols linked: $soft"
    [ "$soft" = 0 ] || { echo "error: compiler-builtins soft-float linked; link_avr_libc! is not effective" >&2; exit 1; }
  done
done
