//! How a texture coordinate outside [0, 1] reads the volume, per axis:
//! the renderer's samplers, its f64 reference and the scene preview's
//! analytic effects all follow it.

use serde::{Deserialize, Serialize};

/// Texture address mode of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Address {
    /// Clamp to the edge texel.
    #[default]
    Clamp,
    /// Wrap around.
    Repeat,
    /// Mirror at every integer.
    Mirror,
    /// Mirror once about 0, then clamp (Direct3D MIRROR_ONCE). wgpu has no
    /// such mode, so the shader takes |t| and the sampler clamps.
    MirrorOnce,
}

impl Address {
    /// Bit a of the result set where axis a mirrors once: what the shaders
    /// test before sampling.
    pub fn mirror_once_bits(address: &[Address; 3]) -> u32 {
        (0..3)
            .filter(|&a| address[a] == Self::MirrorOnce)
            .fold(0, |b, a| b | 1 << a)
    }
}
