//! The benchmark: the grid of thesis Tables 5.3 and 5.4 (levels x kernel x
//! resolution), every frame rendered offscreen with the camera orbiting,
//! timed with GPU timestamps and the wall clock, each pass counted where
//! asked; report.rs holds what a run reports, stats.rs the medians and
//! their intervals, compare.rs the comparison of two runs.

pub mod compare;
pub mod cost;
pub mod report;
pub mod stats;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::fibers::levels::Thresholds;
use crate::fibers::Fibers;
use crate::frame::plan::{Plan, Step};
use crate::frame::{FrameReport, FrameSync, Renderer};
use crate::gpu::{Counters, Gpu};
use crate::passes::PassId;
use crate::scene::{Scene, SceneOptions};
use crate::settings::{GBuffer, Mode, Post, Settings, Tubes};
pub use report::{Cell, Dataset, Device, Environment, PassMedian, Report, Setup, Timing};
use stats::Stats;

/// Thesis Tables 5.3 (7x7) and 5.4 (5x5): frames per second on a GeForce
/// GTX 280, 4,493 fibers, 1,500,000 triangles.
pub const THESIS_FPS: [(usize, u32, (u32, u32), f64); 16] = [
    (1, 7, (500, 500), 116.009),
    (2, 7, (500, 500), 71.377),
    (3, 7, (500, 500), 53.135),
    (4, 7, (500, 500), 42.1763),
    (1, 7, (1380, 900), 38.2849),
    (2, 7, (1380, 900), 22.1239),
    (3, 7, (1380, 900), 15.6715),
    (4, 7, (1380, 900), 12.0192),
    (1, 5, (500, 500), 157.233),
    (2, 5, (500, 500), 110.383),
    (3, 5, (500, 500), 87.7192),
    (4, 5, (500, 500), 71.9425),
    (1, 5, (1380, 900), 67.7461),
    (2, 5, (1380, 900), 41.0625),
    (3, 5, (1380, 900), 28.0112),
    (4, 5, (1380, 900), 21.505),
];

pub fn thesis_fps(levels: usize, kernel: u32, size: (u32, u32)) -> Option<f64> {
    THESIS_FPS.iter().find(|t| (t.0, t.1, t.2) == (levels, kernel, size)).map(|t| t.3)
}

#[derive(Clone, Debug, Serialize)]
pub struct Grid {
    pub levels: Vec<usize>,
    /// 5 (5x5) or 7 (7x7).
    pub kernels: Vec<u32>,
    pub modes: Vec<Mode>,
    pub posts: Vec<Post>,
    pub ssao: Vec<Ssao>,
    pub sizes: Vec<(u32, u32)>,
    /// Frames timed per cell, after `warmup` frames that are not.
    pub frames: Frames,
    pub warmup: usize,
    /// The warm-up goes on until this many seconds have passed too.
    pub warmup_seconds: f64,
    /// A full barrier before each timestamp (`Renderer::set_isolate`).
    pub isolate_passes: bool,
    /// Frames submitted without waiting, both frame slots busy, as a viewer
    /// runs them (`Renderer::render_async`); false: each frame waited for.
    pub pipelined: bool,
    /// Degrees the camera turns about the model per frame.
    pub orbit_degrees: f32,
    /// Also time the geometry alone (the floor) in every cell.
    pub floor: bool,
    pub gbuffers: Vec<GBuffer>,
    /// How the geometry pass draws the fibers.
    pub tubes: Vec<Tubes>,
    /// Whether the geometry pass is occlusion-culled.
    pub culling: Vec<Culling>,
}

impl Default for Grid {
    /// The thesis's grid, short enough for lavapipe to finish in minutes.
    fn default() -> Self {
        Grid {
            levels: vec![1, 2, 3, 4],
            kernels: vec![7, 5],
            modes: vec![Mode::Thesis],
            posts: vec![Post::Fragment],
            ssao: vec![Ssao::Level],
            sizes: vec![(500, 500), (1380, 900)],
            frames: Frames::Count(5),
            warmup: 2,
            warmup_seconds: 0.0,
            isolate_passes: false,
            pipelined: false,
            orbit_degrees: 1.0,
            floor: false,
            gbuffers: vec![GBuffer::Rgba32f],
            tubes: vec![Tubes::Sided],
            culling: vec![Culling::On],
        }
    }
}

