//! Where the compute march reads the transfer function's 1D table from.
//!
//! Each sample makes two dependent reads: the volume's trilinear fetch and
//! the table entry its value selects. On NVIDIA both went through the
//! texture unit, and dropping the table read halved the frame time
//! (`volscope perf --ablate no-tf`). A storage buffer is read through the
//! load path, which leaves the texture unit to the volume. Which is faster
//! differs by device, so it is chosen per device from measurements (the
//! override TABLE_IN_BUFFER in volume_common.wgsl), and
//! `$VOLSCOPE_TF_TABLE` overrides the choice. Both read the same f16 bits
//! and draw the same image (tests/gpu_render.rs). The table in workgroup
//! memory was measured and dropped: 5.9 ms against the buffer's 0.42 on an
//! H100 (bench/results/h100-run13).

use super::{GpuContext, RenderError};

/// The environment variable that overrides the per-device choice.
pub const ENV: &str = "VOLSCOPE_TF_TABLE";

/// Where the compute march reads the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableRead {
    /// The pair texture (`textureLoad`).
    Texture,
    /// The same pairs in a storage buffer.
    Buffer,
}

impl TableRead {
    /// Every choice, in the order reports list them.
    pub const ALL: [TableRead; 2] = [Self::Texture, Self::Buffer];

    /// Its name in `$VOLSCOPE_TF_TABLE` and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Texture => "texture",
            Self::Buffer => "buffer",
        }
    }

    /// The choice named `s`.
    pub fn parse(s: &str) -> Result<Self, RenderError> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == s.trim())
            .ok_or_else(|| RenderError::Invalid(format!("{ENV}={s}: expected texture or buffer")))
    }

    /// `$VOLSCOPE_TF_TABLE` if set, else the measured choice for this
    /// device ([`Self::measured_for`]).
    pub fn for_device(ctx: &GpuContext) -> Result<Self, RenderError> {
        Ok(match std::env::var(ENV) {
            Ok(s) if !s.trim().is_empty() => Self::parse(&s)?,
            _ => Self::measured_for(&ctx.info),
        })
    }

    /// The fastest read measured on this kind of device (README,
    /// "Performance"); the texture where nothing was measured.
    ///
    /// NVIDIA (H100, `bench/results/h100-run13`, 1024², 512 slices): the
    /// storage buffer took 0.42 ms against the texture's 0.63 at 256³ and
    /// 0.47 against 0.68 at 512³, the same rmse. lavapipe
    /// (`bench/results/lavapipe-table-reads`): the texture, 26.3 ms against
    /// the buffer's 28.8.
    pub fn measured_for(info: &wgpu::AdapterInfo) -> Self {
        const NVIDIA: u32 = 0x10de;
        if info.vendor == NVIDIA && info.device_type != wgpu::DeviceType::Cpu {
            Self::Buffer
        } else {
            Self::Texture
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_choice_parses_from_its_name() {
        for t in TableRead::ALL {
            assert_eq!(TableRead::parse(t.name()).unwrap(), t);
        }
        assert!(TableRead::parse("workgroup").is_err());
    }

    #[test]
    fn nvidia_reads_the_buffer_and_the_rest_the_texture() {
        let info = |vendor, ty| wgpu::AdapterInfo {
            vendor,
            ..wgpu::AdapterInfo::new(ty, wgpu::Backend::Vulkan)
        };
        let gpu = wgpu::DeviceType::DiscreteGpu;
        assert_eq!(
            TableRead::measured_for(&info(0x10de, gpu)),
            TableRead::Buffer
        );
        let lavapipe = info(0x10005, wgpu::DeviceType::Cpu);
        assert_eq!(TableRead::measured_for(&lavapipe), TableRead::Texture);
        assert_eq!(
            TableRead::measured_for(&info(0x1002, gpu)),
            TableRead::Texture
        );
    }
}
