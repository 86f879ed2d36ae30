//! Comma-separated fields and fixed-point decimal numbers, by hand and in integers, written for
//! code size on an 8-bit MCU (one out-of-line number parser, fields found in one pass).

/// The most fields a GGA or RMC sentence has (GGA: 14 after the address).
const MAX_FIELDS: usize = 16;

/// The fields of a sentence body (after the address), split at commas once.
pub(crate) struct Fields<'a> {
    body: &'a [u8],
    /// Start of field i; field i ends one byte before `starts[i + 1]` (or at the end).
    starts: [u8; MAX_FIELDS + 1],
    count: u8,
}

impl<'a> Fields<'a> {
    pub(crate) fn new(body: &'a [u8]) -> Self {
        let mut starts = [0u8; MAX_FIELDS + 1];
        let mut count = 1u8;
        for (i, &b) in body.iter().enumerate() {
            if b == b',' && usize::from(count) < MAX_FIELDS {
                starts[usize::from(count)] = i as u8 + 1;
                count += 1;
            }
        }
        starts[usize::from(count)] = body.len() as u8 + 1;
        Self { body, starts, count }
    }
    /// Field `i` (possibly empty), or `None` when the sentence has fewer fields.
    pub(crate) fn get(&self, i: usize) -> Option<&'a [u8]> {
        if i >= usize::from(self.count) {
            return None;
        }
        let (a, b) = (usize::from(self.starts[i]), usize::from(self.starts[i + 1]) - 1);
        self.body.get(a..b)
    }
}

/// `digits[.digits]` as an integer in units of 10^-`decimals` (fraction digits beyond are
/// truncated, missing ones are zeros); `None` for an empty or malformed field or a value beyond
/// `u32`.
#[inline(never)]
pub(crate) fn decimal(f: &[u8], decimals: u8) -> Option<u32> {
    let (mut v, mut left, mut point, mut digits) = (0u32, decimals, false, 0u8);
    for &b in f {
        if b == b'.' && !point {
            point = true;
            continue;
        }
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        digits += 1;
        if point {
            if left == 0 {
                continue;
            }
            left -= 1;
        }
        if v > 429_496_728 {
            return None;
        }
        v = v * 10 + u32::from(d);
    }
    if digits == 0 {
        return None;
    }
    while left > 0 {
        if v > 429_496_728 {
            return None;
        }
        v *= 10;
        left -= 1;
    }
    Some(v)
}
