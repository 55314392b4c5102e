//! The options that make a small GPU of a large one: a lower 3D texture
//! limit (chunking) and a GPU memory budget (streaming), so both paths run
//! on small volumes in tests and CI.

use crate::render::GpuContext;

/// Limits below the device's.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct GpuLimits {
    /// Treat the GPU's 3D texture limit as N (else $VOLSCOPE_MAX_TEXTURE_3D):
    /// a larger volume is drawn from chunks at full resolution.
    #[arg(long)]
    pub max_texture_3d: Option<u32>,
    /// GPU memory the volume may take, in bytes with K, M or G (else
    /// $VOLSCOPE_GPU_BUDGET; default half the available memory on a CPU
    /// device, 8G on others): a larger volume streams through a brick pool
    /// of this size.
    #[arg(long, value_parser = parse_budget)]
    pub gpu_budget: Option<u64>,
    /// Brick edge for streaming (else $VOLSCOPE_BRICK; default 32).
    #[arg(long)]
    pub brick: Option<u32>,
    /// Stream the volume through a pool of the budget's size even when it
    /// fits (to measure what streaming costs).
    #[arg(long)]
    pub stream: bool,
}

fn parse_budget(s: &str) -> Result<u64, String> {
    crate::render::paging::parse_bytes(s)
        .ok_or_else(|| format!("{s}: expected a size such as 512M, 2G or 1500000"))
}

impl GpuLimits {
    /// Apply them to `ctx`.
    pub fn apply(&self, ctx: &mut GpuContext) {
        if let Some(n) = self.max_texture_3d {
            ctx.limit_texture_3d(n);
        }
        if let Some(b) = self.gpu_budget {
            ctx.set_gpu_budget(b);
        }
        if let Some(b) = self.brick {
            ctx.set_brick(b);
        }
        ctx.stream.force |= self.stream;
    }
}
