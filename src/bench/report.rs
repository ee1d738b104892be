//! What a run reports: the JSON every figure goes into, and its markdown.

use serde::Serialize;

use super::stats::Stats;
use super::{thesis_fps, Grid, Variant};
use crate::frame::FrameReport;
use crate::gpu::Counters;
use crate::settings::Settings;

#[derive(Clone, Debug, Serialize)]
pub struct PassMedian {
    pub name: String,
    pub median_ms: f64,
    /// The pass's time in every timed frame (what bench-compare resamples).
    pub samples_ms: Vec<f64>,
    /// The median of each counter over the timed frames (with --counters).
    pub counters: Option<Counters>,
    /// Texture fetches and bytes read per shaded pixel, from the kernel and
    /// the formats (passes 2 and 3; background pixels read less).
    pub taps_per_pixel: Option<f64>,
    pub bytes_per_pixel: Option<f64>,
    /// Fragments shaded per pixel the pass covers: overdraw (the geometry
    /// passes, with --counters).
    pub fragments_per_covered_pixel: Option<f64>,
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
    /// The pipeline barriers a frame records (`--isolate-passes`: one more
    /// before each timestamp).
    pub barriers: usize,
}

impl Timing {
    pub(super) fn of(frames: &[FrameReport]) -> Timing {
        let gpu: Option<Vec<f64>> = frames.iter().map(|f| f.gpu_ms).collect();
        let wall: Vec<f64> = frames.iter().map(|f| f.wall_ms).collect();
        Timing {
            gpu_ms: gpu.as_deref().map(Stats::of),
            fps_gpu: gpu.as_deref().map(Stats::fps),
            wall_ms: Stats::of(&wall),
            fps_wall: Stats::fps(&wall),
            triangles: frames[0].triangles,
            barriers: frames[0].barriers,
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
    /// Every timed frame's time, GPU where the device has timestamps, else wall.
    pub frame_ms: Vec<f64>,
    /// A 95 % bootstrap interval of the median of `frame_ms`.
    pub median_interval_ms: (f64, f64),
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
    /// Pipeline-statistics queries are available (`--counters`).
    pub pipeline_statistics: bool,
    /// Objects were named and steps labelled (VK_EXT_debug_utils; off with
    /// FIBERPENCIL_DEBUG_NAMES=0).
    pub debug_names: bool,
    /// What the device chose (src/gpu/limits.rs): the compute passes'
    /// workgroup side, whether pass 2's kernel size is a specialisation
    /// constant, the depth targets' format.
    pub workgroup_side: u32,
    pub kernel_specialised: bool,
    pub depth_format: String,
    /// "CPU device", "data-centre GPU" (few of its units run graphics
    /// work, so its graphics figures do not stand for a graphics card's)
    /// or "GPU".
    pub class: &'static str,
}

/// The models of data-centre GPUs, as words of a device's name.
pub const DATA_CENTRE_GPUS: [&str; 8] = ["H100", "H200", "H800", "GH200", "A100", "A800", "B200", "V100"];

/// What kind of device `name` is, for the reader of its figures.
pub fn device_class(name: &str, cpu: bool) -> &'static str {
    if cpu {
        "CPU device"
    } else if name.split(|c: char| !c.is_ascii_alphanumeric()).any(|w| DATA_CENTRE_GPUS.contains(&w)) {
        "data-centre GPU"
    } else {
        "GPU"
    }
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

/// What it took to get the dataset drawn, before any frame.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Setup {
    /// Seconds to read the file (or make the model).
    pub load_s: f64,
    /// Seconds to compute the uncertainty and split the first levels.
    pub uncertainty_s: f64,
    /// Seconds of the first upload: the points, their table and the draws.
    pub upload_s: f64,
    /// Bytes on the device for the fibers: points, spans, draws and the
    /// index pattern (not the targets).
    pub device_bytes: u64,
    /// The process's peak resident memory at the end of the run (VmHWM).
    pub host_peak_bytes: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub fiberpencil_version: &'static str,
    pub commit: &'static str,
    pub device: Device,
    pub dataset: Dataset,
    pub setup: Setup,
    pub grid: Grid,
    pub tube_radius_mm: f32,
    pub seed: u64,
    /// What makes the run repeatable, and what makes two runs differ.
    pub environment: Environment,
    /// The pass parameters (the kernel and the variant vary per cell).
    pub settings: Settings,
    /// Whether the passes' counters were taken (pipeline statistics).
    pub counters: bool,
    pub cells: Vec<Cell>,
    /// The cells not measured (yet), in grid order.
    pub missing_cells: Vec<String>,
    /// Whether the run was stopped (SIGINT) before its end.
    pub interrupted: bool,
}

/// Where and how a run ran.
#[derive(Clone, Debug, Serialize)]
pub struct Environment {
    /// The command line, arguments as given.
    pub command_line: Vec<String>,
    /// "release" or "debug" (a debug build's figures are not benchmarks).
    pub build: &'static str,
    pub validation: bool,
    /// Frames are rendered offscreen and waited for: no presentation, no vsync.
    pub presentation: &'static str,
    pub cpu: String,
    pub cpu_cores: usize,
    pub os: String,
}

impl Environment {
    /// This process's.
    pub fn here(validation: bool) -> Environment {
        let read = |path: &str| std::fs::read_to_string(path).unwrap_or_default();
        let cpuinfo = read("/proc/cpuinfo");
        let field = |key: &str| {
            cpuinfo
                .lines()
                .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
                .unwrap_or_else(|| "?".into())
        };
        Environment {
            command_line: std::env::args().collect(),
            build: if cfg!(debug_assertions) { "debug" } else { "release" },
            validation,
            presentation: "offscreen, each frame waited for: no presentation, no vsync",
            cpu: format!("{} (family {}, model {})", field("model name"), field("cpu family"), field("model")),
            cpu_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            os: format!("{} {}", read("/proc/sys/kernel/ostype").trim(), read("/proc/sys/kernel/osrelease").trim()),
        }
    }
}

fn fmt_stats(s: &Stats) -> String {
    format!("{:.2} ({:.2}–{:.2})", s.median, s.p5, s.p95)
}

/// The report as markdown: the FPS table laid out like Tables 5.3/5.4 with
/// the thesis beside it, and where the time goes per pass.
pub fn markdown(r: &Report) -> String {
    let mut md = header(r);
    for mode in r.grid.variants() {
        if r.device.timestamps {
            let title = "Frames per second from GPU timestamps, thesis Tables 5.3 (7x7) and 5.4 (5x5) beside";
            md += &fps_table(r, mode, title, &|c: &Cell| c.timing.fps_gpu, true);
        } else {
            md += "This device takes no timestamps on its graphics queue: wall time only.\n\n";
        }
        md += &fps_table(
            r,
            mode,
            "Frames per second from wall time (submit to fence)",
            &|c: &Cell| Some(c.timing.fps_wall),
            false,
        );
    }
    md += &passes_table(r);
    if r.counters {
        md += &counters_table(r);
    }
    md
}

/// The report's opening paragraphs: the data, device, setup and run.
fn header(r: &Report) -> String {
    let mut md = format!(
        "## {} on {}\n\n{} fibers, {} points, {} triangles as tubes; uncertainty: {}.\n\
         A {}{}. Driver {} ({}), Vulkan {}; fiberpencil {} at {}; {} timed frames per cell after {} warm-up frames{}, camera turning {}° a frame{}.\n\n",
        r.dataset.name,
        r.device.name,
        r.dataset.fibers,
        r.dataset.points,
        r.dataset.triangles,
        r.dataset.uncertainty,
        r.device.class,
        if r.device.class == "data-centre GPU" {
            ": few of its units run graphics work, so its graphics figures do not stand for a graphics card's"
        } else {
            ""
        },
        r.device.driver_name,
        r.device.driver_info,
        r.device.vulkan_api,
        r.fiberpencil_version,
        r.commit,
        r.grid.frames,
        r.grid.warmup,
        if r.grid.warmup_seconds > 0.0 { format!(" and {} s", r.grid.warmup_seconds) } else { String::new() },
        r.grid.orbit_degrees,
        match (r.grid.isolate_passes, r.grid.pipelined) {
            (false, false) => "",
            (true, false) => "; each pass isolated by a full barrier before its timestamp",
            (false, true) => "; frames pipelined, both slots busy",
            (true, true) => "; frames pipelined, both slots busy, each pass isolated by a full barrier before its timestamp",
        },
    );
    let (s, points) = (&r.setup, r.dataset.points.max(1) as f64);
    md += &format!(
        "Setup: loaded in {:.2} s, uncertainty in {:.2} s, uploaded in {:.2} s; {:.1} MiB on the device for the fibers ({:.1} bytes a point); peak host memory {:.0} MiB ({:.1} bytes a point).\n\n",
        s.load_s,
        s.uncertainty_s,
        s.upload_s,
        s.device_bytes as f64 / 1048576.0,
        s.device_bytes as f64 / points,
        s.host_peak_bytes as f64 / 1048576.0,
        s.host_peak_bytes as f64 / points,
    );
    let e = &r.environment;
    md += &format!(
        "A {} build, validation {}, objects {}; {}x{} compute workgroups, pass 2's kernel size {}, {} depth; {}, {} cores, {}; frames {}. Command: `{}`.\n\n",
        e.build,
        if e.validation { "on (not a benchmark)" } else { "off" },
        if r.device.debug_names { "named for capture tools" } else { "unnamed" },
        r.device.workgroup_side,
        r.device.workgroup_side,
        if r.device.kernel_specialised { "a specialisation constant" } else { "a push constant" },
        r.device.depth_format,
        e.cpu,
        e.cpu_cores,
        e.os,
        e.presentation,
        e.command_line.join(" ")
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
    md
}

/// A table of frames per second of `variant`, levels by kernel and size,
/// with the thesis's figures beside where `with_thesis`.
fn fps_table(
    r: &Report,
    variant: Variant,
    title: &str,
    value: &dyn Fn(&Cell) -> Option<Stats>,
    with_thesis: bool,
) -> String {
    let columns: Vec<(u32, (u32, u32))> =
        r.grid.kernels.iter().flat_map(|&k| r.grid.sizes.iter().map(move |&s| (k, s))).collect();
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
                md += &format!(" {} |", c.and_then(|c| c.ratio_to_thesis).map_or("–".into(), |x| format!("{x:.3}")));
            }
        }
        md += "\n";
    }
    md + "\n"
}

