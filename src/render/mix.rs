//! Channels shown each in its own colour and added, as fluorescence
//! microscopy composites them (OMERO, napari's additive blending): the
//! display a multichannel image's `omero` metadata asks for.
//!
//! The optical model keeps the renderer's: every channel is a medium of its
//! own. Channel i's window maps its value to w_i in [0, 1], the transfer
//! function's opacity curve at w_i gives its extinction τ_i, and it emits its
//! colour c_i. Media that share a point add their extinction, and the light
//! they emit is the extinction-weighted mean of their colours:
//! τ = Σ τ_i, E = Σ τ_i c_i / τ. One channel alone is the scalar path with a
//! single-colour transfer function, which is how the tests hold this mode to
//! the f64 reference.

use crate::volume::{SampleType, Volume};
use serde::{Deserialize, Serialize};

/// The colour and window of up to four channels, in shader-visible units
/// (unorm integers in [0, 1], other samples as stored).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelMix {
    /// Linear RGB per channel.
    pub colours: [[f32; 3]; 4],
    /// (value shown black, value shown at full colour) per channel.
    pub windows: [[f32; 2]; 4],
}

impl Default for ChannelMix {
    /// Red, green, blue and grey over [0, 1]: the colours of a file that
    /// names none.
    fn default() -> Self {
        Self {
            colours: [
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 1.0, 1.0],
            ],
            windows: [[0.0, 1.0]; 4],
        }
    }
}

impl ChannelMix {
    /// The file's colours and windows (`Volume::channel_display`), with the
    /// defaults for what it leaves out: each channel's own value range for a
    /// missing window, [`ChannelMix::default`]'s colour for a missing colour.
    pub fn for_volume(v: &Volume) -> Self {
        let mut m = Self::default();
        let scale = if v.normalized {
            norm_max(v.sample_type())
        } else {
            1.0
        };
        let stats = v.stats();
        for c in 0..(v.channels as usize).min(4) {
            let d = v.channel_display.get(c);
            if let Some(rgb) = d.and_then(|d| d.colour) {
                m.colours[c] = rgb.map(super::texels::srgb_to_linear);
            }
            let window = d
                .and_then(|d| d.window)
                .map(|[lo, hi]| [lo / scale, hi / scale]);
            let window = window.or_else(|| stats.get(c).map(|s| [s.min, s.max]));
            if let Some([lo, hi]) = window.filter(|[lo, hi]| hi > lo) {
                m.windows[c] = [lo as f32, hi as f32];
            }
        }
        m
    }

    /// Channel i's value as its window's fraction, clamped to [0, 1]; NaN
    /// reads as 0.
    pub fn weight(&self, i: usize, value: f64) -> f64 {
        let [lo, hi] = self.windows[i].map(f64::from);
        let w = (value - lo) / (hi - lo);
        if w.is_nan() {
            0.0
        } else {
            w.clamp(0.0, 1.0)
        }
    }

    /// The uniform rows the shaders read: colours as columns of a 4×4
    /// matrix, then each window's low end and 1 / width.
    pub fn uniform_rows(&self) -> ([[f32; 4]; 4], [f32; 4], [f32; 4]) {
        let colour = self.colours.map(|[r, g, b]| [r, g, b, 0.0]);
        let lo = self.windows.map(|w| w[0]);
        let inv = self
            .windows
            .map(|[l, h]| if h > l { 1.0 / (h - l) } else { 0.0 });
        (colour, lo, inv)
    }
}

/// The integer a normalized sample type reads as 1 (floats: 1).
fn norm_max(t: SampleType) -> f64 {
    match t {
        SampleType::U8 => 255.0,
        SampleType::I8 => 127.0,
        SampleType::U16 => 65535.0,
        SampleType::I16 => 32767.0,
        SampleType::F16 | SampleType::F32 => 1.0,
    }
}

/// Linear to sRGB-encoded 8-bit, clamped to [0, 1] first, as
/// [`super::readback::to_srgb8`] encodes an image.
pub fn linear_to_srgb8(c: f32) -> u8 {
    (super::readback::linear_to_srgb(c) * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{ChannelDisplay, Dims, Samples};

    #[test]
    fn a_files_colours_and_windows_are_read_in_shader_units() {
        let dims = Dims::new(2, 1, 1);
        let mut v = Volume::new(dims, 2, Samples::U16(vec![0u16, 100, 200, 300].into())).unwrap();
        v.normalized = false;
        v.channel_display = vec![
            ChannelDisplay {
                name: Some("DAPI".into()),
                colour: Some([0.0, 0.0, 1.0]),
                window: Some([10.0, 110.0]),
            },
            ChannelDisplay {
                name: None,
                colour: Some([1.0, 0.5, 0.0]),
                window: None,
            },
        ];
        let m = ChannelMix::for_volume(&v);
        assert_eq!(m.colours[0], [0.0, 0.0, 1.0]);
        // sRGB 0.5 is linear 0.214.
        assert!(
            (m.colours[1][1] - 0.2140).abs() < 1e-3,
            "{:?}",
            m.colours[1]
        );
        assert_eq!(m.windows[0], [10.0, 110.0]);
        // No window: the channel's own range (100 and 300).
        assert_eq!(m.windows[1], [100.0, 300.0]);
        assert_eq!(m.weight(0, 60.0), 0.5);
        assert_eq!(m.weight(0, 1e9), 1.0);
        assert_eq!(m.weight(0, f64::NAN), 0.0);
        v.normalized = true;
        let m = ChannelMix::for_volume(&v);
        assert!((m.windows[0][1] - 110.0 / 65535.0).abs() < 1e-9);
    }
}
