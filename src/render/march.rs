//! Which form of the post-classified, unlit composite march the compute
//! path runs. All of them sample the same planes in the same order and draw
//! the same image, the stepped ones to the rounding of their texture
//! coordinates (tests/gpu_render.rs, tests/chunked_volumes.rs, whose
//! STEPPED_TOL says why that can reach 5e-4); they differ in how
//! much work and latency a sample costs, which could differ by device, so
//! the form is chosen from measurements per device (`volscope perf
//! --ablate`, `$VOLSCOPE_MARCH` in `perf`'s sweep; stepped-lean won on both
//! devices measured) and `$VOLSCOPE_MARCH` overrides the choice. Pre-integrated, lit and
//! projection marches always take the general loop.

use super::RenderError;

/// The environment variable that overrides the per-device choice.
pub const ENV: &str = "VOLSCOPE_MARCH";

/// The switch to `march_post_pairs` in slice_compute.wgsl.
pub const TWO_PLANES: (&str, &str) = (
    "const TWO_PLANES: bool = false;",
    "const TWO_PLANES: bool = true;",
);

/// The switch to `march_post_stepped` in slice_compute.wgsl.
pub const STEPPED: (&str, &str) = (
    "const STEPPED: bool = false;",
    "const STEPPED: bool = true;",
);

/// The table coordinate by a reciprocal instead of a division per sample.
pub const MUL: (&str, &str) = (
    "let u = (value - frame.tf.x) / (frame.tf.y - frame.tf.x);",
    "let u = (value - frame.tf.x) * (1.0 / (frame.tf.y - frame.tf.x));",
);

/// The opacity's series and exponential both taken and one selected, with
/// no branch per sample.
pub const SELECT_ALPHA: (&str, &str) = (
    "    if (x < 0.03) {\n        return x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0)));\n    }\n    return 1.0 - exp(-x);",
    "    return select(1.0 - exp(-x), x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0))), x < 0.03);",
);

/// A form of the march.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum March {
    /// The general loop of cs_main.
    General,
    /// Two planes per iteration, both fetches before either lookup.
    TwoPlanes,
    /// Texture coordinates stepped from the first plane's.
    Stepped,
    /// Stepped, with [`MUL`] and [`SELECT_ALPHA`].
    SteppedLean,
}

impl March {
    /// Every form, in the order reports list them.
    pub const ALL: [March; 4] = [
        Self::General,
        Self::TwoPlanes,
        Self::Stepped,
        Self::SteppedLean,
    ];

    /// Its name in `$VOLSCOPE_MARCH` and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::General => "general",
            Self::TwoPlanes => "two-planes",
            Self::Stepped => "stepped",
            Self::SteppedLean => "stepped-lean",
        }
    }

    /// The form named `s`.
    pub fn parse(s: &str) -> Result<Self, RenderError> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s.trim())
            .ok_or_else(|| {
                RenderError::Invalid(format!(
                    "{ENV}={s}: expected general, two-planes, stepped or stepped-lean"
                ))
            })
    }

    /// `$VOLSCOPE_MARCH` if set, else the measured choice for this device.
    pub fn for_device(info: &wgpu::AdapterInfo) -> Result<Self, RenderError> {
        Ok(match std::env::var(ENV) {
            Ok(s) if !s.trim().is_empty() => Self::parse(&s)?,
            _ => Self::measured_for(info),
        })
    }

    /// The fastest form measured: stepped-lean on every device measured,
    /// and so on every device (a sample's coordinate is three fused
    /// multiply-adds instead of about a dozen instructions, which no device
    /// should mind).
    ///
    /// NVIDIA (H100, `bench/results/h100-run18`, 1024², 512 slices, the
    /// table in a storage buffer, 8×8): 0.38 ms at 256³ and 0.45 at 512³
    /// against the general loop's 0.41 and 0.47, the same rmse; stepped
    /// 0.39 and 0.46, two planes 0.41 and 0.47. lavapipe (2 cores, 128³,
    /// 256², 256 slices, five alternating runs each): median 52.9 ms
    /// against 61.8, the same rmse 1.81e-3.
    pub fn measured_for(_info: &wgpu::AdapterInfo) -> Self {
        Self::SteppedLean
    }

    /// The source lines this form replaces in the compute source.
    pub fn patch(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::General => &[],
            Self::TwoPlanes => &[TWO_PLANES],
            Self::Stepped => &[STEPPED],
            Self::SteppedLean => &[STEPPED, MUL, SELECT_ALPHA],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_form_patches_the_compute_source_once() {
        let src = crate::render::renderer::compute_source(crate::render::TargetFormat::Rgba16f);
        for m in March::ALL {
            let patched = crate::render::renderer::apply_patch(&src, m.patch());
            assert!(patched.is_some(), "{} does not apply", m.name());
            assert_eq!(March::parse(m.name()).unwrap(), m);
        }
        assert!(March::parse("unrolled").is_err());
    }

    #[test]
    fn every_device_steps_its_coordinates() {
        let info = |vendor, ty| wgpu::AdapterInfo {
            vendor,
            ..wgpu::AdapterInfo::new(ty, wgpu::Backend::Vulkan)
        };
        let gpu = wgpu::DeviceType::DiscreteGpu;
        for i in [
            info(0x10de, gpu),
            info(0x10005, wgpu::DeviceType::Cpu),
            info(0x1002, gpu),
        ] {
            assert_eq!(March::measured_for(&i), March::SteppedLean);
        }
    }
}