/// Where the time goes: each cell's passes summed over the levels.
fn passes_table(r: &Report) -> String {
    let mut md = String::new();
    if r.device.timestamps {
        md += "### Where the time goes: median GPU ms per frame, each pass summed over the levels\n\n\
               | tubes | culling | mode | post | SSAO | G-buffers | levels | kernel | size | geometry | neighbourhood | sweep | frame | floor (every tube, trivially shaded) | frame / floor |\n\
               |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for c in &r.cells {
            let frame = c.timing.gpu_ms.map_or(f64::NAN, |s| s.median);
            let floor = c.floor.as_ref().and_then(|f| f.gpu_ms).map(|s| s.median);
            md += &format!(
                "| {:?} | {:?} | {:?} | {:?} | {:?} | {:?} | {} | {k}x{k} | {}x{} | {:.2} | {:.2} | {:.2} | {frame:.2} | {} | {} |\n",
                c.variant.tubes,
                c.variant.culling,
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

/// Per pass: what it counted (median per frame), its overdraw, and what its
/// kernel and formats read per pixel.
fn counters_table(r: &Report) -> String {
    let mut md = String::from(
        "### What each pass did: pipeline statistics, median per frame\n\n\
         Fragments per covered pixel: the geometry pass's fragments over the pixels its G-buffer covers (overdraw). \
         Taps and bytes per pixel: what a fully shaded pixel reads, from the kernel and the formats.\n\n\
         | cell | pass | primitives in | out of clipping | vertex invocations | fragments | compute invocations | fragments per covered pixel | taps per pixel | bytes per pixel |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let opt = |v: Option<f64>, digits: usize| v.map_or("–".into(), |v| format!("{v:.digits$}"));
    for c in &r.cells {
        let cell = format!(
            "{:?} tubes, culling {:?}, {:?} {:?}, {} levels, {k}x{k}, {}x{}",
            c.variant.tubes,
            c.variant.culling,
            c.variant.mode,
            c.variant.post,
            c.levels,
            c.width,
            c.height,
            k = c.kernel
        );
        for p in &c.passes {
            let Some(n) = p.counters else { continue };
            md += &format!(
                "| {cell} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                p.name,
                n.input_assembly_primitives,
                n.clipping_primitives,
                n.vertex_shader_invocations,
                n.fragment_shader_invocations,
                n.compute_shader_invocations,
                opt(p.fragments_per_covered_pixel, 2),
                opt(p.taps_per_pixel, 1),
                opt(p.bytes_per_pixel, 0),
            );
        }
    }
    md + "\n"
}
