//! One frame in the window: the panel's input and shapes, the renderer's
//! frame, the final image blitted left of the panel, the panel drawn over
//! the swapchain image, presentation; and the screenshots.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::swapchain::{self, barrier, Acquired, Swapchain};
use super::{check_new_file, panel, Panel, Viewer};
use crate::error::{Error, Result};
use crate::frame::FrameSync;
use crate::gpu::{Buffer, Gpu, Image};

/// The panel's shapes for one frame.
struct PanelFrame {
    primitives: Vec<egui::ClippedPrimitive>,
    pixels_per_point: f32,
    textures: egui::TexturesDelta,
}

impl Viewer {
    pub(super) fn draw(&mut self) -> Result<()> {
        self.redraw = false;
        if self.is_minimized() || !self.swapchain_ready()? {
            return Ok(());
        }
        let mut panel = self.run_panel()?;
        self.update_slices()?;
        let view = self.view_extent();
        if self.renderer.extent() != Some(view) {
            self.renderer.resize(view.width, view.height)?;
        }
        if let Some(report) = self.renderer.wait_next_slot()? {
            self.last_report = Some(report);
        }
        self.upload_panel_textures(&mut panel.textures)?;
        let slot = self.renderer.next_slot();
        let index = match self.swapchain.acquire(*self.acquired[slot])? {
            Acquired::Image(i) => i,
            Acquired::OutOfDate => {
                self.swapchain_stale = true;
                self.redraw = true;
                return Ok(());
            }
        };
        let shot = self.window_shot_buffer()?;
        let shot_buffer = shot.as_ref().map(|(_, b)| *b.buffer);
        let (gpu, swapchain, renderer) = (&self.gpu, &self.swapchain, &mut self.panel.renderer);
        let after = |cmd: vk::CommandBuffer, color: &Image| -> Result<()> {
            blit_view(gpu, cmd, color, swapchain, index);
            draw_panel(gpu, cmd, swapchain, index, renderer, &panel)?;
            if let Some(buffer) = shot_buffer {
                copy_window(gpu, cmd, swapchain, index, buffer);
            }
            Ok(())
        };
        let wait = [*self.acquired[slot]];
        let stages = [vk::PipelineStageFlags::TRANSFER];
        let signal = [*self.swapchain.drawn[index as usize]];
        let sync = FrameSync { wait: &wait, wait_stages: &stages, signal: &signal };
        self.renderer.render_async(&self.scene, &self.camera, &self.state.settings, after, sync)?;
        if !self.swapchain.present(index)? {
            self.swapchain_stale = true;
        }
        if let Some((path, buffer)) = shot {
            self.write_window_shot(&path, &buffer);
        }
        self.free_panel_textures()?;
        self.count_frame();
        Ok(())
    }

    /// Recreates a stale swapchain; false while the window has no area.
    fn swapchain_ready(&mut self) -> Result<bool> {
        if self.swapchain_stale {
            let size = self.window.inner_size();
            if !self.swapchain.recreate(size.width, size.height)? {
                return Ok(false);
            }
            self.swapchain_stale = false;
        }
        Ok(true)
    }

    /// Runs the panel on this frame's input and applies what it asked for.
    fn run_panel(&mut self) -> Result<PanelFrame> {
        let input = self.panel.winit.take_egui_input(&self.window);
        let mut actions = Vec::new();
        let (state, levels) = (&mut self.state, &mut self.scene.levels);
        let mut output = self.panel.ctx.run_ui(input, |ui| {
            warm_glyphs(ui);
            if state.visible {
                actions = panel::show(ui, state, levels);
            }
        });
        self.panel.winit.handle_platform_output(&self.window, std::mem::take(&mut output.platform_output));
        self.panel.textures_to_free.extend(output.textures_delta.free.drain());
        for action in actions {
            self.apply(action)?;
        }
        if output.viewport_output.get(&egui::ViewportId::ROOT).is_some_and(|v| v.repaint_delay.is_zero()) {
            self.redraw = true;
        }
        let primitives = self.panel.ctx.tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
        Ok(PanelFrame { primitives, pixels_per_point: output.pixels_per_point, textures: output.textures_delta })
    }

