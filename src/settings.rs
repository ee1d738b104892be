//! What a frame's passes are asked to do, besides what the scene holds:
//! the passes' parameters and the choices beyond the thesis. Per-level
//! style (colour, texture, shown or not) belongs to the scene's levels.

use ash::vk;

use crate::camera::Camera;
use crate::shaders::interface::rule;
use crate::texture::TEXTURE_SIZE;

/// How a frame runs the passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The thesis: the three passes per shown level.
    Thesis,
    /// One geometry pass for every level into one G-buffer, then one
    /// neighbourhood and one sweep pass for all of them.
    Fused,
}

/// The format of the two G-buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GBuffer {
    /// 4 x 32-bit float (Table 5.1; the default).
    Rgba32f,
    /// 4 x 16-bit float: half the bandwidth.
    Rgba16f,
}

impl GBuffer {
    pub fn format(self) -> vk::Format {
        match self {
            GBuffer::Rgba32f => vk::Format::R32G32B32A32_SFLOAT,
            GBuffer::Rgba16f => vk::Format::R16G16B16A16_SFLOAT,
        }
    }
}

/// What runs passes 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Post {
    /// Full-screen fragment shaders (the thesis).
    Fragment,
    /// Compute shaders; pass 2 loads its tile and apron into shared memory.
    Compute,
}

/// The share of SSAO's darkening the pencil style applies in fused mode.
pub const FUSED_SSAO_STRENGTH: f32 = 0.6;

/// How many times its radius the pencil style widens a tube at most.
pub const MAX_WIDENING: f32 = 4.0;

/// The scales of the pencil style, in tube diameters and pixels, from
/// which `Settings::for_view` derives the thesis's parameters for a view.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pencil {
    /// Depth difference, in tube diameters, within which neighbours are the
    /// same surface (mean direction, sweep, and SSAO's scales).
    pub surface_diameters: f32,
    /// Depth jump, in tube diameters, that makes a silhouette: the model's
    /// and the bundles' contours and crossings, not every fiber.
    pub outline_diameters: f32,
    /// The size a texture dot (a texel across the fiber) aims at on
    /// screen; the texture's scale on the model moves in powers of two, so
    /// dots stay put on the model while zooming within an octave.
    pub dot_pixels: f32,
    /// A stroke's length in pixels (the sweep's reach both ways).
    pub stroke_pixels: f32,
    /// How much of the level's colour tints a tube where no stroke falls.
    pub wash: f32,
    /// How far a stroke lightens towards its ends (`Settings::taper`).
    pub taper: f32,
    /// The least tube radius on screen, in pixels at the model's centre: a
    /// tube 5 px across holds a stroke of up to 3 px with a pixel of wash
    /// or outline on each side. 0: the radius in millimetres as it is.
    pub tube_pixels: f32,
}

impl Default for Pencil {
    fn default() -> Self {
        Pencil {
            surface_diameters: 3.0,
            outline_diameters: 30.0,
            dot_pixels: 1.5,
            stroke_pixels: 13.0,
            wash: 0.4,
            taper: 1.0,
            tube_pixels: 2.5,
        }
    }
}

/// Where the passes' scales come from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Style {
    /// The thesis's literal values: depth thresholds in fractions of the
    /// depth range, texture over the bounding box, one-pixel sweep steps.
    Thesis,
    /// Scales in tube diameters and pixels, for every model and zoom.
    Pencil(Pencil),
}

