//! Where the compute march reads the transfer function's 1D table from.
//!
//! Each sample makes two dependent reads: the volume's trilinear fetch and
//! the table entry its value selects. On NVIDIA both went through the
//! texture unit, and dropping the table read halved the frame time
//! (`volscope perf --ablate no-tf`). A storage buffer is read through the
//! load path and workgroup memory through the shared-memory path, so
//! either may leave the texture unit to the volume. Which is fastest
//! differs by device, so it is chosen per device from measurements, and
//! `$VOLSCOPE_TF_TABLE` overrides the choice. All three read the same f16
//! bits and draw the same image (tests/gpu_render.rs).

use super::{GpuContext, RenderError};

/// The environment variable that overrides the per-device choice.
pub const ENV: &str = "VOLSCOPE_TF_TABLE";

/// Workgroup memory [`TableRead::Workgroup`] needs: 4096 of the table's
/// entries as four f16 each (32 KiB, lavapipe's limit). Each invocation
/// keeps the last entry, 4096, in a register.
pub const TF_WORKGROUP_BYTES: u32 = 8 * 4096;
const _: () = assert!(crate::tf::DEFAULT_TABLE_SIZE <= 4097);

/// The source lines that read the pairs from the storage buffer.
pub const BUFFER_PATCH: [(&str, &str); 1] = [(
    "const TABLE_IN_BUFFER: bool = false;",
    "const TABLE_IN_BUFFER: bool = true;",
)];

/// The source lines that copy the entries into workgroup memory before the
/// march and read two of them per lookup: a pair's second half is the next
/// entry (clamped at the last), so the blend is the texture read's.
pub const WORKGROUP_PATCH: [(&str, &str); 3] = [
    (
        "const TABLE_IN_BUFFER: bool = false;",
        "const TABLE_IN_BUFFER: bool = false;
var<workgroup> tf_shared: array<vec2<u32>, 4096>;
var<private> tf_last: vec2<u32>;",
    ),
    (
        "        p = textureLoad(tf_table, i0, 0);",
        "        let j = min(i0 + 1u, n - 1u);
        p = vec4<u32>(select(tf_shared[min(i0, 4095u)], tf_last, i0 >= 4096u),
                      select(tf_shared[min(j, 4095u)], tf_last, j >= 4096u));",
    ),
    (
        "fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>) {",
        "fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>,
           @builtin(local_invocation_index) li: u32) {
    let n_tf = u32(frame.tf.z);
    for (var i = li; i < min(n_tf, 4096u); i = i + WG_THREADS) {
        tf_shared[i] = textureLoad(tf_table, i, 0).xy;
    }
    tf_last = textureLoad(tf_table, min(4096u, n_tf - 1u), 0).xy;
    workgroupBarrier();",
    ),
];

/// Where the compute march reads the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableRead {
    /// The pair texture (`textureLoad`).
    Texture,
    /// The same pairs in a storage buffer.
    Buffer,
    /// The entries copied into workgroup memory per workgroup.
    Workgroup,
}

impl TableRead {
    /// Every choice, in the order reports list them.
    pub const ALL: [TableRead; 3] = [Self::Texture, Self::Buffer, Self::Workgroup];

    /// Its name in `$VOLSCOPE_TF_TABLE` and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Texture => "texture",
            Self::Buffer => "buffer",
            Self::Workgroup => "workgroup",
        }
    }

    /// The choice named `s`.
    pub fn parse(s: &str) -> Result<Self, RenderError> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == s.trim())
            .ok_or_else(|| {
                RenderError::Invalid(format!("{ENV}={s}: expected texture, buffer or workgroup"))
            })
    }

    /// `$VOLSCOPE_TF_TABLE` if set, else the measured choice for this
    /// device ([`Self::measured_for`]). A choice the device cannot run is
    /// an error, not a silent fallback: `VolumeRenderer::with_table`
    /// checks it ([`Self::check`]).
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
    /// 0.47 against 0.68 at 512³, the same rmse; workgroup memory took
    /// 5.9 ms. lavapipe (`bench/results/lavapipe-table-reads`): the
    /// texture, 26.3 ms against 28.8 (buffer) and 35.6 (workgroup).
    pub fn measured_for(info: &wgpu::AdapterInfo) -> Self {
        const NVIDIA: u32 = 0x10de;
        if info.vendor == NVIDIA && info.device_type != wgpu::DeviceType::Cpu {
            Self::Buffer
        } else {
            Self::Texture
        }
    }

    /// An error if the device cannot run this choice.
    pub fn check(self, ctx: &GpuContext) -> Result<(), RenderError> {
        let have = ctx.limits.max_compute_workgroup_storage_size;
        if self == Self::Workgroup && have < TF_WORKGROUP_BYTES {
            return Err(RenderError::Unsupported(format!(
                "the table in workgroup memory needs {TF_WORKGROUP_BYTES} bytes a workgroup; \
                 this device has {have}"
            )));
        }
        Ok(())
    }

    /// The source lines this choice replaces in the compute source.
    pub fn patch(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::Texture => &[],
            Self::Buffer => &BUFFER_PATCH,
            Self::Workgroup => &WORKGROUP_PATCH,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_choice_patches_the_compute_source_once() {
        let src = crate::render::renderer::compute_source(crate::render::TargetFormat::Rgba16f);
        for t in TableRead::ALL {
            let patched = crate::render::renderer::apply_patch(&src, t.patch());
            assert!(patched.is_some(), "{} does not apply", t.name());
            assert_eq!(TableRead::parse(t.name()).unwrap(), t);
        }
        assert!(TableRead::parse("constant").is_err());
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
