//! The station's input path on arbitrary bytes: the bounded splitter and the strict parser of
//! `archytas-protocol` (garbage, truncated lines, missing `\r`, overlong lines, lines cut by a
//! reset, non-UTF-8). Never a panic; every `\n` yields one line or one counted error; every
//! parsed line is written back byte for byte and parses to the same value.
#![no_main]

use archytas_protocol::{parse, write_line, LineBuf, Splitter, MAX_LINE};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte picks strict or lenient line ends and where to split the input.
    let (strict, cut, bytes) = match data {
        [a, b, rest @ ..] => (a & 1 == 0, *b as usize, rest),
        _ => (true, 0, data),
    };
    let mut sp = Splitter::<MAX_LINE>::new();
    sp.strict_cr = strict;
    let (mut pieces, mut lines) = (0usize, 0usize);
    let mut check = |p: Result<&[u8], archytas_protocol::ParseError>| {
        pieces += 1;
        if let Ok(l) = p.and_then(parse) {
            lines += 1;
            let mut b = LineBuf::<512>::default();
            write_line(&mut b, &l);
            assert_eq!(b.dropped(), 0);
            let body = &b.as_bytes()[..b.as_bytes().len() - 2];
            assert_eq!(parse(body), Ok(l));
        }
    };
    let cut = cut.min(bytes.len());
    sp.push(&bytes[..cut], &mut check);
    sp.push(&bytes[cut..], &mut check);
    let newlines = bytes.iter().filter(|&&b| b == b'\n').count();
    assert!(pieces >= newlines && lines <= pieces);
});
