//! The storage advisor measures BC7 (and BC6H) by encoding and decoding,
//! not by guessing: its reported error equals decode(encode(x)) computed
//! here independently, straight through the encoder and decoder crates.

use volscope::analysis::{check, CheckOptions, StorageOption};
use volscope::volume::{Dims, Samples, Volume};

const N: u32 = 16;

/// A smooth RGBA8 volume: every channel varies slowly, so all four are
/// "used" and BC7 (with alpha) is the candidate measured.
fn smooth_rgba_bytes() -> Vec<u8> {
    let mut d = Vec::new();
    for k in 0..N {
        for j in 0..N {
            for i in 0..N {
                let (x, y, z) = (i as f64, j as f64, k as f64);
                d.push((128.0 + 90.0 * (x * 0.1 + y * 0.05).sin()).round() as u8);
                d.push((128.0 + 90.0 * (y * 0.08 + z * 0.05).cos()).round() as u8);
                d.push(((x + y + z) * 2.0 + 20.0).round() as u8);
                d.push((250.0 - z * 4.0 - x).round() as u8);
            }
        }
    }
    d
}

fn volume(bytes: Vec<u8>) -> Volume {
    Volume::new(Dims::new(N, N, N), 4, Samples::U8(bytes.into())).unwrap()
}

fn option<'a>(opts: &'a [StorageOption], name: &str) -> &'a StorageOption {
    opts.iter()
        .find(|o| o.format == name)
        .unwrap_or_else(|| panic!("no {name} candidate in {opts:#?}"))
}

#[test]
fn smooth_rgba_gets_a_measured_bc7_candidate_and_bc7_is_chosen_when_it_fits() {
    let v = volume(smooth_rgba_bytes());
    let tol = |t: f64| CheckOptions {
        tolerance: t,
        ..Default::default()
    };
    // The tolerance is a fraction of the largest channel range (123 steps,
    // in G): 20/255 of it is 9.6 steps, room for BC7 but not for BC3.
    let r = check(&v, &tol(20.0 / 255.0));
    assert!((r.storage.tolerance - 20.0 / 255.0 * 123.0 / 255.0).abs() < 1e-6);
    let st = &r.storage;
    assert_eq!(st.used_channels, vec![0, 1, 2, 3]);
    let bc7 = option(&st.options, "BC7");
    assert_eq!(bc7.bytes_per_voxel, 1.0);
    // Stated bound: on this smooth data (at most 9 steps of 8 bits between
    // neighbours) BC7 stays within 7 steps at worst and 2 steps RMS
    // (measured here: 6 and 1.25; BC3 13 and 2.7).
    assert!(bc7.max_error <= 7.0 / 255.0, "{bc7:?}");
    assert!(bc7.rms_error <= 2.0 / 255.0, "{bc7:?}");
    assert!(
        bc7.max_error > 0.0,
        "a lossy format that measured no loss: {bc7:?}"
    );
    // BC3 is the other 1 byte/voxel RGBA candidate; BC7 beats it on colour.
    let bc3 = option(&st.options, "BC3");
    assert!(bc7.max_error < bc3.max_error, "{bc7:?} vs {bc3:?}");
    assert!(!bc3.ok, "{bc3:?}");
    assert!(bc7.ok);
    assert_eq!(st.best.as_deref(), Some("BC7"), "{st:#?}");
    assert!(st.advice.contains("BC7"), "{}", st.advice);
    // 4 bytes per voxel now, 1 suggested.
    assert_eq!(st.bytes_suggested, (N * N * N) as u64);

    // A tolerance below BC7's error leaves the uncompressed format.
    let tight = check(&v, &tol(0.5 / 255.0));
    assert!(!option(&tight.storage.options, "BC7").ok);
    assert_eq!(tight.storage.best.as_deref(), Some("RGBA8"));
}

#[test]
fn the_reported_bc7_error_is_decode_of_encode_computed_independently() {
    let bytes = smooth_rgba_bytes();
    let v = volume(bytes.clone());
    let st = check(&v, &CheckOptions::default()).storage;
    let bc7 = option(&st.options, "BC7");

    // The same slices straight through the encoder (the advisor's stated
    // settings for four used channels) and the decoder, measured in f64.
    let n = N as usize;
    let per = n * n * 4;
    let (mut max, mut sq, mut count) = (0.0f64, 0.0f64, 0u64);
    for k in 0..n {
        let slice = &bytes[k * per..(k + 1) * per];
        let surface = intel_tex_2::RgbaSurface {
            data: slice,
            width: N,
            height: N,
            stride: N * 4,
        };
        let blocks =
            intel_tex_2::bc7::compress_blocks(&intel_tex_2::bc7::alpha_basic_settings(), &surface);
        assert_eq!(blocks.len(), (n / 4) * (n / 4) * 16);
        for (b, block) in blocks.chunks_exact(16).enumerate() {
            let mut tile = [0u8; 64];
            bcdec_rs::bc7(block, &mut tile, 16);
            let (bx, by) = (b % (n / 4) * 4, b / (n / 4) * 4);
            for y in 0..4 {
                for x in 0..4 {
                    for c in 0..4 {
                        let orig = slice[((by + y) * n + bx + x) * 4 + c] as f64;
                        let dec = tile[(y * 4 + x) * 4 + c] as f64;
                        let e = (orig - dec).abs() / 255.0;
                        max = max.max(e);
                        sq += e * e;
                        count += 1;
                    }
                }
            }
        }
    }
    let rms = (sq / count as f64).sqrt();
    // The advisor reads the u8 values through f32 (as a shader does), so
    // agreement is to f32 precision, not bit for bit.
    assert!(
        (bc7.max_error - max).abs() < 1e-6,
        "{} vs {max}",
        bc7.max_error
    );
    assert!(
        (bc7.rms_error - rms).abs() < 1e-6,
        "{} vs {rms}",
        bc7.rms_error
    );
}

#[test]
fn bc6h_is_offered_for_non_negative_float_data_only() {
    let n = 8u32;
    let hdr: Vec<f32> = (0..n * n * n)
        .flat_map(|i| {
            let x = i as f32 / 512.0;
            [x * 40.0, 2.0 + x, (x * 6.0).sin() + 1.5]
        })
        .collect();
    let v = Volume::new(Dims::new(n, n, n), 3, Samples::F32(hdr.clone().into())).unwrap();
    let st = check(&v, &CheckOptions::default()).storage;
    let bc6 = option(&st.options, "BC6H");
    assert_eq!(bc6.bytes_per_voxel, 1.0);
    // Half precision on values up to 40 has steps of 1/32: BC6H, which
    // interpolates between half-float endpoints, is a little worse.
    assert!(bc6.max_error > 0.0 && bc6.max_error < 0.5, "{bc6:?}");
    let signed: Vec<f32> = hdr.iter().map(|x| x - 1.0).collect();
    let v = Volume::new(Dims::new(n, n, n), 3, Samples::F32(signed.into())).unwrap();
    let st = check(&v, &CheckOptions::default()).storage;
    assert!(st.options.iter().all(|o| o.format != "BC6H"), "{st:#?}");
    let st = check(&volume(smooth_rgba_bytes()), &CheckOptions::default()).storage;
    assert!(st.options.iter().all(|o| o.format != "BC6H"));
}
