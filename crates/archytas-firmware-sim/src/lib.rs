//! Test-only crate: see `tests/e2e.rs`. It runs the firmware ELF that
//! `crates/archytas-firmware/ci.sh` builds (the test fails with a message when it is missing)
//! under simavr, through `simavr-ffi`.