impl Grid {
    pub fn cells(&self) -> usize {
        self.levels.len() * self.kernels.len() * self.sizes.len() * self.variants().len()
    }

    /// Each cell's name, in the order the grid runs them.
    pub fn cell_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for &levels in &self.levels {
            for &(width, height) in &self.sizes {
                for (kernel, variant) in self.kernels_and_variants() {
                    names.push(format!("{variant}: {levels} levels, {kernel}x{kernel}, {width}x{height}"));
                }
            }
        }
        names
    }

    /// The (kernel, variant) pairs of one size and level count, in grid order.
    fn kernels_and_variants(&self) -> Vec<(u32, Variant)> {
        let variants = self.variants();
        self.kernels.iter().flat_map(|&k| variants.iter().map(move |&v| (k, v))).collect()
    }

    /// Every combination of tubes, mode, post passes, SSAO and G-buffer
    /// format, in grid order.
    pub fn variants(&self) -> Vec<Variant> {
        let mut v = Vec::new();
        for &tubes in &self.tubes {
            for &culling in &self.culling {
                for &gbuffer in &self.gbuffers {
                    for &mode in &self.modes {
                        for &post in &self.posts {
                            for &ssao in &self.ssao {
                                v.push(Variant { mode, post, ssao, gbuffer, tubes, culling });
                            }
                        }
                    }
                }
            }
        }
        v
    }
}

/// How many frames a cell times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Frames {
    Count(usize),
    /// Until the 95 % interval of the median is within `AUTO_WIDTH` of it
    /// (at least `AUTO_MIN` frames, at most `AUTO_CAP` of a cell's time).
    Auto,
}

/// `--frames auto`: the half-width of the median's interval to reach, as a
/// share of the median.
pub const AUTO_WIDTH: f64 = 0.02;
pub const AUTO_MIN: usize = 10;
pub const AUTO_CAP: Duration = Duration::from_secs(60);
/// Never more frames than this in a cell.
pub const MAX_FRAMES: usize = 1_000_000;

impl std::fmt::Display for Frames {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Frames::Count(n) => write!(f, "{n}"),
            Frames::Auto => write!(
                f,
                "as many as put the median's 95 % interval within ±{:.0} % of it (at least {AUTO_MIN}, at most {} s)",
                AUTO_WIDTH * 100.0,
                AUTO_CAP.as_secs()
            ),
        }
    }
}

/// Where SSAO looks for occluders, or whether it runs at all.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Ssao {
    /// In the level's own G-buffer (the thesis; every level in fused mode).
    Level,
    /// In a depth pre-pass over every level (thesis mode).
    Global,
    Off,
}

/// Whether the geometry pass is occlusion-culled (src/frame/occlusion.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Culling {
    On,
    /// Every tube drawn, as the thesis.
    Off,
}

/// One way of running the frame: a column group of the tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Variant {
    pub mode: Mode,
    pub post: Post,
    pub ssao: Ssao,
    pub gbuffer: GBuffer,
    pub tubes: Tubes,
    pub culling: Culling,
}

impl Variant {
    fn apply(&self, s: &mut Settings) {
        s.tubes = self.tubes;
        s.occlusion_culling = self.culling == Culling::On;
        s.mode = self.mode;
        s.post = self.post;
        s.ssao = self.ssao != Ssao::Off;
        s.ssao_global = self.ssao == Ssao::Global;
    }

