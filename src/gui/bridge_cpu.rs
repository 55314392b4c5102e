//! The bridge's CPU side: the ray debugger's trace of one pixel through
//! the f64 slicer, and the frames of the CPU ray caster when there is no
//! GPU.

use super::*;

impl Bridge {
    /// Every sample along the ray of `pixel` (in the frame of `req`'s size)
    /// as the GPU renderer composites it: the same texels, table, camera,
    /// planes and classification, traced on the CPU by
    /// `render::cpu_slicer::trace_pixel`. Err says why there is no trace.
    pub fn trace_ray(
        &mut self,
        req: &FrameRequest<'_>,
        pixel: [u32; 2],
    ) -> Result<render::cpu_slicer::RayTrace, String> {
        use render::cpu_slicer::{trace_pixel, CpuTables, CpuVolume};
        let vol = req.volume;
        let mode = channel_mode(vol, req.channel);
        let premultiply = mode == render::ChannelMode::Rgba;
        let vkey = (Arc::as_ptr(vol) as usize, premultiply);
        if self.ray_volume.as_ref().map(|(k, _)| *k) != Some(vkey) {
            self.ray_volume = None;
            let d = vol.dims();
            let values = d.w as u64 * d.h as u64 * d.d as u64 * vol.channels.max(1) as u64;
            if values > RAY_DEBUG_MAX_VALUES {
                return Err(format!(
                    "the volume is too large for the ray debugger ({values} values)"
                ));
            }
            let (caps, max_3d) = match &self.gpu {
                Some(g) => (g.ctx.caps, g.ctx.limits.max_texture_dimension_3d),
                None => (render::Caps::default(), 2048),
            };
            let opts = render::UploadOptions {
                mips: false,
                premultiply,
                use_bc: false,
            };
            let prepared = render::PreparedVolume::new(vol, caps, max_3d, &|_| true, opts)
                .map_err(|e| e.to_string())?;
            let cv = CpuVolume::new(&prepared, render::upload::world_half_extent(vol))
                .map(|mut c| {
                    c.box_axes = crate::view::box_axes(vol);
                    c
                })
                .ok_or("the volume's texels cannot be read on the CPU")?;
            self.ray_volume = Some((vkey, Arc::new(cv)));
        }
        let tkey = (req.tables.generation, req.tf.range.map(f32::to_bits));
        if self.ray_table.as_ref().map(|(k, _)| *k) != Some(tkey) {
            let t = crate::tf::bake_1d(&render_tf(req.tf), crate::tf::DEFAULT_TABLE_SIZE);
            self.ray_table = Some((tkey, t));
        }
        let (Some((_, cv)), Some((_, table))) = (&self.ray_volume, &self.ray_table) else {
            return Err("no volume".into());
        };
        let preint = self
            .gpu
            .as_ref()
            .filter(|g| g.last_preint)
            .and_then(|g| g.tables.as_ref())
            .and_then(|(_, _, t)| t.preint.as_ref());
        let view = req.view_state();
        let mut settings = headless::settings(&view, vol, req.slices);
        settings.channel = mode;
        if preint.is_some() && !req.moving {
            settings.classify = render::Classify::Preint;
        }
        let tables = CpuTables {
            domain: req.tf.range,
            table,
            preint,
        };
        let camera = headless::camera(&req.camera, vol);
        let [w, h] = req.size.map(|x| x.clamp(1, 4096));
        trace_pixel(cv, tables, &camera, &settings, w, h, pixel[0], pixel[1])
            .map_err(|e| e.to_string())
    }

    pub(super) fn cpu_frame(
        &mut self,
        ctx: &egui::Context,
        req: &FrameRequest<'_>,
        camera: &OrbitCamera,
        size: [u32; 2],
    ) -> Option<TextureId> {
        let fkey = (
            Arc::as_ptr(req.volume) as usize,
            req.channel,
            req.tf.range.map(f32::to_bits),
        );
        if self.field.as_ref().map(|(k, _)| k) != Some(&fkey) {
            let tf = req.tf.clone();
            let channel = match channel_mode(req.volume, req.channel) {
                render::ChannelMode::G => Some(1),
                render::ChannelMode::B => Some(2),
                render::ChannelMode::A => Some(3),
                render::ChannelMode::Luminance => None,
                _ => Some(0),
            };
            let f = Field::new(req.volume, channel, move |v| tf.normalise(v));
            self.field = Some((fkey, f));
        }
        let (_, field) = self.field.as_ref()?;
        let img = cpu_raycast::render(field, &req.tables.lut, camera, size[0], size[1], req.slices);
        match &mut self.cpu_texture {
            Some(t) => t.set(img.clone(), TextureOptions::LINEAR),
            None => {
                self.cpu_texture =
                    Some(ctx.load_texture("volscope-3d", img.clone(), TextureOptions::LINEAR))
            }
        }
        self.cpu_image = Some(img);
        Some(self.cpu_texture.as_ref()?.id())
    }
}