/// Every pass parameter; the defaults are the thesis's literal values
/// (`Settings::pencil` gives the pencil style).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Settings {
    pub style: Style,
    /// Half the neighbourhood: 2 for 5x5, 3 for 7x7.
    pub kernel_size: i32,
    /// Linear-depth difference under which neighbours count as the same surface.
    pub depth_threshold: f32,
    /// Radius in pixels within which a nearer neighbour makes an outline.
    pub outline_size: i32,
    /// Linear-depth difference that makes an outline.
    pub outline_depth_threshold: f32,
    pub ssao: bool,
    /// In thesis mode, SSAO finds occluders in a depth pre-pass over every
    /// level instead of only in the level's own G-buffer (fused mode
    /// always sees every level).
    pub ssao_global: bool,
    pub mode: Mode,
    pub post: Post,
    /// Screen directions in pixels (the thesis: in NDC, which skews them
    /// at non-square sizes).
    pub pixel_directions: bool,
    /// Neighbours' directions flipped to agree in sign with the centre
    /// before averaging (the thesis: summed as they are, so d and -d cancel).
    pub aligned_directions: bool,
    /// Sweep length scaled by the zoom, so strokes keep their length on
    /// the model (the thesis: a fixed number of pixels). The dots of the
    /// random texture already live on the model.
    pub strokes_model: bool,
    /// Pixels per sweep step at zoom 1.
    pub sweep_pixels: f32,
    /// The sweep's half length in steps; None: the kernel's half size.
    pub sweep_size: Option<i32>,
    /// How much of the level's colour tints a tube where no stroke falls.
    pub wash: f32,
    /// How far the grey dragged i steps lightens towards white: by
    /// taper * i / (steps + 1), so that strokes thin out at their ends
    /// instead of stopping (the thesis: 0, a stroke is as dark to its end).
    pub taper: f32,
    /// The pencil style's rules of pass 3, a bit each
    /// (`shaders::interface::rule`); none in the thesis.
    pub rules: Rules,
    /// Fused mode: a neighbour of another level nearer at all makes an
    /// outline (as each level's own G-buffer does in thesis mode); false:
    /// only a jump beyond `outline_depth_threshold` does.
    pub level_outlines: bool,
    /// How much of SSAO's darkening is applied, 0 to 1.
    pub ssao_strength: f32,
    /// How many times the random texture repeats over the bounding box.
    pub texture_scale: f32,
    pub ssao_depth_threshold: f32,
    pub ssao_min_depth_distance: f32,
    pub ssao_max_depth_distance: f32,
    pub background: [f32; 3],
    /// What colours the strokes: each level's colour (the thesis), or the
    /// fiber's direction under each pixel (`ColorBy::Direction`).
    pub color_by: ColorBy,
    /// How the geometry pass draws each fiber: the thesis's 4-sided tubes,
    /// or round ones shaded from a quad a segment.
    pub tubes: Tubes,
    /// Draw the geometry pass in depth slabs, leaving out of each the
    /// spans hidden behind the slabs before (src/frame/occlusion.rs).
    pub occlusion_culling: bool,
}

/// How the geometry pass draws each fiber (`--tubes`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tubes {
    /// The thesis's 4-sided tubes (thesis 5.3): 8 triangles a segment.
    #[default]
    Sided,
    /// Round tubes: each segment one quad facing the camera, each fragment
    /// intersected with the segment's capsule (a cylinder with a sphere at
    /// either end); 2 triangles a segment.
    Round,
}

/// A set of the pencil style's rules of pass 3 (sweep_pencil.glsl), each a
/// bit of `shaders::interface::rule`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Rules(pub i32);

impl Rules {
    pub const NONE: Rules = Rules(0);
    pub const ALL: Rules = Rules(
        rule::LONE_PIXELS
            | rule::LONE_OUTLINES
            | rule::RUNS
            | rule::RUN_SSAO
            | rule::OFF_RUN_SSAO
            | rule::SSAO_CAP
            | rule::SHARED_DOTS
            | rule::CROSSED_PIXELS,
    );

    /// Whether every rule of `bits` is in the set.
    pub fn has(self, bits: i32) -> bool {
        self.0 & bits == bits
    }

    /// Whether any rule of `bits` is in the set.
    pub fn any(self, bits: i32) -> bool {
        self.0 & bits != 0
    }

    /// The set without the rules of `bits`.
    pub fn without(self, bits: i32) -> Rules {
        Rules(self.0 & !bits)
    }

    /// Whether pass 3 reads the fiber runs pass's output (so the frame runs it).
    pub fn read_runs(self) -> bool {
        self.any(rule::READ_RUNS)
    }
}

