//! Files written by Pillow and OpenEXR (tests/data/make_pillow_fixtures.py)
//! load with the values their writer was given: value(i, j, k) = i + 10j
//! (+ 100k or + 40k as the script says), never compared with volscope's own
//! output.

use std::path::PathBuf;
use volscope::formats::{load, LoadOptions};
use volscope::volume::{Dims, SampleType, Volume};

fn fixture(name: &str) -> Volume {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    load(&p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn pattern(i: u32, j: u32) -> f32 {
    (i + 10 * j) as f32
}

#[test]
fn pillow_dds_grey_and_rgba() {
    let v = fixture("pillow_l8.dds");
    assert_eq!(
        (v.dims(), v.channels, v.sample_type()),
        (Dims::new(8, 6, 1), 1, SampleType::U8)
    );
    let v4 = fixture("pillow_rgba8.dds");
    assert_eq!(v4.channels, 4);
    for j in 0..6 {
        for i in 0..8 {
            assert_eq!(v.value(i, j, 0, 0) * 255.0, pattern(i, j));
            for c in 0..3u8 {
                assert_eq!(
                    v4.value(i, j, 0, c) * 255.0,
                    pattern(i, j) + c as f32,
                    "({i},{j}) channel {c}"
                );
            }
            assert_eq!(v4.value(i, j, 0, 3), 1.0);
        }
    }
}

#[test]
fn pillow_png_stack_and_16_bit_png() {
    let v = fixture("pillow_stack");
    assert_eq!(v.dims(), Dims::new(8, 6, 3));
    let u = fixture("pillow_u16.png");
    assert_eq!(u.sample_type(), SampleType::U16);
    for k in 0..3 {
        for j in 0..6 {
            for i in 0..8 {
                assert_eq!(
                    (v.value(i, j, k, 0) * 255.0).round(),
                    pattern(i, j) + 40.0 * k as f32
                );
            }
        }
    }
    for j in 0..6 {
        for i in 0..8 {
            assert_eq!(
                (u.value(i, j, 0, 0) * 65535.0).round(),
                100.0 * pattern(i, j)
            );
        }
    }
}

#[test]
fn openexr_f32_grey_and_f16_rgb() {
    let y = fixture("openexr_f32_y.exr");
    assert_eq!((y.channels, y.sample_type()), (1, SampleType::F32));
    let rgb = fixture("openexr_f16_rgb.exr");
    assert_eq!((rgb.channels, rgb.sample_type()), (3, SampleType::F16));
    for j in 0..6 {
        for i in 0..8 {
            assert_eq!(y.value(i, j, 0, 0), pattern(i, j) + 0.5);
            for c in 0..3u8 {
                assert_eq!(rgb.value(i, j, 0, c), pattern(i, j) + c as f32);
            }
        }
    }
}
