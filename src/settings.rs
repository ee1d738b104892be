//! What a frame's passes are asked to do, besides what the scene holds:
//! the passes' parameters and the choices beyond the thesis. Per-level
//! style (colour, texture, shown or not) belongs to the scene's levels.

use ash::vk;

use crate::passes::GBUFFER_FORMAT;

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
    /// 4 x 32-bit float (the default).
    Rgba32f,
    /// 4 x 16-bit float: half the bandwidth.
    Rgba16f,
}

impl GBuffer {
    pub fn format(self) -> vk::Format {
        match self {
            GBuffer::Rgba32f => GBUFFER_FORMAT,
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

/// Every pass parameter; the defaults make pictures like the thesis's
/// figures on a brain-sized model.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Settings {
    /// Half the neighbourhood: 2 for 5x5, 3 for 7x7.
    pub kernel_size: i32,
    /// Linear-depth difference under which neighbours count as the same fiber.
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
    /// Directions in pixels, and neighbours flipped to agree in sign with
    /// the centre before averaging (the thesis: NDC, summed as they are).
    pub aligned_directions: bool,
    /// Sweep length scaled by the zoom, so strokes keep their length on
    /// the model (the thesis: a fixed number of pixels). The dots of the
    /// random texture already live on the model.
    pub strokes_model: bool,
    pub ssao_depth_threshold: f32,
    pub ssao_min_depth_distance: f32,
    pub ssao_max_depth_distance: f32,
    pub background: [f32; 3],
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            kernel_size: 3,
            depth_threshold: 0.01,
            outline_size: 1,
            outline_depth_threshold: 0.01,
            ssao: true,
            ssao_global: false,
            mode: Mode::Thesis,
            post: Post::Fragment,
            aligned_directions: false,
            strokes_model: false,
            ssao_depth_threshold: 0.0005,
            ssao_min_depth_distance: 0.01,
            ssao_max_depth_distance: 0.05,
            background: [1.0, 1.0, 1.0],
        }
    }
}

impl Settings {
    /// Pixels per sweep step for a camera at `zoom`.
    pub fn sweep_step(&self, zoom: f32) -> f32 {
        if self.strokes_model {
            zoom
        } else {
            1.0
        }
    }

    /// Whether thesis-mode pass 2 reads its occluders from the pre-pass.
    pub fn global_occluders(&self) -> bool {
        self.ssao && self.ssao_global && self.mode == Mode::Thesis
    }
}