/// What colours the fibers (`--color-by`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorBy {
    /// Each uncertainty level its colour (the thesis).
    #[default]
    Level,
    /// Each pixel the absolute value of its fiber's unit tangent as RGB
    /// (red left-right, green anterior-posterior, blue superior-inferior);
    /// the levels keep their grey ranges and hatching density.
    Direction,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            style: Style::Thesis,
            kernel_size: 3,
            depth_threshold: 0.01,
            outline_size: 1,
            outline_depth_threshold: 0.01,
            ssao: true,
            ssao_global: false,
            mode: Mode::Thesis,
            post: Post::Fragment,
            pixel_directions: false,
            aligned_directions: false,
            strokes_model: false,
            sweep_pixels: 1.0,
            sweep_size: None,
            wash: 0.0,
            taper: 0.0,
            rules: Rules::NONE,
            level_outlines: true,
            ssao_strength: 1.0,
            texture_scale: 1.0,
            ssao_depth_threshold: 0.0005,
            ssao_min_depth_distance: 0.01,
            ssao_max_depth_distance: 0.05,
            background: [1.0, 1.0, 1.0],
            color_by: ColorBy::Level,
            tubes: Tubes::Sided,
            occlusion_culling: true,
        }
    }
}

impl Settings {
    /// The background as 8-bit channels (as a picture of it holds it).
    pub fn background_u8(&self) -> [u8; 3] {
        self.background.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
    }

    /// The pencil style: its scales, pixel directions with aligned signs,
    /// in fused mode (the front-most fibers of every level in one
    /// G-buffer, so that the sweep drags only dots in view, never one under
    /// another level's tube), outlines at depth jumps only, lone pixels
    /// joined to their neighbours, strokes only on runs of a fiber's surface
    /// and SSAO averaged along them.
    pub fn pencil() -> Settings {
        Settings {
            style: Style::Pencil(Pencil::default()),
            mode: Mode::Fused,
            pixel_directions: true,
            aligned_directions: true,
            rules: Rules::ALL,
            level_outlines: false,
            ..Settings::default()
        }
    }

    /// The parameters for a view of `camera` on an `extent` target of tubes
    /// of `tube_radius` mm: the thesis's as they are; the pencil style's
    /// depth thresholds from the diameters of the tubes drawn
    /// (`Settings::tube_radius`) over the view's depth range,
    /// the texture's scale from the dot size in pixels.
    pub fn for_view(&self, camera: &Camera, extent: vk::Extent2D, tube_radius: f32) -> Settings {
        let Style::Pencil(p) = self.style else { return self.clone() };
        let tube_radius = self.tube_radius(camera, extent, tube_radius);
        let aspect = extent.width as f32 / extent.height.max(1) as f32;
        let u = camera.uniform(aspect);
        let diameter = 2.0 * tube_radius / (u.z_far - u.z_near);
        let surface = p.surface_diameters * diameter;
        // A texel of the unscaled texture in pixels, at the model's centre.
        let centre_mm = camera.centre_pixel_mm(extent.width, extent.height);
        let extent_mm = camera.aabb_max - camera.aabb_min;
        let texel_px = 0.5 * (extent_mm.x + extent_mm.z) / TEXTURE_SIZE as f32 / centre_mm;
        let texture_scale = (texel_px / p.dot_pixels).log2().round().clamp(-4.0, 12.0).exp2();
        Settings {
            depth_threshold: surface,
            outline_depth_threshold: p.outline_diameters * diameter,
            // The thesis's ratios of SSAO's scales to its depth threshold.
            ssao_depth_threshold: 0.05 * surface,
            ssao_min_depth_distance: surface,
            ssao_max_depth_distance: 5.0 * surface,
            texture_scale,
            // The sweep reads every pixel its line crosses (CROSSED_PIXELS);
            // its reach, half a stroke either way, is counted in half pixels.
            sweep_pixels: 0.5,
            sweep_size: Some(((p.stroke_pixels / 0.5 - 1.0) * 0.5).round().max(0.0) as i32),
            wash: p.wash,
            taper: p.taper,
            // Fused mode's SSAO finds occluders in every level: 0.6 of its
            // darkening is what the thesis's per-level SSAO darkens on
            // average (17 %, measured on the embedded scene).
            ssao_strength: if self.mode == Mode::Fused { FUSED_SSAO_STRENGTH } else { 1.0 },
            strokes_model: false,
            ..self.clone()
        }
    }

    /// The radius the tubes of a model of `radius` mm are drawn with in a
    /// view of `camera` on an `extent` target: the pencil style widens them
    /// to `tube_pixels` on screen where they would be thinner, up to
    /// `MAX_WIDENING` times (a view that would need more shows the model
    /// too small to draw).
    pub fn tube_radius(&self, camera: &Camera, extent: vk::Extent2D, radius: f32) -> f32 {
        match self.style {
            Style::Thesis => radius,
            Style::Pencil(p) => {
                let wide = p.tube_pixels * camera.centre_pixel_mm(extent.width, extent.height);
                wide.min(MAX_WIDENING * radius).max(radius)
            }
        }
    }

