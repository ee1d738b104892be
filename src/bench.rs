//! The benchmark: the grid of thesis Tables 5.3 and 5.4 (levels x kernel x
//! resolution), every frame rendered offscreen with the camera orbiting,
//! timed with GPU timestamps and the wall clock.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::Serialize;

use crate::camera::Camera;
use crate::error::Result;
use crate::fibers::levels::Thresholds;
use crate::fibers::Fibers;
use crate::frame::{FrameReport, Renderer};
use crate::gpu::Gpu;
use crate::scene::{Scene, SceneOptions};
use crate::settings::{GBuffer, Mode, Post, Settings};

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
    pub frames: usize,
    pub warmup: usize,
    /// Degrees the camera turns about the model per frame.
    pub orbit_degrees: f32,
    /// Also time the geometry alone (the floor) in every cell.
    pub floor: bool,
    pub gbuffers: Vec<GBuffer>,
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
            frames: 5,
            warmup: 2,
            orbit_degrees: 1.0,
            floor: false,
            gbuffers: vec![GBuffer::Rgba32f],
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

    /// Every combination of mode, post passes, SSAO and G-buffer format,
    /// in grid order.
    pub fn variants(&self) -> Vec<Variant> {
        let mut v = Vec::new();
        for &gbuffer in &self.gbuffers {
            for &mode in &self.modes {
                for &post in &self.posts {
                    for &ssao in &self.ssao {
                        v.push(Variant { mode, post, ssao, gbuffer });
                    }
                }
            }
        }
        v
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

/// One way of running the frame: a column group of the tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Variant {
    pub mode: Mode,
    pub post: Post,
    pub ssao: Ssao,
    pub gbuffer: GBuffer,
}

impl Variant {
    fn apply(&self, s: &mut Settings) {
        s.mode = self.mode;
        s.post = self.post;
        s.ssao = self.ssao != Ssao::Off;
        s.ssao_global = self.ssao == Ssao::Global;
    }

    /// The thesis's own way, the one its tables measured.
    fn is_thesis(&self) -> bool {
        (self.mode, self.post, self.ssao, self.gbuffer) == (Mode::Thesis, Post::Fragment, Ssao::Level, GBuffer::Rgba32f)
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?} mode, {:?} post passes, SSAO {:?}, {:?}", self.mode, self.post, self.ssao, self.gbuffer)
    }
}

/// Median and the 5th and 95th percentiles.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    pub median: f64,
    pub p5: f64,
    pub p95: f64,
}