    /// The thesis's own way, the one its tables measured.
    fn is_thesis(&self) -> bool {
        (self.mode, self.post, self.ssao, self.gbuffer, self.tubes)
            == (Mode::Thesis, Post::Fragment, Ssao::Level, GBuffer::Rgba32f, Tubes::Sided)
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?} mode, {:?} post passes, SSAO {:?}, {:?}", self.mode, self.post, self.ssao, self.gbuffer)?;
        // Sided tubes, the thesis's, go unsaid (as every report before round tubes).
        if self.tubes == Tubes::Round {
            write!(f, ", round tubes")?;
        }
        // So does drawing every tube (as every report before culling).
        match self.culling {
            Culling::On => write!(f, ", culled"),
            Culling::Off => Ok(()),
        }
    }
}

/// What to benchmark: fibers and where they came from.
#[derive(Clone)]
pub struct Workload {
    pub name: String,
    pub fibers: Fibers,
    pub bytes: Option<u64>,
    /// Seconds it took to read or make.
    pub load_s: f64,
}

/// How to run the grid.
pub struct Options {
    pub scene: SceneOptions,
    pub seed: u64,
    /// The pass parameters; the kernel and the variant change per cell.
    pub settings: Settings,
    /// Count each pass's work (pipeline statistics) and its overdraw.
    pub counters: bool,
    pub environment: Environment,
}

/// What a run tells its caller as it goes, and asks of it.
pub struct Hooks<'a> {
    /// Gives the scene's levels their colours after each change of the level count.
    pub style: &'a dyn Fn(&mut Scene) -> Result<()>,
    /// Called before each cell with (cells done, cells in all, the cell).
    pub progress: &'a mut dyn FnMut(usize, usize, &str),
    /// Called with the report after each finished cell, so that what is
    /// finished is kept whatever happens later.
    pub finished_cell: &'a mut dyn FnMut(&Report) -> Result<()>,
    /// Once set (SIGINT), the run stops after the frame it is drawing.
    pub stop: &'a AtomicBool,
}

/// The process's peak resident memory so far (Linux's VmHWM), in bytes;
/// 0 where /proc does not tell.
fn host_peak_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok());
    kib.unwrap_or(0) * 1024
}

/// Refuses a scene with nothing to time.
fn refuse_no_tube(scene: &Scene) -> Result<()> {
    if scene.triangles() == 0 {
        return Err(Error::Usage(
            "the model has no tube to draw (each fiber is one point, or one repeated): there is nothing to time".into(),
        ));
    }
    Ok(())
}