    fn upload_panel_textures(&mut self, textures: &mut egui::TexturesDelta) -> Result<()> {
        if textures.set.is_empty() {
            return Ok(());
        }
        // A replaced texture may still be read by a frame in flight.
        self.gpu.wait_idle();
        let Panel { renderer, upload_pool, .. } = &mut self.panel;
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                // Each upload is a submission waited for.
                self.panel_uploads += 1;
                self.gpu
                    .with_queue(|queue| renderer.set_texture(queue, **upload_pool, id, delta))
                    .map_err(|e| Error::NoDevice(format!("the panel's texture could not be uploaded: {e}")))?;
            }
        }
        Ok(())
    }

    fn free_panel_textures(&mut self) -> Result<()> {
        if self.panel.textures_to_free.is_empty() {
            return Ok(());
        }
        self.gpu.wait_idle();
        for id in self.panel.textures_to_free.drain(..) {
            self.panel
                .renderer
                .free_texture(id)
                .map_err(|e| Error::NoDevice(format!("the panel's texture could not be freed: {e}")))?;
        }
        Ok(())
    }

    /// Frames per second over the last two seconds (or the last two frames
    /// where they are slower), and the last measured frame's timings.
    fn count_frame(&mut self) {
        self.frames_drawn += 1;
        let now = Instant::now();
        self.frame_times.push_back(now);
        while self.frame_times.len() > 2 && now.duration_since(self.frame_times[0]) > Duration::from_secs(2) {
            self.frame_times.pop_front();
        }
        if let (Some(first), n) = (self.frame_times.front(), self.frame_times.len()) {
            let span = now.duration_since(*first).as_secs_f64();
            self.state.fps = if n > 1 && span > 0.0 { (n - 1) as f64 / span } else { 0.0 };
        }
        if let Some(r) = &self.last_report {
            self.state.gpu_ms = r.gpu_ms;
            self.state.passes = r.passes.clone();
        }
    }

    /// A host buffer for the window screenshot asked for, if any.
    fn window_shot_buffer(&mut self) -> Result<Option<(PathBuf, Buffer)>> {
        let Some(path) = self.window_shot.take() else { return Ok(None) };
        if !self.swapchain.readable {
            self.state.error = Some(format!("{}: this window's images cannot be read back", path.display()));
            return Ok(None);
        }
        let e = self.swapchain.extent;
        let bytes = e.width as u64 * e.height as u64 * 4;
        let usage = vk::BufferUsageFlags::TRANSFER_DST;
        let buffer = Buffer::new(&self.gpu, "window screenshot", bytes, usage, MemoryLocation::GpuToCpu)?;
        Ok(Some((path, buffer)))
    }

    fn write_window_shot(&mut self, path: &Path, buffer: &Buffer) {
        self.gpu.wait_idle();
        let e = self.swapchain.extent;
        let mut pixels = buffer.read()[..(e.width * e.height * 4) as usize].to_vec();
        if self.swapchain.format == vk::Format::B8G8R8A8_UNORM {
            for p in pixels.chunks_exact_mut(4) {
                p.swap(0, 2);
            }
        }
        match crate::image::write_png(path, self.state.overwrite, e.width, e.height, &pixels) {
            Ok(()) => self.state.note = format!("wrote {}", path.display()),
            Err(e) => self.state.error = Some(e.to_string()),
        }
    }

    /// The view as a PNG: at the view's size, or rendered offscreen at `size`.
    pub(super) fn screenshot(&mut self, path: &Path, size: Option<(u32, u32)>) -> Result<()> {
        check_new_file(path, self.state.overwrite)?;
        let view = self.renderer.targets().extent;
        let (w, h) = size.unwrap_or((view.width, view.height));
        if (w, h) != (view.width, view.height) {
            self.renderer.resize(w, h)?;
        }
        let rendered = self
            .renderer
            .render(&self.scene, &self.camera, &self.state.settings)
            .and_then(|_| self.renderer.read_color());
        if (w, h) != (view.width, view.height) {
            self.renderer.resize(view.width, view.height)?;
        }
        crate::image::write_png(path, self.state.overwrite, w, h, &rendered?)?;
        self.state.note = format!("wrote {} ({w}x{h})", path.display());
        Ok(())
    }

    /// The whole window, panel included, from the next frame's swapchain image.
    pub(super) fn request_window_shot(&mut self, path: &Path) -> Result<()> {
        check_new_file(path, self.state.overwrite)?;
        self.window_shot = Some(path.to_path_buf());
        self.redraw = true;
        Ok(())
    }
}

const COLOR_LAYERS: vk::ImageSubresourceLayers = vk::ImageSubresourceLayers {
    aspect_mask: vk::ImageAspectFlags::COLOR,
    mip_level: 0,
    base_array_layer: 0,
    layer_count: 1,
};