    /// Pixels per sweep step for a camera at `zoom`.
    pub fn sweep_step(&self, zoom: f32) -> f32 {
        if self.strokes_model {
            self.sweep_pixels * zoom
        } else {
            self.sweep_pixels
        }
    }

    /// Whether thesis-mode pass 2 reads its occluders from the pre-pass.
    pub fn global_occluders(&self) -> bool {
        self.ssao && self.ssao_global && self.mode == Mode::Thesis
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn view(zoom: f32, radius: f32) -> Settings {
        let camera = Camera::framing(Vec3::splat(-60.0), Vec3::splat(60.0), 0.0, 0.0, zoom);
        Settings::pencil().for_view(&camera, vk::Extent2D { width: 1380, height: 900 }, radius)
    }

    #[test]
    fn the_pencil_style_scales_with_the_tubes_and_the_zoom() {
        // The thesis's values stay as they are.
        let camera = Camera::framing(Vec3::splat(-60.0), Vec3::splat(60.0), 0.0, 0.0, 3.0);
        let extent = vk::Extent2D { width: 1380, height: 900 };
        assert_eq!(Settings::default().for_view(&camera, extent, 0.35), Settings::default());
        // Depth thresholds in tube diameters: twice the radius, twice the threshold.
        let (a, b) = (view(1.0, 1.0), view(1.0, 2.0));
        assert!((b.outline_depth_threshold / a.outline_depth_threshold - 2.0).abs() < 1e-4);
        assert!((b.depth_threshold / a.depth_threshold - 2.0).abs() < 1e-4);
        assert!((a.outline_depth_threshold / a.depth_threshold - 10.0).abs() < 1e-4, "30 / 3 diameters");
        // The texture's scale moves in octaves: the same within one, doubled with the zoom.
        let scales: Vec<f32> = [1.0, 1.1, 2.0, 4.0].map(|z| view(z, 0.35).texture_scale).to_vec();
        assert_eq!(scales[0], scales[1]);
        assert_eq!(scales[2], 2.0 * scales[0]);
        assert_eq!(scales[3], 4.0 * scales[0]);
        assert!(scales.iter().all(|s| s.log2().fract() == 0.0), "{scales:?}");
        // Strokes of 13 pixels at half a pixel a step: 13 steps each way.
        assert_eq!((a.sweep_size, a.sweep_step(1.0), a.sweep_step(4.0)), (Some(13), 0.5, 0.5));
    }

    #[test]
    fn the_pencil_style_keeps_tubes_wide_enough_on_screen() {
        let extent = vk::Extent2D { width: 1380, height: 900 };
        let at = |zoom: f32| Camera::framing(Vec3::splat(-60.0), Vec3::splat(60.0), 0.0, 0.0, zoom);
        let pencil = Settings::pencil();
        for zoom in [0.5, 1.0, 2.0, 8.0] {
            let camera = at(zoom);
            let pixel = camera.centre_pixel_mm(extent.width, extent.height);
            // Thin tubes are widened to 2.5 px, at most 4 times; wide ones kept; the thesis's never change.
            let drawn = pencil.tube_radius(&camera, extent, 0.7 * pixel);
            assert!((drawn / pixel - 2.5).abs() < 1e-4, "zoom {zoom}: {drawn} mm, {pixel} mm a pixel");
            assert_eq!(pencil.tube_radius(&camera, extent, 0.1 * pixel), 0.4 * pixel);
            assert_eq!(pencil.tube_radius(&camera, extent, 100.0), 100.0);
            assert_eq!(Settings::default().tube_radius(&camera, extent, 0.01), 0.01);
            // The depth thresholds are in diameters of the tubes drawn.
            let thin = pencil.for_view(&camera, extent, 0.7 * pixel);
            let wide = pencil.for_view(&camera, extent, drawn);
            assert_eq!(thin.depth_threshold, wide.depth_threshold);
        }
        let mut none = Settings::pencil();
        let Style::Pencil(p) = &mut none.style else { unreachable!() };
        p.tube_pixels = 0.0;
        assert_eq!(none.tube_radius(&at(1.0), extent, 0.01), 0.01);
    }
}