impl Stats {
    /// Percentiles by linear interpolation between the sorted values.
    pub fn of(values: &[f64]) -> Stats {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            let x = q * (v.len() - 1) as f64;
            let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
            v[lo] + (v[hi] - v[lo]) * (x - lo as f64)
        };
        Stats { median: at(0.5), p5: at(0.05), p95: at(0.95) }
    }

    fn fps(ms: &[f64]) -> Stats {
        Stats::of(&ms.iter().map(|t| 1e3 / t).collect::<Vec<_>>())
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct PassMedian {
    pub name: String,
    pub median_ms: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Timing {
    /// From the frame's first to last timestamp; None without timestamps.
    pub gpu_ms: Option<Stats>,
    pub fps_gpu: Option<Stats>,
    /// From submit until the fence signalled.
    pub wall_ms: Stats,
    pub fps_wall: Stats,
    pub triangles: usize,
}

impl Timing {
    fn of(frames: &[FrameReport]) -> Timing {
        let gpu: Option<Vec<f64>> = frames.iter().map(|f| f.gpu_ms).collect();
        let wall: Vec<f64> = frames.iter().map(|f| f.wall_ms).collect();
        Timing {
            gpu_ms: gpu.as_deref().map(Stats::of),
            fps_gpu: gpu.as_deref().map(Stats::fps),
            wall_ms: Stats::of(&wall),
            fps_wall: Stats::fps(&wall),
            triangles: frames[0].triangles,
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    #[serde(flatten)]
    pub variant: Variant,
    pub levels: usize,
    pub kernel: u32,
    pub width: u32,
    pub height: u32,
    pub frames: usize,
    #[serde(flatten)]
    pub timing: Timing,
    /// Each pass of each level, in frame order (empty without timestamps).
    pub passes: Vec<PassMedian>,
    /// The same frames drawing only the tubes with a trivial shader.
    pub floor: Option<Timing>,
    pub thesis_fps: Option<f64>,
    /// Our GPU-time FPS over the thesis's.
    pub ratio_to_thesis: Option<f64>,
}

impl Cell {
    /// Median GPU time of the passes whose name ends with `/pass`.
    pub fn pass_total(&self, pass: &str) -> f64 {
        self.passes.iter().filter(|p| p.name.ends_with(&format!("/{pass}"))).map(|p| p.median_ms).sum()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Device {
    pub name: String,
    pub driver_name: String,
    pub driver_info: String,
    pub driver_version: u32,
    pub vulkan_api: String,
    pub timestamps: bool,
    pub timestamp_period_ns: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Dataset {
    pub name: String,
    pub fibers: usize,
    pub points: usize,
    /// Size of the file it came from; None for a generated model.
    pub bytes: Option<u64>,
    /// Triangles of all levels together.
    pub triangles: usize,
    pub uncertainty: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub fiberpencil_version: &'static str,
    pub commit: &'static str,
    pub device: Device,
    pub dataset: Dataset,
    pub grid: Grid,
    pub tube_radius_mm: f32,
    pub seed: u64,
    /// The pass parameters (the kernel and the variant vary per cell).
    pub settings: serde_json::Value,
    pub cells: Vec<Cell>,
    /// The cells not measured (yet), in grid order.
    pub missing_cells: Vec<String>,
    /// Whether the run was stopped (SIGINT) before its end.
    pub interrupted: bool,
}

/// What to benchmark: fibers and where they came from.
pub struct Workload {
    pub name: String,
    pub fibers: Fibers,
    pub bytes: Option<u64>,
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

/// Runs the grid with the pass parameters of `settings` (the kernel and
/// the variant change per cell). Returns the report, with the cells not
/// measured listed, when stopped.
pub fn run(
    gpu: &Arc<Gpu>,
    workload: Workload,
    options: &SceneOptions,
    seed: u64,
    grid: &Grid,
    settings: &Settings,
    hooks: Hooks,
) -> Result<Report> {
    let first = grid.levels.first().copied().unwrap_or(1);
    let mut scene = Scene::new(workload.fibers, &SceneOptions { levels: Some(first), ..options.clone() })?;
    let mut renderers = Vec::new();
    for &g in &grid.gbuffers {
        renderers.push((g, Renderer::with_gbuffer(gpu, g)?));
    }
    let mut report = Report {
        fiberpencil_version: env!("CARGO_PKG_VERSION"),
        commit: env!("FIBERPENCIL_COMMIT"),
        device: Device::of(&gpu.info),
        dataset: Dataset {
            name: workload.name,
            fibers: scene.fibers.len(),
            points: scene.fibers.points.len(),
            bytes: workload.bytes,
            triangles: scene.triangles(),
            uncertainty: scene.source.to_string(),
        },
        grid: grid.clone(),
        tube_radius_mm: options.radius,
        seed,
        settings: settings_json(settings),
        cells: Vec::new(),
        missing_cells: grid.cell_names(),
        interrupted: false,
    };
    for &levels in &grid.levels {
        scene.set_levels(Thresholds::quantiles(&scene.uncertainty, levels)?);
        (hooks.style)(&mut scene)?;
        for (_, r) in &mut renderers {
            r.set_scene(&scene, seed)?;
        }
        for &(width, height) in &grid.sizes {
            for (_, r) in &mut renderers {
                r.resize(width, height)?;
            }
            for (kernel, variant) in grid.kernels_and_variants() {
                (hooks.progress)(report.cells.len(), grid.cells(), &report.missing_cells[0]);
                let mut s = settings.clone();
                s.kernel_size = (kernel / 2) as i32;
                variant.apply(&mut s);
                let renderer =
                    &mut renderers.iter_mut().find(|(g, _)| *g == variant.gbuffer).expect("a renderer per format").1;
                let Some(frames) = time_frames(renderer, &scene, &s, grid, hooks.stop)? else {
                    report.interrupted = true;
                    return Ok(report);
                };
                report.cells.push(Cell::of(&frames, variant, levels, kernel, (width, height)));
                report.missing_cells.remove(0);
                (hooks.finished_cell)(&report)?;
            }
        }
    }
    (hooks.progress)(report.cells.len(), grid.cells(), "done");
    Ok(report)
}

/// A cell's frames, and its floor's where the grid asks for it, after the warm-up.
struct CellFrames {
    frames: Vec<FrameReport>,
    floor: Vec<FrameReport>,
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
    let mut timed = CellFrames { frames: Vec::with_capacity(grid.frames), floor: Vec::new() };
    for frame in 0..grid.warmup + grid.frames {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let azimuth = frame as f32 * grid.orbit_degrees;
        let camera = Camera::framing(scene.aabb.0, scene.aabb.1, azimuth, 15.0, 1.0);
        let report = renderer.render(scene, &camera, settings)?;
        let floor = if grid.floor { Some(renderer.render_floor(scene, &camera, settings)?) } else { None };
        if frame >= grid.warmup {
            timed.frames.push(report);
            timed.floor.extend(floor);
        }
    }
    Ok(Some(timed))
}

impl Cell {
    fn of(timed: &CellFrames, variant: Variant, levels: usize, kernel: u32, (width, height): (u32, u32)) -> Cell {
        let frames = &timed.frames;
        let timing = Timing::of(frames);
        let passes = (0..frames[0].passes.len())
            .map(|p| PassMedian {
                name: frames[0].passes[p].name.clone(),
                median_ms: Stats::of(&frames.iter().map(|f| f.passes[p].ms).collect::<Vec<_>>()).median,
            })
            .collect();
        // The thesis's figures are for its own mode.
        let thesis = thesis_fps(levels, kernel, (width, height)).filter(|_| variant.is_thesis());
        Cell {
            variant,
            levels,
            kernel,
            width,
            height,
            frames: frames.len(),
            ratio_to_thesis: thesis.zip(timing.fps_gpu).map(|(t, ours)| ours.median / t),
            timing,
            passes,
            floor: (!timed.floor.is_empty()).then(|| Timing::of(&timed.floor)),
            thesis_fps: thesis,
        }
    }
}

impl Device {
    fn of(info: &crate::gpu::DeviceInfo) -> Device {
        Device {
            name: info.name.clone(),
            driver_name: info.driver_name.clone(),
            driver_info: info.driver_info.clone(),
            driver_version: info.driver_version,
            vulkan_api: info.api_version.clone(),
            timestamps: info.timestamp_period_ns.is_some(),
            timestamp_period_ns: info.timestamp_period_ns,
        }
    }
}

fn settings_json(s: &Settings) -> serde_json::Value {
    serde_json::json!({
        "depth_threshold": s.depth_threshold,
        "outline_size": s.outline_size,
        "outline_depth_threshold": s.outline_depth_threshold,
        "ssao": s.ssao,
        "ssao_depth_threshold": s.ssao_depth_threshold,
        "ssao_min_depth_distance": s.ssao_min_depth_distance,
        "ssao_max_depth_distance": s.ssao_max_depth_distance,
        "background": s.background,
    })
}

fn fmt_stats(s: &Stats) -> String {
    format!("{:.2} ({:.2}–{:.2})", s.median, s.p5, s.p95)
}

/// The report as markdown: the FPS table laid out like Tables 5.3/5.4 with
/// the thesis beside it, and where the time goes per pass.
pub fn markdown(r: &Report) -> String {
    let mut md = format!(
        "## {} on {}\n\n{} fibers, {} points, {} triangles as tubes; uncertainty: {}.\n\
         Driver {} ({}), Vulkan {}; fiberpencil {} at {}; {} timed frames per cell after {} warm-up, camera turning {}° a frame.\n\n",
        r.dataset.name,
        r.device.name,
        r.dataset.fibers,
        r.dataset.points,
        r.dataset.triangles,
        r.dataset.uncertainty,
        r.device.driver_name,
        r.device.driver_info,
        r.device.vulkan_api,
        r.fiberpencil_version,
        r.commit,
        r.grid.frames,
        r.grid.warmup,
        r.grid.orbit_degrees,
    );
    if !r.missing_cells.is_empty() {
        let why = if r.interrupted { "the run was interrupted" } else { "the run has not reached them" };
        md += &format!(
            "**Incomplete:** {} of {} cells were not measured ({why}): {}.\n\n",
            r.missing_cells.len(),
            r.grid.cells(),
            r.missing_cells.join("; ")
        );
    }
    let columns: Vec<(u32, (u32, u32))> =
        r.grid.kernels.iter().flat_map(|&k| r.grid.sizes.iter().map(move |&s| (k, s))).collect();
    let table = |variant: Variant, title: &str, value: &dyn Fn(&Cell) -> Option<Stats>, with_thesis: bool| {
        let cell = |levels: usize, (k, (w, h)): (u32, (u32, u32))| {
            r.cells
                .iter()
                .find(|c| c.variant == variant && c.levels == levels && c.kernel == k && (c.width, c.height) == (w, h))
        };
        let with_thesis = with_thesis && variant.is_thesis();
        let mut md = format!("### {title}: {variant}\n\nMedian (p5–p95).\n\n| levels |");
        for &(k, (w, h)) in &columns {
            md += &format!(" {k}x{k} {w}x{h} |");
            if with_thesis {
                md += " thesis | ours/thesis |";
            }
        }
        md += "\n|---|";
        md += &"---|".repeat(columns.len() * if with_thesis { 3 } else { 1 });
        md += "\n";
        for &levels in &r.grid.levels {
            md += &format!("| {levels} |");
            for &col in &columns {
                let c = cell(levels, col);
                md += &format!(" {} |", c.and_then(value).map_or("–".into(), |s| fmt_stats(&s)));
                if with_thesis {
                    let t = thesis_fps(levels, col.0, col.1);
                    md += &format!(" {} |", t.map_or("–".into(), |t| format!("{t:.2}")));
                    md +=
                        &format!(" {} |", c.and_then(|c| c.ratio_to_thesis).map_or("–".into(), |x| format!("{x:.3}")));
                }
            }
            md += "\n";
        }
        md + "\n"
    };
    for mode in r.grid.variants() {
        if r.device.timestamps {
            let title = "Frames per second from GPU timestamps, thesis Tables 5.3 (7x7) and 5.4 (5x5) beside";
            md += &table(mode, title, &|c: &Cell| c.timing.fps_gpu, true);
        } else {
            md += "This device takes no timestamps on its graphics queue: wall time only.\n\n";
        }
        md += &table(
            mode,
            "Frames per second from wall time (submit to fence)",
            &|c: &Cell| Some(c.timing.fps_wall),
            false,
        );
    }
    if r.device.timestamps {
        md += "### Where the time goes: median GPU ms per frame, each pass summed over the levels\n\n\
               | mode | post | SSAO | G-buffers | levels | kernel | size | geometry | neighbourhood | sweep | frame | floor (tubes only) | frame / floor |\n\
               |---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for c in &r.cells {
            let frame = c.timing.gpu_ms.map_or(f64::NAN, |s| s.median);
            let floor = c.floor.as_ref().and_then(|f| f.gpu_ms).map(|s| s.median);
            md += &format!(
                "| {:?} | {:?} | {:?} | {:?} | {} | {k}x{k} | {}x{} | {:.2} | {:.2} | {:.2} | {frame:.2} | {} | {} |\n",
                c.variant.mode,
                c.variant.post,
                c.variant.ssao,
                c.variant.gbuffer,
                c.levels,
                c.width,
                c.height,
                c.pass_total("geometry"),
                c.pass_total("neighbourhood"),
                c.pass_total("sweep"),
                floor.map_or("–".into(), |f| format!("{f:.2}")),
                floor.map_or("–".into(), |f| format!("{:.2}", frame / f)),
                k = c.kernel,
            );
        }
        md += "\n";
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let s = Stats::of(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!(s.median, 3.0);
        assert!((s.p5 - 1.2).abs() < 1e-12 && (s.p95 - 4.8).abs() < 1e-12);
        assert_eq!(thesis_fps(4, 7, (1380, 900)), Some(12.0192));
        assert_eq!(thesis_fps(5, 7, (1380, 900)), None);
    }
}
