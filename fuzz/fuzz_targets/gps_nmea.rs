//! Arbitrary bytes through the firmware's NMEA reader, parser and fix assembler: never a panic,
//! every line either parsed or refused with a typed error, and whatever is parsed is in range.
#![no_main]

use archytas_gps::{parse, FixAssembler, Gate, LineReader, Sentence};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (mut reader, mut fixes) = (LineReader::new(), FixAssembler::new());
    for &b in data {
        if let Some(Ok(s)) = reader.push(b) {
            match s {
                Sentence::Gga(g) => {
                    assert!(g.time < 86_401_000 && g.lat.abs() <= 900_000_000 && g.lon.abs() <= 1_800_000_000);
                }
                Sentence::Rmc(r) => {
                    assert!(r.course_cdeg.is_none_or(|c| c < 36_000) && (1..=12).contains(&r.date.1));
                }
            }
            if let Some(fix) = fixes.push(s) {
                let _ = fix.is_usable(&Gate::default());
                let _ = fix.velocity_ne();
            }
        }
    }
    let _ = parse(data);
});