/// Runs the grid. Returns the report, with the cells not measured listed,
/// when stopped.
pub fn run(gpu: &Arc<Gpu>, workload: Workload, grid: &Grid, options: &Options, hooks: Hooks) -> Result<Report> {
    let first = grid.levels.first().copied().unwrap_or(1);
    let started = Instant::now();
    let mut scene = Scene::new(workload.fibers, &SceneOptions { levels: Some(first), ..options.scene.clone() })?;
    refuse_no_tube(&scene)?;
    let mut setup =
        Setup { load_s: workload.load_s, uncertainty_s: started.elapsed().as_secs_f64(), ..Default::default() };
    let mut renderers = Vec::new();
    let mut counting = false;
    for &g in &grid.gbuffers {
        let mut renderer = Renderer::with_gbuffer(gpu, g)?;
        counting = renderer.set_counters(options.counters);
        renderer.set_isolate(grid.isolate_passes);
        renderers.push((g, renderer));
    }
    let mut report = Report {
        fiberpencil_version: env!("CARGO_PKG_VERSION"),
        commit: env!("FIBERPENCIL_COMMIT"),
        device: Device::of(gpu),
        setup: setup.clone(),
        dataset: Dataset {
            name: workload.name,
            fibers: scene.fibers.len(),
            points: scene.fibers.points.len(),
            bytes: workload.bytes,
            triangles: scene.triangles(),
            uncertainty: scene.source.to_string(),
        },
        grid: grid.clone(),
        tube_radius_mm: scene.radius,
        seed: options.seed,
        environment: options.environment.clone(),
        settings: options.settings.clone(),
        counters: counting,
        cells: Vec::new(),
        missing_cells: grid.cell_names(),
        interrupted: false,
    };
    for &levels in &grid.levels {
        scene.set_levels(Thresholds::quantiles(&scene.uncertainty, levels)?);
        (hooks.style)(&mut scene)?;
        for (_, r) in &mut renderers {
            let started = Instant::now();
            r.set_scene(&scene, options.seed)?;
            if setup.device_bytes == 0 {
                (setup.upload_s, setup.device_bytes) = (started.elapsed().as_secs_f64(), r.scene_bytes());
            }
        }
        report.setup = Setup { host_peak_bytes: host_peak_bytes(), ..setup.clone() };
        for &(width, height) in &grid.sizes {
            for (_, r) in &mut renderers {
                r.resize(width, height)?;
            }
            for (kernel, variant) in grid.kernels_and_variants() {
                (hooks.progress)(report.cells.len(), grid.cells(), &report.missing_cells[0]);
                let mut s = options.settings.clone();
                s.kernel_size = (kernel / 2) as i32;
                variant.apply(&mut s);
                let renderer =
                    &mut renderers.iter_mut().find(|(g, _)| *g == variant.gbuffer).expect("a renderer per format").1;
                let Some(timed) = time_frames(renderer, &scene, &s, grid, hooks.stop)? else {
                    report.interrupted = true;
                    return Ok(report);
                };
                let coverage = if counting { coverage(renderer, &scene, &timed.camera, &s)? } else { Vec::new() };
                let mut cell = Cell::of(&timed.frames, &timed.floor, variant, levels, kernel, (width, height));
                let plan = renderer.plan(&scene, &timed.camera, &s);
                annotate_passes(&mut cell.passes, &plan, variant.gbuffer, &coverage);
                report.cells.push(cell);
                report.missing_cells.remove(0);
                report.setup.host_peak_bytes = host_peak_bytes();
                (hooks.finished_cell)(&report)?;
            }
        }
    }
    (hooks.progress)(report.cells.len(), grid.cells(), "done");
    Ok(report)
}

/// A cell's frames, and its floor's where the grid asks for it, after the
/// warm-up; and the camera of the last frame.
struct CellFrames {
    frames: Vec<FrameReport>,
    floor: Vec<FrameReport>,
    camera: Camera,
}

/// The time a frame is judged by: GPU where the device has timestamps.
fn frame_ms(f: &FrameReport) -> f64 {
    f.gpu_ms.unwrap_or(f.wall_ms)
}

