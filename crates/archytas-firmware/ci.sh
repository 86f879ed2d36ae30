#!/usr/bin/env bash
# Firmware CI: installs the AVR toolchain (idempotent), builds the ELF for the ATmega168 and the
# ATmega328P, checks that no compiler-builtins soft-float is linked, prints the sizes, then runs the
# simavr end-to-end test (crates/archytas-firmware-sim) that also prints the cycle and stack figures,
# and the simavr bus-fault campaign.
#
# Usage (from anywhere): bash crates/archytas-firmware/ci.sh
# Env: FW_TUNED=1 builds with the tuned DCM gains; SKIP_INSTALL=1 skips apt/rustup.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [[ "${SKIP_INSTALL:-0}" != 1 ]]; then
    pkgs=(gcc-avr avr-libc binutils-avr libelf-dev libclang-dev libzstd-dev zlib1g-dev pkg-config make)
    missing=()
    for p in "${pkgs[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    if ((${#missing[@]})); then
        echo "== apt-get install ${missing[*]}"
        SUDO=""; [[ $(id -u) == 0 ]] || SUDO="sudo"
        $SUDO apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
    fi
    rustup component list --installed 2>/dev/null | grep -q '^rust-src' || rustup component add rust-src
fi

features=""
[[ "${FW_TUNED:-0}" == 1 ]] && features=",tuned"

status=0
for mcu in atmega168 atmega328p; do
    echo "== build $mcu"
    (cd "$here" && RUSTC_BOOTSTRAP=1 RUSTFLAGS="-C target-cpu=$mcu" \
        cargo build --release --features "$mcu$features" --target-dir "target/$mcu")
    elf="$here/target/$mcu/avr-none/release/archytas-firmware.elf"
    n=$(avr-nm "$elf" | grep -c compiler_builtins5float || true)
    if [[ "$n" != 0 ]]; then
        echo "FAIL: $n compiler-builtins soft-float symbols linked in $elf" >&2
        avr-nm "$elf" | grep compiler_builtins5float >&2 || true
        status=1
    else
        echo "ok: no compiler_builtins5float symbols in $mcu ELF"
    fi
    avr-size "$elf"
    # flash = text + data; static RAM = data + bss
    avr-size "$elf" | awk -v m="$mcu" 'NR==2 {printf "%s: flash %d B (budget 9900 on the 168, C 13212), static RAM %d B\n", m, $1+$2, $2+$3}'
done

echo "== build the archytas-quat measurement probe (ATmega2560: the filter does not fit the 168/328P)"
(cd "$here" && RUSTC_BOOTSTRAP=1 RUSTFLAGS="-C target-cpu=atmega2560" \
    cargo build --release --bin quat_probe --features quat-probe,avr-device/atmega2560 \
    --target-dir target/atmega2560-quat)
q="$here/target/atmega2560-quat/avr-none/release/quat_probe.elf"
avr-size "$q"
echo "note: compiler-builtins soft-float symbols in the quat probe (f64 inside archytas-quat): $(avr-nm "$q" | grep -c compiler_builtins5float || true)"

echo "== simavr end-to-end test"
(cd "$root" && cargo test -p archytas-firmware-sim --test e2e --test bus_faults -- --nocapture --test-threads 1)
exit $status
