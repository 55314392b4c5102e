//! ASTC's bounded integer sequence encoding (trits, quints and bits) and
//! the unquantization of colour and weight values (Khronos Data Format
//! Specification 1.3, §23.12–23.15 and §23.18).

/// Levels of the 21 quantization modes, in the order ASTC numbers them.
pub const LEVELS: [u32; 21] = [
    2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 80, 96, 128, 160, 192, 256,
];

/// (bits, trits, quints) of a quantization mode.
pub fn encoding(q: usize) -> (u32, bool, bool) {
    match LEVELS[q] {
        3 => (0, true, false),
        5 => (0, false, true),
        6 => (1, true, false),
        10 => (1, false, true),
        12 => (2, true, false),
        20 => (2, false, true),
        24 => (3, true, false),
        40 => (3, false, true),
        48 => (4, true, false),
        80 => (4, false, true),
        96 => (5, true, false),
        160 => (5, false, true),
        192 => (6, true, false),
        n => (n.trailing_zeros(), false, false),
    }
}

/// Bits that `count` values of mode `q` take.
pub fn bit_count(count: u32, q: usize) -> u32 {
    let (b, t, qn) = encoding(q);
    let mut n = count * b;
    if t {
        n += (8 * count).div_ceil(5);
    }
    if qn {
        n += (7 * count).div_ceil(3);
    }
    n
}

/// Reads bits from a 128-bit block, least significant first.
pub struct Bits {
    pub v: u128,
}

impl Bits {
    /// `n` bits (up to 32) from bit `at`; bits past 127 read as 0.
    pub fn get(&self, at: u32, n: u32) -> u32 {
        if n == 0 || at >= 128 {
            return 0;
        }
        let x = self.v >> at;
        let mask = if n >= 32 {
            u32::MAX as u128
        } else {
            (1u128 << n) - 1
        };
        (x & mask) as u32
    }
}

fn trits(t: u32) -> [u32; 5] {
    let bit = |i: u32| (t >> i) & 1;
    let (c, t4, t3);
    if (t >> 2) & 7 == 7 {
        c = (((t >> 5) & 7) << 2) | (t & 3);
        t4 = 2;
        t3 = 2;
    } else {
        c = t & 0x1F;
        if (t >> 5) & 3 == 3 {
            t4 = 2;
            t3 = bit(7);
        } else {
            t4 = bit(7);
            t3 = (t >> 5) & 3;
        }
    }
    let cb = |i: u32| (c >> i) & 1;
    let (t2, t1, t0);
    if c & 3 == 3 {
        t2 = 2;
        t1 = cb(4);
        t0 = (cb(3) << 1) | (cb(2) & !cb(3) & 1);
    } else if (c >> 2) & 3 == 3 {
        t2 = 2;
        t1 = 2;
        t0 = c & 3;
    } else {
        t2 = cb(4);
        t1 = (c >> 2) & 3;
        t0 = (cb(1) << 1) | (cb(0) & !cb(1) & 1);
    }
    [t0, t1, t2, t3, t4]
}

fn quints(q: u32) -> [u32; 3] {
    let bit = |i: u32| (q >> i) & 1;
    if (q >> 1) & 3 == 3 && (q >> 5) & 3 == 0 {
        let q2 = (bit(0) << 2) | ((bit(4) & !bit(0) & 1) << 1) | (bit(3) & !bit(0) & 1);
        return [4, 4, q2];
    }
    let (q2, c);
    if (q >> 1) & 3 == 3 {
        q2 = 4;
        c = (((q >> 3) & 3) << 3) | ((!(q >> 5) & 3) << 1) | bit(0);
    } else {
        q2 = (q >> 5) & 3;
        c = q & 0x1F;
    }
    let (q1, q0) = if c & 7 == 5 {
        (4, (c >> 3) & 3)
    } else {
        ((c >> 3) & 3, c & 7)
    };
    [q0, q1, q2]
}