/// Renders the grid's warm-up and timed frames of one cell, the camera
/// orbiting; None when `stop` was set.
fn time_frames(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &Settings,
    grid: &Grid,
    stop: &AtomicBool,
) -> Result<Option<CellFrames>> {
    let target = match grid.frames {
        Frames::Count(n) => n.min(MAX_FRAMES),
        Frames::Auto => MAX_FRAMES,
    };
    let mut timed = CellFrames {
        frames: Vec::with_capacity(target.min(4096)),
        floor: Vec::new(),
        camera: Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 15.0, 1.0),
    };
    // The warm-up: its frames, for its seconds too; the timed frames' views
    // follow on from its frame count whatever the seconds added.
    // Pipelined, a frame's report comes back when its slot is next used:
    // the first `warm` reports are the warm-up's.
    let (mut warm, mut received) = (0, 0);
    let mut timed_only = |report: Option<FrameReport>, warm: usize| {
        report.filter(|_| {
            received += 1;
            received > warm
        })
    };
    let draw = |renderer: &mut Renderer, camera: &Camera| -> Result<Option<FrameReport>> {
        if !grid.pipelined {
            return Ok(Some(renderer.render(scene, camera, settings)?));
        }
        let done = renderer.wait_next_slot()?;
        renderer.render_async(scene, camera, settings, |_, _| Ok(()), FrameSync::default())?;
        Ok(done)
    };
    let warming = Instant::now();
    while warm < grid.warmup || warming.elapsed().as_secs_f64() < grid.warmup_seconds {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let azimuth = (warm % grid.warmup.max(1)) as f32 * grid.orbit_degrees;
        let camera = Camera::framing(scene.aabb.0, scene.aabb.1, azimuth, 15.0, 1.0);
        let report = draw(renderer, &camera)?;
        timed_only(report, usize::MAX);
        if grid.floor {
            renderer.render_floor(scene, &camera, settings)?;
        }
        warm += 1;
    }
    let started = Instant::now();
    for frame in grid.warmup..grid.warmup + target {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let azimuth = frame as f32 * grid.orbit_degrees;
        let camera = Camera::framing(scene.aabb.0, scene.aabb.1, azimuth, 15.0, 1.0);
        let report = timed_only(draw(renderer, &camera)?, warm);
        let floor = if grid.floor { Some(renderer.render_floor(scene, &camera, settings)?) } else { None };
        timed.frames.extend(report);
        timed.floor.extend(floor);
        timed.camera = camera;
        let n = timed.frames.len();
        if grid.frames == Frames::Auto && n >= AUTO_MIN && n.is_multiple_of(5) {
            let times: Vec<f64> = timed.frames.iter().map(frame_ms).collect();
            let (lo, hi) = stats::median_interval(&times);
            if (hi - lo) / 2.0 <= AUTO_WIDTH * stats::median(&times) || started.elapsed() > AUTO_CAP {
                break;
            }
        }
    }
    // The frames still in flight.
    for report in renderer.wait_in_flight()? {
        timed.frames.extend(timed_only(Some(report), warm));
    }
    Ok(Some(timed))
}

/// The pixels each geometry pass of the cell's last frame covers, by its
/// timestamp name: the frame's plan run up to that pass, its G-buffer 0
/// read back.
fn coverage(
    renderer: &mut Renderer,
    scene: &Scene,
    camera: &Camera,
    settings: &Settings,
) -> Result<Vec<(String, u64)>> {
    let plan = renderer.plan(scene, camera, settings);
    let mut covered = Vec::new();
    for (k, step) in plan.steps.iter().enumerate() {
        let Step::Pass(p) = step else { continue };
        if !matches!(p.pass, PassId::Geometry | PassId::GeometryRound) {
            continue;
        }
        renderer.render_plan(scene, &Plan { steps: plan.steps[..=k].to_vec(), ..plan.clone() })?;
        let texels = renderer.read_f32(p.outputs[0].target)?;
        let n = texels.iter().filter(|t| t[3] < 1.0).count() as u64;
        covered.push((p.timestamp.clone().unwrap_or_default(), n));
    }
    Ok(covered)
}

/// Adds to each timed pass what its kernel and formats read per pixel and,
/// for the geometry passes with counters, its fragments per covered pixel.
fn annotate_passes(passes: &mut [PassMedian], plan: &Plan, gbuffer: GBuffer, coverage: &[(String, u64)]) {
    // What the passes ran with: the pencil style's values for this view.
    let settings = &plan.view.as_ref().expect("a renderer's plan is resolved").settings;
    let gbuffer_bytes = crate::gpu::memory::texel_size(gbuffer.format());
    for step in &plan.steps {
        let Step::Pass(p) = step else { continue };
        let Some(pass) = passes.iter_mut().find(|m| Some(&m.name) == p.timestamp.as_ref()) else { continue };
        if let Some((taps, bytes)) = cost::reads_per_pixel(p.pass, settings, gbuffer_bytes) {
            (pass.taps_per_pixel, pass.bytes_per_pixel) = (Some(taps), Some(bytes));
        }
        let covered = coverage.iter().find(|(name, _)| Some(name) == p.timestamp.as_ref()).map(|c| c.1);
        if let (Some(counters), Some(covered)) = (pass.counters, covered) {
            pass.fragments_per_covered_pixel =
                Some(counters.fragment_shader_invocations as f64 / covered.max(1) as f64);
        }
    }
}