/// Clears swapchain image `index` and blits the final image into its left.
fn blit_view(gpu: &Gpu, cmd: vk::CommandBuffer, color: &Image, swapchain: &Swapchain, index: u32) {
    use vk::{AccessFlags as A, ImageLayout as L, PipelineStageFlags as P};
    let image = swapchain.images[index as usize];
    let from_frame = (L::COLOR_ATTACHMENT_OPTIMAL, P::ALL_COMMANDS, A::MEMORY_WRITE);
    barrier(gpu, cmd, *color.image, from_frame, (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ));
    let write = (L::TRANSFER_DST_OPTIMAL, P::TRANSFER, A::TRANSFER_WRITE);
    barrier(gpu, cmd, image, (L::UNDEFINED, P::TRANSFER, A::empty()), write);
    let clear = vk::ClearColorValue { float32: [0.1, 0.1, 0.1, 1.0] };
    // SAFETY: `cmd` is recording outside a render pass; the image is acquired and in TRANSFER_DST_OPTIMAL.
    unsafe {
        gpu.device.cmd_clear_color_image(cmd, image, L::TRANSFER_DST_OPTIMAL, &clear, &[swapchain::color_range()])
    };
    barrier(gpu, cmd, image, write, write);
    let (w, h) = (color.extent.width.min(swapchain.extent.width), color.extent.height.min(swapchain.extent.height));
    let corners = [vk::Offset3D::default(), vk::Offset3D { x: w as i32, y: h as i32, z: 1 }];
    let blit = vk::ImageBlit {
        src_subresource: COLOR_LAYERS,
        src_offsets: corners,
        dst_subresource: COLOR_LAYERS,
        dst_offsets: corners,
    };
    let (src, dst) = (L::TRANSFER_SRC_OPTIMAL, L::TRANSFER_DST_OPTIMAL);
    // SAFETY: as above; the final image is in TRANSFER_SRC_OPTIMAL and lives until the frame's fence.
    unsafe { gpu.device.cmd_blit_image(cmd, *color.image, src, image, dst, &[blit], vk::Filter::NEAREST) };
    let back = (L::COLOR_ATTACHMENT_OPTIMAL, P::ALL_COMMANDS, A::MEMORY_READ | A::MEMORY_WRITE);
    barrier(gpu, cmd, *color.image, (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ), back);
}

/// Draws the panel over swapchain image `index`, leaving it in PRESENT_SRC.
fn draw_panel(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    swapchain: &Swapchain,
    index: u32,
    renderer: &mut egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>,
    panel: &PanelFrame,
) -> Result<()> {
    let begin = vk::RenderPassBeginInfo::default()
        .render_pass(*swapchain.render_pass)
        .framebuffer(*swapchain.framebuffers[index as usize])
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: swapchain.extent });
    // SAFETY: `cmd` is recording outside a render pass; the framebuffer's image is in TRANSFER_DST_OPTIMAL,
    // the render pass's initial layout.
    unsafe { gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE) };
    renderer
        .cmd_draw(cmd, swapchain.extent, panel.pixels_per_point, &panel.primitives)
        .map_err(|e| Error::NoDevice(format!("the panel could not be drawn: {e}")))?;
    // SAFETY: the render pass begun above.
    unsafe { gpu.device.cmd_end_render_pass(cmd) };
    Ok(())
}

/// Copies swapchain image `index`, panel included, into `buffer`.
fn copy_window(gpu: &Gpu, cmd: vk::CommandBuffer, swapchain: &Swapchain, index: u32, buffer: vk::Buffer) {
    use vk::{AccessFlags as A, ImageLayout as L, PipelineStageFlags as P};
    let image = swapchain.images[index as usize];
    let read = (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ);
    barrier(gpu, cmd, image, (L::PRESENT_SRC_KHR, P::TRANSFER, A::empty()), read);
    let e = swapchain.extent;
    let region = vk::BufferImageCopy {
        image_subresource: COLOR_LAYERS,
        image_extent: vk::Extent3D { width: e.width, height: e.height, depth: 1 },
        ..Default::default()
    };
    // SAFETY: `cmd` is recording outside a render pass; the image is in TRANSFER_SRC_OPTIMAL, the
    // buffer large enough and alive until the caller waits.
    unsafe { gpu.device.cmd_copy_image_to_buffer(cmd, image, L::TRANSFER_SRC_OPTIMAL, buffer, &[region]) };
    barrier(gpu, cmd, image, read, (L::PRESENT_SRC_KHR, P::BOTTOM_OF_PIPE, A::empty()));
}

/// Lays out every printable ASCII character in each of the panel's text
/// styles, so that the font atlas holds their glyphs from the first frame
/// on (one bitmap each: the panel turns subpixel binning off): a glyph
/// added later is a texture upload, which waits for the device, and
/// numbers that change every frame would otherwise add glyphs for a while.
/// Cheap after the first frame (egui memoises layouts).
fn warm_glyphs(ui: &egui::Ui) {
    let ascii: String = (' '..='~').collect();
    let fonts: Vec<egui::FontId> = ui.style().text_styles.values().cloned().collect();
    ui.ctx().fonts_mut(|f| {
        for font in fonts {
            f.layout_no_wrap(ascii.clone(), font, egui::Color32::WHITE);
        }
    });
}