/// Decode `count` values of mode `q` starting at bit `at` of `b`.
pub fn decode(b: &Bits, mut at: u32, count: usize, q: usize) -> Vec<u32> {
    let (nb, t, qn) = encoding(q);
    let mut out = Vec::with_capacity(count);
    if t {
        while out.len() < count {
            let mut m = [0u32; 5];
            let mut tb = 0u32;
            let widths = [2u32, 2, 1, 2, 1];
            let mut shift = 0;
            // A short last block reads only the bits of the values it has;
            // the rest of its trit bits are 0 (§23.12).
            let have = (count - out.len()).min(5);
            for (i, w) in widths.iter().enumerate().take(have) {
                m[i] = b.get(at, nb);
                at += nb;
                tb |= b.get(at, *w) << shift;
                at += w;
                shift += w;
            }
            for (i, tv) in trits(tb).iter().enumerate() {
                if out.len() < count {
                    out.push((tv << nb) | m[i]);
                }
            }
        }
    } else if qn {
        while out.len() < count {
            let mut m = [0u32; 3];
            let mut qb = 0u32;
            let widths = [3u32, 2, 2];
            let mut shift = 0;
            let have = (count - out.len()).min(3);
            for (i, w) in widths.iter().enumerate().take(have) {
                m[i] = b.get(at, nb);
                at += nb;
                qb |= b.get(at, *w) << shift;
                at += w;
                shift += w;
            }
            for (i, qv) in quints(qb).iter().enumerate() {
                if out.len() < count {
                    out.push((qv << nb) | m[i]);
                }
            }
        }
    } else {
        for _ in 0..count {
            out.push(b.get(at, nb));
            at += nb;
        }
    }
    out
}

/// Replicate the `from` low bits of `v` to fill `to` bits.
fn replicate(v: u32, from: u32, to: u32) -> u32 {
    if from == 0 {
        return 0;
    }
    let mut out = 0u32;
    let mut have = 0;
    while have < to {
        out = (out << from) | v;
        have += from;
    }
    out >> (have - to)
}

/// A colour value of mode `q` in 0..=255 (§23.15).
pub fn unquantize_colour(v: u32, q: usize) -> u32 {
    let (nb, t, qn) = encoding(q);
    if !t && !qn {
        return replicate(v, nb, 8);
    }
    let m = v & ((1 << nb) - 1);
    let d = v >> nb;
    let bit = |i: u32| (m >> i) & 1;
    let a = if m & 1 == 1 { 0x1FF } else { 0 };
    let (b, c) = match (t, nb) {
        (true, 1) => (0, 204),
        (true, 2) => (bit(1) * 0b100010110, 93),
        (true, 3) => (bit(2) * 0b100001010 + bit(1) * 0b010000101, 44),
        (true, 4) => (
            bit(3) * 0b100000100 + bit(2) * 0b010000010 + bit(1) * 0b001000001,
            22,
        ),
        (true, 5) => (
            bit(4) * 0b100000010
                + bit(3) * 0b010000001
                + bit(2) * 0b001000000
                + bit(1) * 0b000100000,
            11,
        ),
        (true, _) => (
            bit(5) * 0b100000000
                + bit(4) * 0b010000000
                + bit(3) * 0b001000000
                + bit(2) * 0b000100000
                + bit(1) * 0b000010000,
            5,
        ),
        (false, 1) => (0, 113),
        (false, 2) => (bit(1) * 0b100001100, 54),
        (false, 3) => (bit(2) * 0b100000101 + bit(1) * 0b010000010, 26),
        (false, 4) => (
            bit(3) * 0b100000010 + bit(2) * 0b010000001 + bit(1) * 0b001000000,
            13,
        ),
        (false, _) => (
            bit(4) * 0b100000000
                + bit(3) * 0b010000000
                + bit(2) * 0b001000000
                + bit(1) * 0b000100000,
            6,
        ),
    };
    let mut x = d * c + b;
    x ^= a;
    (a & 0x80) | (x >> 2)
}