impl Cell {
    fn of(
        frames: &[FrameReport],
        floor: &[FrameReport],
        variant: Variant,
        levels: usize,
        kernel: u32,
        (width, height): (u32, u32),
    ) -> Cell {
        let timing = Timing::of(frames);
        let passes = (0..frames[0].passes.len())
            .map(|p| {
                let samples_ms: Vec<f64> = frames.iter().map(|f| f.passes[p].ms).collect();
                let counted: Option<Vec<Counters>> = frames.iter().map(|f| f.passes[p].counters).collect();
                PassMedian {
                    name: frames[0].passes[p].name.clone(),
                    median_ms: Stats::of(&samples_ms).median,
                    samples_ms,
                    counters: counted.map(|c| median_counters(&c)),
                    taps_per_pixel: None,
                    bytes_per_pixel: None,
                    fragments_per_covered_pixel: None,
                }
            })
            .collect();
        // The thesis's figures are for its own mode.
        let thesis = thesis_fps(levels, kernel, (width, height)).filter(|_| variant.is_thesis());
        let frame_ms: Vec<f64> = frames.iter().map(frame_ms).collect();
        Cell {
            variant,
            levels,
            kernel,
            width,
            height,
            frames: frames.len(),
            median_interval_ms: stats::median_interval(&frame_ms),
            frame_ms,
            ratio_to_thesis: thesis.zip(timing.fps_gpu).map(|(t, ours)| ours.median / t),
            timing,
            passes,
            floor: (!floor.is_empty()).then(|| Timing::of(floor)),
            thesis_fps: thesis,
        }
    }
}

/// Each counter's median over frames.
fn median_counters(all: &[Counters]) -> Counters {
    let m = |f: fn(&Counters) -> u64| {
        let mut v: Vec<u64> = all.iter().map(f).collect();
        v.sort_unstable();
        v[v.len() / 2]
    };
    Counters {
        input_assembly_primitives: m(|c| c.input_assembly_primitives),
        vertex_shader_invocations: m(|c| c.vertex_shader_invocations),
        clipping_invocations: m(|c| c.clipping_invocations),
        clipping_primitives: m(|c| c.clipping_primitives),
        fragment_shader_invocations: m(|c| c.fragment_shader_invocations),
        compute_shader_invocations: m(|c| c.compute_shader_invocations),
    }
}

impl Device {
    fn of(gpu: &crate::gpu::Gpu) -> Device {
        let info = &gpu.info;
        Device {
            name: info.name.clone(),
            driver_name: info.driver_name.clone(),
            driver_info: info.driver_info.clone(),
            driver_version: info.driver_version,
            vulkan_api: info.api_version.clone(),
            timestamps: info.timestamp_period_ns.is_some(),
            timestamp_period_ns: info.timestamp_period_ns,
            pipeline_statistics: info.pipeline_statistics,
            debug_names: info.debug_names,
            workgroup_side: gpu.workgroup_side,
            kernel_specialised: gpu.specialise_kernel,
            depth_format: format!("{:?}", gpu.depth_format),
            class: report::device_class(&info.name, info.cpu),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_centre_gpus_are_named_as_such() {
        assert_eq!(report::device_class("NVIDIA H100 80GB HBM3", false), "data-centre GPU");
        assert_eq!(report::device_class("NVIDIA H200", false), "data-centre GPU");
        assert_eq!(report::device_class("NVIDIA A100-SXM4-80GB", false), "data-centre GPU");
        assert_eq!(report::device_class("NVIDIA GeForce RTX 4090", false), "GPU");
        assert_eq!(report::device_class("NVIDIA RTX A1000", false), "GPU", "a whole word, not part of one");
        assert_eq!(report::device_class("llvmpipe (LLVM 15.0.6, 256 bits)", true), "CPU device");
    }

    #[test]
    fn the_thesis_figures_are_found_by_cell() {
        assert_eq!(thesis_fps(4, 7, (1380, 900)), Some(12.0192));
        assert_eq!(thesis_fps(5, 7, (1380, 900)), None);
    }
}