/// A weight value of mode `q` in 0..=64 (§23.18).
pub fn unquantize_weight(v: u32, q: usize) -> u32 {
    let (nb, t, qn) = encoding(q);
    let w = if !t && !qn {
        replicate(v, nb, 6)
    } else if nb == 0 {
        if t {
            [0, 32, 63][v as usize]
        } else {
            [0, 16, 32, 47, 63][v as usize]
        }
    } else {
        let m = v & ((1 << nb) - 1);
        let d = v >> nb;
        let bit = |i: u32| (m >> i) & 1;
        let a = if m & 1 == 1 { 0x7F } else { 0 };
        let (b, c) = match (t, nb) {
            (true, 1) => (0, 50),
            (true, 2) => (bit(1) * 0b1000101, 23),
            (true, _) => (bit(2) * 0b1000010 + bit(1) * 0b0100001, 11),
            (false, 1) => (0, 28),
            (false, _) => (bit(1) * 0b1000010, 13),
        };
        let mut x = d * c + b;
        x ^= a;
        (a & 0x20) | (x >> 2)
    };
    if w > 32 {
        w + 1
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unquantized_tables_match_the_spec() {
        // §23.18's table for weights of 6 levels, in ISE order.
        let w6: Vec<u32> = (0..6).map(|v| unquantize_weight(v, 4)).collect();
        assert_eq!(w6, [0, 64, 12, 52, 25, 39]);
        let w3: Vec<u32> = (0..3).map(|v| unquantize_weight(v, 1)).collect();
        assert_eq!(w3, [0, 32, 64]);
        // Bits only: replication.
        assert_eq!(unquantize_weight(1, 0), 64);
        assert_eq!(unquantize_colour(31, 11), 255);
        assert_eq!(unquantize_colour(0, 20), 0);
        // Every colour mode maps its values onto 0..=255, the ends included,
        // and every weight mode onto 0..=64.
        // Colours use 6 levels or more.
        for (q, &levels) in LEVELS.iter().enumerate().skip(4) {
            let mut vals: Vec<u32> = (0..levels).map(|v| unquantize_colour(v, q)).collect();
            vals.sort_unstable();
            vals.dedup();
            assert_eq!(vals.len() as u32, levels, "colour mode {q}");
            assert_eq!(
                (vals[0], *vals.last().unwrap()),
                (0, 255),
                "colour mode {q}"
            );
        }
        for (q, &levels) in LEVELS.iter().enumerate().take(12) {
            let mut vals: Vec<u32> = (0..levels).map(|v| unquantize_weight(v, q)).collect();
            vals.sort_unstable();
            vals.dedup();
            assert_eq!(vals.len() as u32, levels, "weight mode {q}");
            assert_eq!((vals[0], *vals.last().unwrap()), (0, 64), "weight mode {q}");
        }
    }

    /// Unquantizing each value of each colour mode in `spec` gives the
    /// spec's table: (mode, values in ISE order).
    fn check_colour_tables(spec: &[(usize, &[u32])]) {
        for &(q, want) in spec {
            let got: Vec<u32> = (0..want.len() as u32)
                .map(|v| unquantize_colour(v, q))
                .collect();
            assert_eq!(got, want, "mode {q} ({} levels)", LEVELS[q]);
        }
    }

    /// The spec's colour unquantization tables (§23.15, in ISE order) of
    /// modes 4 to 12, as printed in the Khronos specification and astcenc.
    #[test]
    fn colour_unquantization_matches_the_spec_tables_of_modes_4_to_12() {
        const SPEC: [(usize, &[u32]); 9] = [
            (4, &[0, 255, 51, 204, 102, 153]),
            (5, &[0, 36, 73, 109, 146, 182, 219, 255]),
            (6, &[0, 255, 28, 227, 56, 199, 84, 171, 113, 142]),
            (7, &[0, 255, 69, 186, 23, 232, 92, 163, 46, 209, 116, 139]),
            (
                8,
                &[
                    0, 17, 34, 51, 68, 85, 102, 119, 136, 153, 170, 187, 204, 221, 238, 255,
                ],
            ),
            (
                9,
                &[
                    0, 255, 67, 188, 13, 242, 80, 175, 27, 228, 94, 161, 40, 215, 107, 148, 54,
                    201, 121, 134,
                ],
            ),
            (
                10,
                &[
                    0, 255, 33, 222, 66, 189, 99, 156, 11, 244, 44, 211, 77, 178, 110, 145, 22,
                    233, 55, 200, 88, 167, 121, 134,
                ],
            ),
            (
                11,
                &[
                    0, 8, 16, 24, 33, 41, 49, 57, 66, 74, 82, 90, 99, 107, 115, 123, 132, 140, 148,
                    156, 165, 173, 181, 189, 198, 206, 214, 222, 231, 239, 247, 255,
                ],
            ),
            (
                12,
                &[
                    0, 255, 32, 223, 65, 190, 97, 158, 6, 249, 39, 216, 71, 184, 104, 151, 13, 242,
                    45, 210, 78, 177, 110, 145, 19, 236, 52, 203, 84, 171, 117, 138, 26, 229, 58,
                    197, 91, 164, 123, 132,
                ],
            ),
        ];
        check_colour_tables(&SPEC);
    }

    /// The spec's colour unquantization tables (§23.15, in ISE order) of
    /// modes 13 to 17, as printed in the Khronos specification and astcenc.
    #[test]
    fn colour_unquantization_matches_the_spec_tables_of_modes_13_to_17() {
        const SPEC: [(usize, &[u32]); 5] = [
            (
                13,
                &[
                    0, 255, 16, 239, 32, 223, 48, 207, 65, 190, 81, 174, 97, 158, 113, 142, 5, 250,
                    21, 234, 38, 217, 54, 201, 70, 185, 86, 169, 103, 152, 119, 136, 11, 244, 27,
                    228, 43, 212, 59, 196, 76, 179, 92, 163, 108, 147, 124, 131,
                ],
            ),
            (
                14,
                &[
                    0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60, 65, 69, 73, 77,
                    81, 85, 89, 93, 97, 101, 105, 109, 113, 117, 121, 125, 130, 134, 138, 142, 146,
                    150, 154, 158, 162, 166, 170, 174, 178, 182, 186, 190, 195, 199, 203, 207, 211,
                    215, 219, 223, 227, 231, 235, 239, 243, 247, 251, 255,
                ],
            ),
            (
                15,
                &[
                    0, 255, 16, 239, 32, 223, 48, 207, 64, 191, 80, 175, 96, 159, 112, 143, 3, 252,
                    19, 236, 35, 220, 51, 204, 67, 188, 83, 172, 100, 155, 116, 139, 6, 249, 22,
                    233, 38, 217, 54, 201, 71, 184, 87, 168, 103, 152, 119, 136, 9, 246, 25, 230,
                    42, 213, 58, 197, 74, 181, 90, 165, 106, 149, 122, 133, 13, 242, 29, 226, 45,
                    210, 61, 194, 77, 178, 93, 162, 109, 146, 125, 130,
                ],
            ),
            (
                16,
                &[
                    0, 255, 8, 247, 16, 239, 24, 231, 32, 223, 40, 215, 48, 207, 56, 199, 64, 191,
                    72, 183, 80, 175, 88, 167, 96, 159, 104, 151, 112, 143, 120, 135, 2, 253, 10,
                    245, 18, 237, 26, 229, 35, 220, 43, 212, 51, 204, 59, 196, 67, 188, 75, 180,
                    83, 172, 91, 164, 99, 156, 107, 148, 115, 140, 123, 132, 5, 250, 13, 242, 21,
                    234, 29, 226, 37, 218, 45, 210, 53, 202, 61, 194, 70, 185, 78, 177, 86, 169,
                    94, 161, 102, 153, 110, 145, 118, 137, 126, 129,
                ],
            ),
            (
                17,
                &[
                    0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40,
                    42, 44, 46, 48, 50, 52, 54, 56, 58, 60, 62, 64, 66, 68, 70, 72, 74, 76, 78, 80,
                    82, 84, 86, 88, 90, 92, 94, 96, 98, 100, 102, 104, 106, 108, 110, 112, 114,
                    116, 118, 120, 122, 124, 126, 129, 131, 133, 135, 137, 139, 141, 143, 145, 147,
                    149, 151, 153, 155, 157, 159, 161, 163, 165, 167, 169, 171, 173, 175, 177, 179,
                    181, 183, 185, 187, 189, 191, 193, 195, 197, 199, 201, 203, 205, 207, 209, 211,
                    213, 215, 217, 219, 221, 223, 225, 227, 229, 231, 233, 235, 237, 239, 241, 243,
                    245, 247, 249, 251, 253, 255,
                ],
            ),
        ];
        check_colour_tables(&SPEC);
    }

    /// The spec's colour unquantization tables (§23.15, in ISE order) of
    /// modes 18 to 20, as printed in the Khronos specification and astcenc.
    #[test]
    fn colour_unquantization_matches_the_spec_tables_of_modes_18_to_20() {
        const SPEC: [(usize, &[u32]); 3] = [
            (
                18,
                &[
                    0, 255, 8, 247, 16, 239, 24, 231, 32, 223, 40, 215, 48, 207, 56, 199, 64, 191,
                    72, 183, 80, 175, 88, 167, 96, 159, 104, 151, 112, 143, 120, 135, 1, 254, 9,
                    246, 17, 238, 25, 230, 33, 222, 41, 214, 49, 206, 57, 198, 65, 190, 73, 182,
                    81, 174, 89, 166, 97, 158, 105, 150, 113, 142, 121, 134, 3, 252, 11, 244, 19,
                    236, 27, 228, 35, 220, 43, 212, 51, 204, 59, 196, 67, 188, 75, 180, 83, 172,
                    91, 164, 99, 156, 107, 148, 115, 140, 123, 132, 4, 251, 12, 243, 20, 235, 28,
                    227, 36, 219, 44, 211, 52, 203, 60, 195, 68, 187, 76, 179, 84, 171, 92, 163,
                    100, 155, 108, 147, 116, 139, 124, 131, 6, 249, 14, 241, 22, 233, 30, 225, 38,
                    217, 46, 209, 54, 201, 62, 193, 70, 185, 78, 177, 86, 169, 94, 161, 102, 153,
                    110, 145, 118, 137, 126, 129,
                ],
            ),
            (
                19,
                &[
                    0, 255, 4, 251, 8, 247, 12, 243, 16, 239, 20, 235, 24, 231, 28, 227, 32, 223,
                    36, 219, 40, 215, 44, 211, 48, 207, 52, 203, 56, 199, 60, 195, 64, 191, 68,
                    187, 72, 183, 76, 179, 80, 175, 84, 171, 88, 167, 92, 163, 96, 159, 100, 155,
                    104, 151, 108, 147, 112, 143, 116, 139, 120, 135, 124, 131, 1, 254, 5, 250, 9,
                    246, 13, 242, 17, 238, 21, 234, 25, 230, 29, 226, 33, 222, 37, 218, 41, 214,
                    45, 210, 49, 206, 53, 202, 57, 198, 61, 194, 65, 190, 69, 186, 73, 182, 77,
                    178, 81, 174, 85, 170, 89, 166, 93, 162, 97, 158, 101, 154, 105, 150, 109, 146,
                    113, 142, 117, 138, 121, 134, 125, 130, 2, 253, 6, 249, 10, 245, 14, 241, 18,
                    237, 22, 233, 26, 229, 30, 225, 34, 221, 38, 217, 42, 213, 46, 209, 50, 205,
                    54, 201, 58, 197, 62, 193, 66, 189, 70, 185, 74, 181, 78, 177, 82, 173, 86,
                    169, 90, 165, 94, 161, 98, 157, 102, 153, 106, 149, 110, 145, 114, 141, 118,
                    137, 122, 133, 126, 129,
                ],
            ),
            (
                20,
                &[
                    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21,
                    22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41,
                    42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61,
                    62, 63, 64, 65, 66, 67, 68, 69, 70, 71, 72, 73, 74, 75, 76, 77, 78, 79, 80, 81,
                    82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95, 96, 97, 98, 99, 100,
                    101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113, 114, 115, 116,
                    117, 118, 119, 120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132,
                    133, 134, 135, 136, 137, 138, 139, 140, 141, 142, 143, 144, 145, 146, 147, 148,
                    149, 150, 151, 152, 153, 154, 155, 156, 157, 158, 159, 160, 161, 162, 163, 164,
                    165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176, 177, 178, 179, 180,
                    181, 182, 183, 184, 185, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196,
                    197, 198, 199, 200, 201, 202, 203, 204, 205, 206, 207, 208, 209, 210, 211, 212,
                    213, 214, 215, 216, 217, 218, 219, 220, 221, 222, 223, 224, 225, 226, 227, 228,
                    229, 230, 231, 232, 233, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244,
                    245, 246, 247, 248, 249, 250, 251, 252, 253, 254, 255,
                ],
            ),
        ];
        check_colour_tables(&SPEC);
    }

    /// The spec's weight unquantization (§23.18, in ISE order), as printed
    /// in astcenc's tables.
    #[test]
    fn weight_unquantization_matches_the_spec_tables() {
        const SPEC_W: [&[u32]; 12] = [
            &[0, 64],
            &[0, 32, 64],
            &[0, 21, 43, 64],
            &[0, 16, 32, 48, 64],
            &[0, 64, 12, 52, 25, 39],
            &[0, 9, 18, 27, 37, 46, 55, 64],
            &[0, 64, 7, 57, 14, 50, 21, 43, 28, 36],
            &[0, 64, 17, 47, 5, 59, 23, 41, 11, 53, 28, 36],
            &[0, 4, 8, 12, 17, 21, 25, 29, 35, 39, 43, 47, 52, 56, 60, 64],
            &[
                0, 64, 16, 48, 3, 61, 19, 45, 6, 58, 23, 41, 9, 55, 26, 38, 13, 51, 29, 35,
            ],
            &[
                0, 64, 8, 56, 16, 48, 24, 40, 2, 62, 11, 53, 19, 45, 27, 37, 5, 59, 13, 51, 22, 42,
                30, 34,
            ],
            &[
                0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 34, 36, 38, 40, 42, 44,
                46, 48, 50, 52, 54, 56, 58, 60, 62, 64,
            ],
        ];
        for (q, want) in SPEC_W.iter().enumerate() {
            let got: Vec<u32> = (0..want.len() as u32)
                .map(|v| unquantize_weight(v, q))
                .collect();
            assert_eq!(&got, want, "mode {q} ({} levels)", LEVELS[q]);
        }
    }

    #[test]
    fn trit_and_quint_packings_decode_every_value() {
        // Every trit block value 0..243 and quint block value 0..125 must
        // come out of some 8- (7-) bit code.
        let mut seen = std::collections::HashSet::new();
        for t in 0..256u32 {
            let v = trits(t);
            seen.insert(v.iter().rev().fold(0, |a, &x| a * 3 + x));
        }
        assert_eq!(seen.len(), 243);
        let mut seen = std::collections::HashSet::new();
        for q in 0..128u32 {
            let v = quints(q);
            assert!(v.iter().all(|&x| x < 5));
            seen.insert(v.iter().rev().fold(0, |a, &x| a * 5 + x));
        }
        assert_eq!(seen.len(), 125);
    }
}
