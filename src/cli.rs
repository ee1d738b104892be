//! The command line: `render`, `bench`, `view`, `info`; also what the
//! Python package runs (`render_image`, `bench`), with the same flags and
//! sentences.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::bench::{self, Frames, Grid, Ssao, Workload};
use crate::camera::Camera;
use crate::fibers::budget;
use crate::fibers::levels::{Palette, MAX_LEVELS};
use crate::fibers::{self, synthetic, uncertainty};
use crate::frame::plan::Plan;
use crate::frame::Renderer;
use crate::gpu::{Gpu, GpuOptions};
use crate::scene::{Scene, SceneOptions};
use crate::settings::{GBuffer, Mode, Post, Settings, Style};
use crate::slices::{parse_window, Anatomy, Colormap, Slice, SliceList, SliceStyle};
use crate::{Error, Result};

/// Prints to standard output; once it is closed (a pipe whose reader
/// ended), the command ends quietly, with its files written.
/// Nothing is printed while set: the Python package's calls.
static QUIET: AtomicBool = AtomicBool::new(false);

macro_rules! say {
    ($($arg:tt)*) => {{
        let text = format!($($arg)*);
        if !QUIET.load(Ordering::Relaxed) {
        let mut out = std::io::stdout().lock();
        let end = if text.ends_with('\n') { "" } else { "\n" };
        write!(out, "{text}{end}").and_then(|()| out.flush()).map_err(|_| Error::ClosedOutput)?
        }
    }};
}

#[derive(Parser)]
#[command(
    name = "fiberpencil",
    version,
    about = "Pencil-style illustrative rendering of DTI fiber tracts with uncertainty levels, on Vulkan"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The most a fiber file may hold, in GiB, and what compressed data may inflate to at most (default 16).
    #[arg(long, global = true, value_name = "GIB", value_parser = parse_gib)]
    max_memory: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Render one frame offscreen to a PNG and print its per-pass GPU times.
    Render(RenderArgs),
    /// Time the thesis's grid (levels x kernel x resolution) with GPU timestamps.
    Bench(BenchArgs),
    /// Open a window with the model, DTITool's mouse controls and the plugin's panel.
    #[command(after_help = crate::viewer::panel::help())]
    View(ViewArgs),
    /// Compare two bench --json reports: per cell and pass, B/A with a 95 % interval.
    BenchCompare(CompareArgs),
    /// Print what a fiber file holds and the uncertainty it gives.
    Info {
        /// A fiber file (.vtk, .vtp, .trk, .trk.gz, .tck, .trx or a TRX folder); none: the embedded scene.
        file: Option<PathBuf>,
        #[arg(long)]
        scalar: Option<String>,
        /// MRtrix .tsf per-point scalars for a .tck FILE.
        #[arg(long, value_name = "TSF")]
        tsf: Option<PathBuf>,
        /// A generated model instead of a file: thesis-synthetic, or synthetic:N[xP] (N whole-brain-shaped fibers of P points, 50 by default).
        #[arg(long, conflicts_with = "file")]
        model: Option<synthetic::Model>,
        /// Seed of a generated model.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// The neighbourhood of passes 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Kernel {
    #[value(name = "7", alias = "7x7")]
    Seven,
    #[value(name = "5", alias = "5x5")]
    Five,
}

impl Kernel {
    fn size(self) -> u32 {
        match self {
            Kernel::Seven => 7,
            Kernel::Five => 5,
        }
    }
}

/// Where the passes' scales come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum StyleName {
    /// Scales in tube diameters and pixels: strokes, silhouettes and tones for any model and zoom.
    Pencil,
    /// The thesis's literal values (the benchmark's tables).
    Thesis,
}

/// Screen directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Direction {
    /// In NDC (the thesis): skewed at non-square sizes.
    Ndc,
    /// In pixels.
    Pixels,
}

/// How pass 2 sums its neighbours' directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Signs {
    /// As they are (the thesis): d and -d cancel.
    Summed,
    /// Flipped to agree with the centre's first.
    Aligned,
}

/// Stroke length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Strokes {
    /// A fixed number of pixels (the thesis): strokes shrink on the model when zooming in.
    Pixels,
    /// The sweep grows with the zoom.
    Model,
}

/// Where SSAO finds occluders in thesis mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum SsaoScope {
    /// The level's own fibers (the thesis).
    Level,
    /// Every level's, from a depth pre-pass.
    Global,
}

/// A number of GiB, as bytes.
fn parse_gib(s: &str) -> std::result::Result<u64, String> {
    match s.parse::<f64>() {
        Ok(g) if g.is_finite() && g > 0.0 && g <= 1e6 => Ok((g * (1u64 << 30) as f64) as u64),
        _ => Err("a memory budget is a number of GiB above 0".into()),
    }
}

/// A finite number.
fn finite(s: &str) -> std::result::Result<f32, String> {
    s.parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| "not a finite number".into())
}

/// A finite number of 0 or more.
fn non_negative(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if v >= 0.0 { Ok(v) } else { Err("must be 0 or more".into()) })
}

/// A finite number from 0 to 1.
fn unit(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if (0.0..=1.0).contains(&v) { Ok(v) } else { Err("must be 0 to 1".into()) })
}

/// A finite number above 0.
fn positive(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if v > 0.0 { Ok(v) } else { Err("must be above 0".into()) })
}

/// A zoom: above 0, at most 10,000.
fn zoom(s: &str) -> std::result::Result<f32, String> {
    positive(s).and_then(|v| if v <= 1e4 { Ok(v) } else { Err("the zoom is at most 10000".into()) })
}

/// A level count, 1 to `MAX_LEVELS`.
fn parse_levels(s: &str) -> std::result::Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=MAX_LEVELS).contains(&n) => Ok(n),
        _ => Err(format!("the number of levels must be 1 to {MAX_LEVELS}")),
    }
}

#[derive(Args)]
struct InputArgs {
    /// A fiber file (.vtk, .vtp, .trk, .trk.gz, .tck, .trx or a TRX folder); none: the embedded scene.
    file: Option<PathBuf>,
    /// Scalar that gives each fiber's uncertainty (per fiber, or per point averaged along the fiber).
    #[arg(long)]
    scalar: Option<String>,
    /// Tube radius in millimetres.
    /// [default: render and view: an eighth of the fibers' mean spacing, at least 0.35 (0.35 with --style thesis); bench, whose style is thesis unless --style pencil: 0.35]
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    radius: Option<f32>,
    /// Seed of the random textures.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// MRtrix .tsf per-point scalars for a .tck FILE.
    #[arg(long, value_name = "TSF")]
    tsf: Option<PathBuf>,
    /// A generated model instead of a file: thesis-synthetic (the thesis's size, 4,493 fibers, 1.5 M triangles), or synthetic:N[xP] (N whole-brain-shaped fibers of P points, 50 by default), from --seed.
    #[arg(long, conflicts_with = "file")]
    model: Option<synthetic::Model>,
    /// Turn on the Vulkan validation layer (also FIBERPENCIL_VALIDATION=1).
    #[arg(long)]
    validation: bool,
    /// Fibers handed over instead of FILE (the Python package's), and their name.
    #[arg(skip)]
    given: std::sync::Mutex<Option<(fibers::Fibers, String)>>,
}

#[derive(Args)]
struct StyleArgs {
    /// pencil: scales in tube diameters and pixels; thesis: the thesis's literal values [default: pencil; bench: thesis].
    #[arg(long, value_enum)]
    style: Option<StyleName>,
    /// Turn screen-space ambient occlusion off.
    #[arg(long)]
    no_ssao: bool,
    /// Screen directions (default: pixels; ndc with --style thesis).
    #[arg(long, value_enum)]
    direction: Option<Direction>,
    /// How pass 2 sums directions (default: aligned; summed with --style thesis).
    #[arg(long, value_enum)]
    signs: Option<Signs>,
    /// Passes 2 and 3 as fragment shaders (the thesis) or compute shaders.
    #[arg(long, value_enum, default_value_t = Post::Fragment)]
    post: Post,
    /// Stroke length with --style thesis (the pencil style's strokes are --stroke-pixels long).
    #[arg(long, value_enum)]
    strokes: Option<Strokes>,
    /// Where SSAO finds occluders in thesis mode.
    #[arg(long, value_enum, default_value_t = SsaoScope::Level)]
    ssao: SsaoScope,
    /// Do not draw level I (1-based); repeatable.
    #[arg(long = "disable-level", value_name = "I")]
    disable_level: Vec<usize>,
    /// Pencil: depth difference, in tube diameters, within which neighbours are the same surface [default: 3].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    surface_diameters: Option<f32>,
    /// Pencil: depth jump, in tube diameters, that makes a silhouette [default: 30].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    outline_diameters: Option<f32>,
    /// Pencil: the size of a texture dot on screen, in pixels [default: 1.5].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    dot_pixels: Option<f32>,
    /// Pencil: a stroke's length in pixels [default: 13].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    stroke_pixels: Option<f32>,
    /// Pencil: how much of the level's colour tints a tube where no stroke falls, 0 to 1 [default: 0.4].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    wash: Option<f32>,
    /// Pencil: how far a stroke lightens towards its ends, 0 (as dark to its end) to 1 (white a step past it) [default: 1].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    taper: Option<f32>,
    /// Pencil: the least tube radius on screen, in pixels, 0 for none [default: 2.5; 0 with --radius].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    tube_pixels: Option<f32>,
    /// Thesis: linear-depth difference within which neighbours count as the same surface [default: 0.01].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    depth_threshold: Option<f32>,
    /// Outline radius in pixels (at most the kernel's half size).
    #[arg(long, default_value_t = 1)]
    outline_size: i32,
    /// Thesis: linear-depth difference that makes an outline [default: 0.01].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    outline_depth_threshold: Option<f32>,
    /// Thesis: SSAO's depth difference below which a neighbour does not occlude [default: 0.0005].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    ssao_depth_threshold: Option<f32>,
    /// Thesis: SSAO's depth difference of the strongest occlusion [default: 0.01].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    ssao_min_distance: Option<f32>,
    /// Thesis: SSAO's depth range over which occlusion fades out again [default: 0.05].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    ssao_max_distance: Option<f32>,
    /// Background colour as R,G,B in 0..1.
    #[arg(long, default_value = "1,1,1", value_parser = parse_rgb)]
    background: Rgb,
    /// The share of the random textures' columns that hold dots, 0 to 1 [default: 0.1; 0.35 with --style thesis].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    texture_density: Option<f32>,
    /// The levels' default colours and grey ranges (default: distinct; thesis with --style thesis).
    #[arg(long, value_enum)]
    palette: Option<Palette>,
    /// Level colours as R,G,B in 0..1, one --color per level, least uncertain first.
    #[arg(long = "color", value_name = "R,G,B", value_parser = parse_rgb)]
    colors: Vec<Rgb>,
}

/// What `render` and `view` draw: the levels and the passes.
#[derive(Args)]
struct FrameArgs {
    /// Number of uncertainty levels, 1 to 4, at the quantiles (default: one per TRX group, else 2).
    #[arg(long, value_parser = parse_levels)]
    levels: Option<usize>,
    /// Thresholds between levels, increasing (instead of quantiles; sets the number of levels).
    #[arg(long, value_delimiter = ',', conflicts_with = "levels", allow_negative_numbers = true, value_parser = finite)]
    thresholds: Option<Vec<f32>>,
    /// Neighbourhood for mean direction, outline and SSAO.
    #[arg(long, value_enum, default_value_t = Kernel::Seven)]
    kernel: Kernel,
    /// Format of the two G-buffers.
    #[arg(long, value_enum, default_value_t = GBuffer::Rgba32f)]
    gbuffer: GBuffer,
    /// thesis: the three passes per level; fused: one of each for all levels [default: fused; thesis with --style thesis].
    #[arg(long, value_enum)]
    mode: Option<Mode>,
}

/// How the command line styles the scene's levels, checked against the
/// scene once it is loaded.
struct LevelStyle {
    colors: Vec<[f32; 3]>,
    hidden: Vec<usize>,
}

impl FrameArgs {
    /// The scene options, the levels' style and the pass settings.
    fn resolve(&self, input: &InputArgs, style: &StyleArgs) -> Result<(SceneOptions, LevelStyle, Settings)> {
        let options = input.scene_options(self.levels, self.thresholds.clone());
        let (options, mut settings) = style.resolve(StyleName::Pencil, self.kernel, input, options)?;
        settings.mode = self.mode.unwrap_or(settings.mode);
        Ok((options, style.level_style(), settings))
    }
}

/// Anatomy behind the fibers (src/slices.rs).
#[derive(Args)]
struct SliceArgs {
    /// A NIfTI volume (.nii, .nii.gz) whose slices are drawn with the fibers, where its affine puts them.
    #[arg(long, value_name = "FILE")]
    volume: Option<PathBuf>,
    /// The slices, comma-separated: any of axial:Z, coronal:Y and sagittal:X, in world millimetres [default: all three through the volume's centre].
    #[arg(long, value_name = "PLANE:MM,...", requires = "volume", allow_hyphen_values = true)]
    slices: Option<SliceList>,
    /// The values drawn at the colour map's ends [default: the 2nd and 98th percentiles of the voxels that hold data].
    #[arg(long, value_name = "LOW:HIGH", value_parser = parse_window, requires = "volume", allow_hyphen_values = true)]
    slice_window: Option<(f32, f32)>,
    /// The slices' colour map.
    #[arg(long, value_enum, default_value = "grey", requires = "volume")]
    slice_colormap: Colormap,
    /// 1: the colour map's colours; less: mixed toward the background (the slices still hide what is behind them).
    #[arg(long, default_value_t = 1.0, value_parser = unit, requires = "volume")]
    slice_opacity: f32,
}

impl SliceArgs {
    fn style(&self) -> SliceStyle {
        SliceStyle { window: self.slice_window, colormap: self.slice_colormap, opacity: self.slice_opacity }
    }

    /// The slices to draw over `background`; none without --volume.
    fn slices(&self, background: [f32; 3]) -> Result<Vec<Slice>> {
        let Some(path) = &self.volume else { return Ok(Vec::new()) };
        let anatomy = Anatomy::load(path)?;
        let list = self.slices.as_ref().map_or_else(|| anatomy.centre_slices(), |l| l.0.clone());
        anatomy
            .slices(&list, &self.style(), background)
            .map_err(|why| Error::Usage(format!("{}: {why}", path.display())))
    }
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    style: StyleArgs,
    #[command(flatten)]
    frame: FrameArgs,
    #[command(flatten)]
    anatomy: SliceArgs,
    /// Degrees about the superior axis; 0 looks from the right.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = finite)]
    azimuth: f32,
    /// Degrees above the axial plane.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = finite)]
    elevation: f32,
    /// 1 fits the model's bounding box in the image; 2 is twice as close.
    #[arg(long, default_value_t = 1.0, value_parser = zoom, allow_hyphen_values = true)]
    zoom: f32,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, default_value = "1380x900", value_parser = parse_size)]
    size: (u32, u32),
    /// Output PNG.
    #[arg(short, long, default_value = "fiberpencil.png")]
    output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    overwrite: bool,
    /// Print the frame's plan (each pass, what it reads and writes, its timestamp) and exit without rendering.
    #[arg(long)]
    print_plan: bool,
    /// Write the picture even where it would be blank (every level hidden, no fiber in view).
    #[arg(long)]
    allow_empty: bool,
    /// Count each pass's work (pipeline statistics) and print it beside its time.
    #[arg(long)]
    counters: bool,
    /// Capture the frame in RenderDoc, when fiberpencil runs under it (docs/PROFILING.md).
    #[arg(long)]
    capture: bool,
    /// Level of detail: drop the points whose dropping moves a fiber by less than this many pixels (off by default).
    #[arg(long, value_name = "PIXELS", value_parser = positive)]
    lod: Option<f32>,
    /// Measure the picture (strokes along the fibers, outline share, isolated dark pixels, level colour distances, stroke sizes) into this JSON file.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
}

#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    style: StyleArgs,
    #[command(flatten)]
    frame: FrameArgs,
    #[command(flatten)]
    anatomy: SliceArgs,
    /// Window size as WIDTHxHEIGHT (the panel takes 320 of the width).
    #[arg(long, default_value = "1380x900", value_parser = parse_size)]
    size: (u32, u32),
    /// Present as fast as possible instead of at the display's rate (for measuring).
    #[arg(long)]
    no_vsync: bool,
    /// Run a scripted session (input events, panel actions, waits, screenshots, reports); see src/viewer/script.rs.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Where "reload shaders" compiles from.
    #[arg(long, default_value_os_t = crate::shaders::source_dir())]
    shaders: PathBuf,
}

#[derive(Args)]
struct CompareArgs {
    /// The report to compare against.
    a: PathBuf,
    /// The report compared.
    b: PathBuf,
    /// A difference is real when the interval lies beyond 1 by this many percent: the interval covers the
    /// noise within each run, the margin the shift between runs of the same build (a few percent on a shared machine).
    #[arg(long, default_value_t = 5.0, value_parser = non_negative)]
    margin: f32,
    /// Exit with 1 when a cell or pass of B is really slower by more than this many percent.
    #[arg(long, value_parser = non_negative)]
    fail_above: Option<f32>,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    style: StyleArgs,
    /// Level counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4", value_parser = parse_levels)]
    levels: Vec<usize>,
    /// Kernels to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "7,5")]
    kernels: Vec<Kernel>,
    /// Modes to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "thesis")]
    modes: Vec<Mode>,
    /// Post passes to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "fragment")]
    posts: Vec<Post>,
    /// SSAO variants to time: level (the thesis), global, off.
    #[arg(long = "ssao-variants", value_enum, value_delimiter = ',', default_value = "level")]
    ssao_variants: Vec<Ssao>,
    /// G-buffer formats to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "rgba32f")]
    gbuffers: Vec<GBuffer>,
    /// Resolutions to time, WIDTHxHEIGHT.
    #[arg(long, value_delimiter = ',', default_value = "500x500,1380x900", value_parser = parse_size)]
    sizes: Vec<(u32, u32)>,
    /// Frames timed per cell, 1 to 1,000,000, or auto (until the median's 95 % interval is within ±2 % of it).
    #[arg(long, default_value = "5", value_parser = parse_frames)]
    frames: Frames,
    /// Frames rendered and not timed before each cell, up to 1,000,000.
    #[arg(long, default_value_t = Grid::default().warmup, value_parser = parse_warmup)]
    warmup: usize,
    /// Degrees the camera turns per frame.
    #[arg(long, default_value_t = Grid::default().orbit_degrees, allow_hyphen_values = true, value_parser = finite)]
    orbit: f32,
    /// Also time the tubes alone with a trivial shader (the floor) in every cell.
    #[arg(long)]
    floor: bool,
    /// Write every figure as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the tables as markdown here (they are printed either way).
    #[arg(long)]
    markdown: Option<PathBuf>,
    /// Replace the JSON and markdown files if they exist.
    #[arg(long)]
    overwrite: bool,
    /// Count each pass's work (pipeline statistics) and its overdraw, into the reports.
    #[arg(long)]
    counters: bool,
    /// Refuse to run where the figures would not be benchmarks: a debug build, the validation layer on.
    #[arg(long)]
    check: bool,
}

/// A frame count, 1 to 1,000,000, or auto.
fn parse_frames(s: &str) -> std::result::Result<Frames, String> {
    match s.parse::<usize>() {
        _ if s == "auto" => Ok(Frames::Auto),
        Ok(n) if (1..=bench::MAX_FRAMES).contains(&n) => Ok(Frames::Count(n)),
        _ => Err("a frame count is a whole number from 1 to 1000000, or auto".into()),
    }
}

/// A warm-up frame count, 0 to 1,000,000.
fn parse_warmup(s: &str) -> std::result::Result<usize, String> {
    if s == "0" {
        return Ok(0);
    }
    match parse_frames(s) {
        Ok(Frames::Count(n)) => Ok(n),
        _ => Err("a warm-up is a whole number of frames from 0 to 1000000".into()),
    }
}

fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("{s:?} is not a size like 1380x900");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h) = (w.parse::<u32>().map_err(|_| bad())?, h.parse::<u32>().map_err(|_| bad())?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("{s:?}: width and height must be 1 to 16384"));
    }
    Ok((w, h))
}

/// Refuses to replace an existing file, or to write into a missing folder,
/// before any work is done.
fn check_output(path: &Path, overwrite: bool) -> Result<()> {
    if path.exists() && !overwrite {
        return Err(Error::Usage(format!(
            "{} already exists: pass --overwrite to replace it, or choose another path",
            path.display()
        )));
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        return Err(Error::Usage(format!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            folder.display()
        )));
    }
    Ok(())
}

/// A colour of display values in 0..1.
#[derive(Clone, Copy, Debug)]
struct Rgb([f32; 3]);

fn parse_rgb(s: &str) -> std::result::Result<Rgb, String> {
    let values: Vec<f32> = s.split(',').map(|v| v.trim().parse().unwrap_or(f32::NAN)).collect();
    match values[..] {
        [r, g, b] if values.iter().all(|v| (0.0..=1.0).contains(v)) => Ok(Rgb([r, g, b])),
        _ => Err("a colour is three numbers in 0..1 like 1,0.5,0".into()),
    }
}

impl InputArgs {
    fn scene_options(&self, levels: Option<usize>, thresholds: Option<Vec<f32>>) -> SceneOptions {
        SceneOptions {
            scalar: self.scalar.clone(),
            levels,
            thresholds,
            radius: Some(self.radius.unwrap_or(0.35)),
            ..Default::default()
        }
    }

    fn gpu(&self) -> Result<std::sync::Arc<Gpu>> {
        let mut options = GpuOptions::from_env();
        options.validation |= self.validation;
        Gpu::new(&options)
    }

    /// The fibers of the file (or the model, or the embedded scene) and their name.
    fn fibers(&self) -> Result<(fibers::Fibers, String)> {
        if let Some(given) = self.given.lock().unwrap_or_else(|e| e.into_inner()).take() {
            return Ok(given);
        }
        load(self.file.as_deref(), self.tsf.as_deref(), self.model.map(|m| (m, self.seed)))
    }

    /// The scene of the file (or the model, or the embedded scene) and its name.
    fn scene(&self, options: &SceneOptions, style: &LevelStyle) -> Result<(Scene, String)> {
        let (fibers, name) = self.fibers()?;
        let mut scene = Scene::new(fibers, options)?;
        scene.style(&style.colors, &style.hidden)?;
        Ok((scene, name))
    }
}

impl StyleArgs {
    /// The scene options and pass settings of the style given, else of
    /// `default` (the command's), for a kernel of `kernel`.
    fn resolve(
        &self,
        default: StyleName,
        kernel: Kernel,
        input: &InputArgs,
        mut options: SceneOptions,
    ) -> Result<(SceneOptions, Settings)> {
        let name = self.style.unwrap_or(default);
        let mut settings = self.settings(name, kernel)?;
        if let (Style::Pencil(p), Some(_), None) = (&mut settings.style, input.radius, self.tube_pixels) {
            // A radius asked for is the one drawn.
            p.tube_pixels = 0.0;
        }
        if name == StyleName::Pencil {
            let pencil = SceneOptions::pencil();
            (options.radius, options.texture_density, options.palette) =
                (input.radius.or(pencil.radius), pencil.texture_density, pencil.palette);
        }
        options.texture_density = self.texture_density.unwrap_or(options.texture_density);
        options.palette = self.palette.unwrap_or(options.palette);
        Ok((options, settings))
    }

    /// The pass parameters of style `name` for a kernel of `kernel`.
    fn settings(&self, name: StyleName, kernel: Kernel) -> Result<Settings> {
        let only = |given: bool, flag: &str, style: &str, instead: &str| {
            if given {
                Err(Error::Usage(format!("{flag} is a --style {style} setting; {instead}")))
            } else {
                Ok(())
            }
        };
        let mut s = match name {
            StyleName::Pencil => {
                let pencil_only =
                    "the pencil style takes its depths in tube diameters (--surface-diameters, --outline-diameters)";
                only(self.depth_threshold.is_some(), "--depth-threshold", "thesis", pencil_only)?;
                only(self.outline_depth_threshold.is_some(), "--outline-depth-threshold", "thesis", pencil_only)?;
                let ssao = self.ssao_depth_threshold.or(self.ssao_min_distance).or(self.ssao_max_distance);
                only(
                    ssao.is_some(),
                    "--ssao-depth-threshold, --ssao-min-distance and --ssao-max-distance",
                    "thesis",
                    "the pencil style scales SSAO with --surface-diameters",
                )?;
                only(
                    self.strokes.is_some(),
                    "--strokes",
                    "thesis",
                    "the pencil style's strokes are --stroke-pixels long",
                )?;
                let mut s = Settings::pencil();
                let Style::Pencil(p) = &mut s.style else { unreachable!() };
                p.surface_diameters = self.surface_diameters.unwrap_or(p.surface_diameters);
                p.outline_diameters = self.outline_diameters.unwrap_or(p.outline_diameters);
                p.dot_pixels = self.dot_pixels.unwrap_or(p.dot_pixels);
                p.stroke_pixels = self.stroke_pixels.unwrap_or(p.stroke_pixels);
                p.wash = self.wash.unwrap_or(p.wash);
                p.taper = self.taper.unwrap_or(p.taper);
                p.tube_pixels = self.tube_pixels.unwrap_or(p.tube_pixels);
                s
            }
            StyleName::Thesis => {
                let thesis_only = "--style thesis takes the thesis's fractions of the depth range";
                only(self.surface_diameters.is_some(), "--surface-diameters", "pencil", thesis_only)?;
                only(self.outline_diameters.is_some(), "--outline-diameters", "pencil", thesis_only)?;
                only(
                    self.dot_pixels.is_some(),
                    "--dot-pixels",
                    "pencil",
                    "the thesis's texture spans the bounding box",
                )?;
                only(
                    self.stroke_pixels.is_some(),
                    "--stroke-pixels",
                    "pencil",
                    "the thesis's sweep takes the kernel's 2k + 1 steps of a pixel (--strokes model: of the zoom)",
                )?;
                only(self.wash.is_some(), "--wash", "pencil", "the thesis leaves the tubes white")?;
                only(self.taper.is_some(), "--taper", "pencil", "the thesis's strokes are as dark to their ends")?;
                only(self.tube_pixels.is_some(), "--tube-pixels", "pencil", "the thesis's tubes are --radius wide")?;
                let mut s = Settings::default();
                s.depth_threshold = self.depth_threshold.unwrap_or(s.depth_threshold);
                s.outline_depth_threshold = self.outline_depth_threshold.unwrap_or(s.outline_depth_threshold);
                s.ssao_depth_threshold = self.ssao_depth_threshold.unwrap_or(s.ssao_depth_threshold);
                s.ssao_min_depth_distance = self.ssao_min_distance.unwrap_or(s.ssao_min_depth_distance);
                s.ssao_max_depth_distance = self.ssao_max_distance.unwrap_or(s.ssao_max_depth_distance);
                s.strokes_model = self.strokes == Some(Strokes::Model);
                s
            }
        };
        if let Some(d) = self.direction {
            s.pixel_directions = d == Direction::Pixels;
        }
        if let Some(signs) = self.signs {
            s.aligned_directions = signs == Signs::Aligned;
        }
        let kernel = kernel.size();
        s.kernel_size = (kernel / 2) as i32;
        s.ssao = !self.no_ssao;
        s.ssao_global = self.ssao == SsaoScope::Global;
        s.post = self.post;
        s.outline_size = self.outline_size;
        if !(0..=s.kernel_size).contains(&self.outline_size) {
            return Err(Error::Usage(format!(
                "--outline-size must be 0 to {} for a {kernel}x{kernel} kernel",
                s.kernel_size
            )));
        }
        s.background = self.background.0;
        Ok(s)
    }

    /// The --color and --disable-level flags.
    fn level_style(&self) -> LevelStyle {
        LevelStyle { colors: self.colors.iter().map(|c| c.0).collect(), hidden: self.disable_level.clone() }
    }
}

/// The file's fibers (the embedded scene without one) and a name to show;
/// what the loader worked around is printed as warnings.
fn load(
    file: Option<&Path>,
    tsf: Option<&Path>,
    model: Option<(synthetic::Model, u64)>,
) -> Result<(fibers::Fibers, String)> {
    let what = match (file, model) {
        (Some(path), _) => format!("loading {}", path.display()),
        (None, Some((model, _))) => format!("making {model}"),
        (None, None) => "loading the embedded scene".into(),
    };
    let step = crate::progress::Step::start(&what, None);
    let (fibers, name) = fibers::load_named(file, tsf, model)?;
    step.finish();
    for w in &fibers.warnings {
        eprintln!("fiberpencil: warning: {w}");
    }
    Ok((fibers, name))
}

/// A note for each level the frame cannot draw.
fn empty_level_notes(scene: &Scene) -> Vec<String> {
    let mut notes = Vec::new();
    for i in scene.empty_levels() {
        let what = if scene.levels[i].fibers == 0 { "no fibers" } else { "only fibers too short for a tube" };
        notes.push(format!("note: level {} holds {what}: it is not drawn", i + 1));
    }
    notes
}

/// `render`: with `to_file`, writes the PNG (and --stats) and prints the
/// frame's times; else only draws. The picture, RGBA8, top row first.
fn render(args: &RenderArgs, to_file: bool) -> Result<Vec<u8>> {
    if args.print_plan && !to_file {
        return Err(Error::Usage("--print-plan prints the plan: run it on the command line".into()));
    }
    if !args.print_plan && to_file {
        check_output(&args.output, args.overwrite)?;
        if let Some(stats) = &args.stats {
            check_output(stats, args.overwrite)?;
        }
    }
    let (options, style, settings) = args.frame.resolve(&args.input, &args.style)?;
    let (mut scene, name) = args.input.scene(&options, &style)?;
    let slices = args.anatomy.slices(settings.background)?;
    let (w, h) = args.size;
    let camera = Camera::framing(scene.aabb.0, scene.aabb.1, args.azimuth, args.elevation, args.zoom);
    if let Some(pixels) = args.lod {
        let before: u64 = scene.tube_points.iter().map(|&n| n as u64).sum();
        let tolerance = pixels * camera.pixel_mm(w, h);
        scene.set_lod(tolerance);
        let after: u64 = scene.tube_points.iter().map(|&n| n as u64).sum();
        say!("level of detail: {after} of {before} points kept (within {tolerance:.3} mm, {pixels} px)");
    }
    for note in empty_level_notes(&scene) {
        say!("{note}");
    }
    if args.print_plan {
        let extent = ash::vk::Extent2D { width: w, height: h };
        let corners: Vec<_> = slices.iter().flat_map(|s| s.corners()).collect();
        let camera = camera.holding(&corners);
        let settings = settings.for_view(&camera, extent, scene.radius);
        let plan = Plan::frame(&settings, &scene.drawn(), extent, camera.zoom, !slices.is_empty());
        let drawn: Vec<String> = scene.drawn().iter().map(|l| (l.index + 1).to_string()).collect();
        let (mode, post) = (format!("{:?}", settings.mode), format!("{:?}", settings.post));
        say!(
            "{name}: a {} frame ({} post passes) of level(s) {} at {w}x{h}:",
            mode.to_lowercase(),
            post.to_lowercase(),
            drawn.join(", ")
        );
        say!("{plan}");
        return Ok(Vec::new());
    }
    if scene.drawn().is_empty() && !args.allow_empty {
        let why = if scene.levels.iter().any(|l| l.shown) {
            "no shown level has a tube to draw"
        } else {
            "every level is disabled (--disable-level)"
        };
        return Err(Error::Usage(format!("the picture would be blank: {why}; pass --allow-empty to write it anyway")));
    }
    let gpu = args.input.gpu()?;
    let mut renderer = Renderer::with_gbuffer(&gpu, args.frame.gbuffer)?;
    renderer.set_scene(&scene, args.input.seed)?;
    renderer.set_slices(&slices)?;
    renderer.resize(w, h)?;
    if args.counters && !renderer.set_counters(true) {
        eprintln!("fiberpencil: note: {} has no pipeline-statistics queries: no counters", gpu.info.name);
    }
    let mut capture = args.capture.then(start_capture).flatten();
    let report = renderer.render(&scene, &camera, &settings)?;
    if let Some(rd) = capture.as_mut() {
        rd.end_frame_capture(std::ptr::null(), std::ptr::null());
        say!("RenderDoc captured the frame");
    }
    let pixels = renderer.read_color()?;
    if !args.allow_empty && !scene.drawn().is_empty() && is_blank(&pixels, settings.background) {
        return Err(Error::Usage(format!(
            "the picture would be blank: no fiber is in view (at zoom {} the model may be too small to see, or the camera inside it); pass --allow-empty to write it anyway",
            args.zoom
        )));
    }
    if !to_file {
        drop(renderer);
        gpu.check_validation()?;
        return Ok(pixels);
    }
    crate::image::write_png(&args.output, args.overwrite, w, h, &pixels)?;
    if let Some(path) = &args.stats {
        let stats = crate::stats::measure(&mut renderer, &scene, &camera, &settings, &pixels)?;
        let text = serde_json::to_string_pretty(&stats).expect("stats serialise") + "\n";
        crate::output::write_text(path, args.overwrite, &text)?;
        say!(
            "stats: {:.1} % of {} stroke pixels along their fiber, outline {:.1} % of {} drawn pixels, {} isolated dark pixels ({} beside an outline, {} at a level boundary), level colour distance {}, stroke width {:.1} px and length {:.1} px (medians); wrote {}",
            100.0 * stats.orientation_agreement,
            stats.stroke_pixels,
            100.0 * stats.outline_share,
            stats.drawn_pixels,
            stats.isolated_dark_pixels,
            stats.isolated_dark_kinds.beside_an_outline,
            stats.isolated_dark_kinds.at_a_level_boundary,
            stats.min_level_distance.map_or("-".into(), |d| format!("{d:.1}")),
            stats.stroke_width.median,
            stats.stroke_length.median,
            path.display()
        );
    }

    let levels = scene.levels.len();
    say!(
        "{name}: {} fibers, {} triangles drawn, {levels} levels, tubes of radius {:.2} mm",
        scene.fibers.len(),
        report.triangles,
        settings.tube_radius(&camera, ash::vk::Extent2D { width: w, height: h }, scene.radius)
    );
    say!("device: {}", gpu.info.name);
    say!("driver: {} {}", gpu.info.driver_name, gpu.info.driver_info);
    match report.gpu_ms {
        Some(total) => {
            for p in &report.passes {
                match &p.counters {
                    Some(c) => say!(
                        "  {:<24} {:>9.3} ms  primitives {:>9}  clipped out {:>9}  vertices {:>9}  fragments {:>10}  compute {:>9}",
                        p.name,
                        p.ms,
                        c.input_assembly_primitives,
                        c.clipping_primitives,
                        c.vertex_shader_invocations,
                        c.fragment_shader_invocations,
                        c.compute_shader_invocations
                    ),
                    None => say!("  {:<24} {:>9.3} ms", p.name, p.ms),
                }
            }
            say!("  {:<24} {:>9.3} ms", "frame (GPU)", total);
        }
        None => say!("  this device takes no timestamps on its graphics queue: wall time only"),
    }
    say!("  {:<24} {:>9.3} ms", "frame (submit to fence)", report.wall_ms);
    say!("wrote {}", args.output.display());
    drop(renderer);
    gpu.check_validation()?;
    Ok(pixels)
}

/// Parses `fiberpencil SUBCOMMAND ARGS`; a bad flag is one sentence.
fn parse(subcommand: &str, args: &[String]) -> Result<Cli> {
    let argv = ["fiberpencil".to_string(), subcommand.to_string()].into_iter().chain(args.iter().cloned());
    Cli::try_parse_from(argv).map_err(|e| Error::Usage(one_line(&e, Some(subcommand))))
}

/// Runs `f` with nothing printed, `fibers` (and their name) standing for
/// the input file, within --max-memory.
fn quietly<T>(cli: &mut Cli, fibers: Option<(fibers::Fibers, String)>, f: impl FnOnce(&Cli) -> Result<T>) -> Result<T> {
    if let Some(given) = fibers {
        let input = match &mut cli.command {
            Command::Render(a) => &mut a.input,
            Command::Bench(a) => &mut a.input,
            _ => unreachable!("only render and bench take fibers"),
        };
        if input.file.is_some() || input.model.is_some() {
            return Err(Error::Usage("give the fibers or a file (or --model), not both".into()));
        }
        *input.given.get_mut().unwrap_or_else(|e| e.into_inner()) = Some(given);
    }
    if let Some(bytes) = cli.max_memory {
        budget::set_cap(bytes);
    }
    QUIET.store(true, Ordering::Relaxed);
    let result = f(cli);
    QUIET.store(false, Ordering::Relaxed);
    result
}

/// `fiberpencil render ARGS` without the PNG: (width, height, RGBA8 rows,
/// top row first). `fibers`, when given, stand for FILE. Prints nothing.
pub fn render_image(args: &[String], fibers: Option<(fibers::Fibers, String)>) -> Result<(u32, u32, Vec<u8>)> {
    let mut cli = parse("render", args)?;
    quietly(&mut cli, fibers, |cli| match &cli.command {
        Command::Render(a) => render(a, false).map(|pixels| (a.size.0, a.size.1, pixels)),
        _ => unreachable!("parsed as render"),
    })
}

/// `fiberpencil bench ARGS` (give it --json FILE to keep its report);
/// `fibers`, when given, stand for FILE. Prints nothing.
pub fn bench(args: &[String], fibers: Option<(fibers::Fibers, String)>) -> Result<()> {
    let mut cli = parse("bench", args)?;
    quietly(&mut cli, fibers, |cli| match &cli.command {
        Command::Bench(a) => run_bench(a),
        _ => unreachable!("parsed as bench"),
    })
}

/// RenderDoc's in-application API, capturing from now on, where its
/// library is loaded in this process; else a note saying how to get it.
fn start_capture() -> Option<renderdoc::RenderDoc<renderdoc::V110>> {
    match renderdoc::RenderDoc::<renderdoc::V110>::new() {
        Ok(mut rd) => {
            rd.start_frame_capture(std::ptr::null(), std::ptr::null());
            Some(rd)
        }
        Err(_) => {
            eprintln!(
                "fiberpencil: note: RenderDoc is not loaded, so nothing is captured: launch fiberpencil from RenderDoc or with renderdoccmd capture (docs/PROFILING.md)"
            );
            None
        }
    }
}

/// Whether every pixel is the background colour.
fn is_blank(rgba: &[u8], background: [f32; 3]) -> bool {
    let bg = background.map(|c| (c * 255.0).round() as i32);
    rgba.chunks_exact(4).all(|p| (0..3).all(|k| (p[k] as i32 - bg[k]).abs() <= 1))
}

fn view(args: &ViewArgs) -> Result<()> {
    let (scene, style, settings) = args.frame.resolve(&args.input, &args.style)?;
    crate::viewer::run(crate::viewer::Options {
        file: args.input.file.clone(),
        tsf: args.input.tsf.clone(),
        model: args.input.model.map(|m| (m, args.input.seed)),
        scene,
        colors: style.colors,
        hidden: style.hidden,
        seed: args.input.seed,
        settings,
        gbuffer: args.frame.gbuffer,
        size: args.size,
        vsync: !args.no_vsync,
        script: args.script.clone(),
        validation: args.input.validation || GpuOptions::from_env().validation,
        shaders: args.shaders.clone(),
        volume: args.anatomy.volume.clone(),
        slices: args.anatomy.slices.as_ref().map(|l| l.0.clone()).unwrap_or_default(),
        slice_style: args.anatomy.style(),
    })
}

fn progress_bar(done: usize, total: usize, cell: &str) {
    let mut err = std::io::stderr();
    if !err.is_terminal() {
        return;
    }
    let width = 30;
    let filled = width * done / total.max(1);
    let _ = write!(err, "\r\x1b[2K[{}{}] {done}/{total} {cell}", "#".repeat(filled), ".".repeat(width - filled));
    if done == total {
        let _ = writeln!(err);
    }
    let _ = err.flush();
}

fn run_bench(args: &BenchArgs) -> Result<()> {
    for path in args.json.iter().chain(&args.markdown) {
        check_output(path, args.overwrite)?;
    }
    let validation = args.input.validation || GpuOptions::from_env().validation;
    if args.check && cfg!(debug_assertions) {
        return Err(Error::Usage(
            "bench --check: this is a debug build, whose figures are not benchmarks (build with --release)".into(),
        ));
    }
    if args.check && validation {
        return Err(Error::Usage(
            "bench --check: the validation layer is on, and its figures are not benchmarks".into(),
        ));
    }
    // Check the pass parameters and colours once before any work.
    for &kernel in &args.kernels {
        args.style.resolve(StyleName::Thesis, kernel, &args.input, SceneOptions::default())?;
    }
    let style = args.style.level_style();
    if let Some(&n) = args.levels.iter().find(|&&n| !style.colors.is_empty() && style.colors.len() != n) {
        return Err(Error::Usage(format!("{} --color given for {n} levels: give one per level", style.colors.len())));
    }
    let started = std::time::Instant::now();
    let (fibers, name) = args.input.fibers()?;
    let load_s = started.elapsed().as_secs_f64();
    let bytes = match (&args.input.file, args.input.model) {
        (Some(path), _) => std::fs::metadata(path).ok().map(|m| m.len()),
        (None, Some(_)) => None,
        (None, None) => Some(fibers::DEFAULT_SCENE.len() as u64),
    };
    let workload = Workload { name, fibers, bytes, load_s };
    let grid = Grid {
        levels: args.levels.clone(),
        kernels: args.kernels.iter().map(|k| k.size()).collect(),
        modes: args.modes.clone(),
        posts: args.posts.clone(),
        ssao: args.ssao_variants.clone(),
        sizes: args.sizes.clone(),
        frames: args.frames,
        warmup: args.warmup,
        orbit_degrees: args.orbit,
        floor: args.floor,
        gbuffers: args.gbuffers.clone(),
    };
    let options = args.input.scene_options(None, None);
    let (options, settings) = args.style.resolve(StyleName::Thesis, Kernel::Seven, &args.input, options)?;
    let gpu = args.input.gpu()?;
    let restyle = |scene: &mut Scene| scene.style(&style.colors, &style.hidden);
    // Ctrl-C stops after the frame being drawn; what is finished is written.
    static STOP: AtomicBool = AtomicBool::new(false);
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed));
    let mut files = ReportFiles { json: args.json.clone(), markdown: args.markdown.clone(), overwrite: args.overwrite };
    let hooks = bench::Hooks {
        style: &restyle,
        progress: &mut progress_bar,
        finished_cell: &mut |report| files.write(report),
        stop: &STOP,
    };
    let options = bench::Options {
        scene: options,
        seed: args.input.seed,
        settings,
        counters: args.counters,
        environment: bench::Environment::here(validation),
    };
    if args.counters && !gpu.info.pipeline_statistics {
        eprintln!("fiberpencil: note: {} has no pipeline-statistics queries: no counters", gpu.info.name);
    }
    let report = bench::run(&gpu, workload, &grid, &options, hooks);
    let report = report.map_err(|e| match (&args.json, &args.markdown) {
        (None, None) => e,
        _ => Error::Usage(format!("{e}; the cells finished before are in {}", files.names())),
    })?;
    // The files hold every finished cell already; write them once more for the last word.
    files.write(&report)?;
    say!("{}", bench::report::markdown(&report));
    for path in args.json.iter().chain(&args.markdown) {
        say!("wrote {}", path.display());
    }
    if report.interrupted {
        return Err(Error::Usage(format!(
            "interrupted: {} of {} cells measured{}",
            report.cells.len(),
            grid.cells(),
            if args.json.is_some() || args.markdown.is_some() {
                format!(", written to {}", files.names())
            } else {
                String::new()
            }
        )));
    }
    gpu.check_validation()
}

/// The benchmark's JSON and markdown reports, written after every cell.
struct ReportFiles {
    json: Option<PathBuf>,
    markdown: Option<PathBuf>,
    /// Whether an existing file may be replaced; true once this run wrote it.
    overwrite: bool,
}

impl ReportFiles {
    fn write(&mut self, report: &bench::Report) -> Result<()> {
        if let Some(path) = &self.json {
            let json = serde_json::to_string_pretty(report).expect("the report serialises");
            crate::output::write_text(path, self.overwrite, &json)?;
        }
        if let Some(path) = &self.markdown {
            crate::output::write_text(path, self.overwrite, &bench::report::markdown(report))?;
        }
        self.overwrite = true;
        Ok(())
    }

    fn names(&self) -> String {
        let names: Vec<String> = self.json.iter().chain(&self.markdown).map(|p| p.display().to_string()).collect();
        names.join(" and ")
    }
}

fn bench_compare(args: &CompareArgs) -> Result<()> {
    let read = |path: &Path| -> Result<serde_json::Value> {
        let bytes = fibers::read_regular_file(path)?;
        serde_json::from_slice(&bytes)
            .map_err(|e| Error::Usage(format!("{} is not a bench --json report ({e})", path.display())))
    };
    let (a, b) = (read(&args.a)?, read(&args.b)?);
    let comparison = bench::compare::compare(&a, &b, args.margin as f64 / 100.0).map_err(Error::Usage)?;
    say!("{}", comparison.markdown());
    if let Some(percent) = args.fail_above {
        let slower = comparison.regressions(percent as f64);
        if let Some(first) = slower.first() {
            return Err(Error::Usage(format!(
                "{} cells or passes of B are slower by more than {percent} %, the first {} ({:.3}x)",
                slower.len(),
                first.what,
                first.ratio
            )));
        }
    }
    Ok(())
}

/// What `info` says of a NIfTI volume.
fn volume_info(path: &Path) -> Result<()> {
    let v = crate::volume::load(path)?;
    say!("{}", path.display());
    say!("  NIfTI-{} volume, {}", v.version, v.datatype);
    let dims: Vec<String> = v.dims.iter().map(|d| d.to_string()).collect();
    say!("  voxels: {}", dims.join(" x "));
    let m = v.affine;
    let size = [m.x_axis, m.y_axis, m.z_axis].map(|c| c.truncate().length());
    say!("  voxel size: {:.4} x {:.4} x {:.4} mm", size[0], size[1], size[2]);
    say!("  voxel to world (RAS+ mm), from the {:?}:", v.affine_source);
    for r in 0..3 {
        let row = m.row(r);
        say!("    {:>10.4} {:>10.4} {:>10.4} {:>10.4}", row.x, row.y, row.z, row.w);
    }
    let p = v.percentiles(&[0.0, 1.0, 0.02, 0.98]);
    say!("  values: {} to {}; 2nd and 98th percentiles {} and {}", p[0], p[1], p[2], p[3]);
    Ok(())
}

fn info(
    file: Option<&Path>,
    scalar: Option<&str>,
    tsf: Option<&Path>,
    model: Option<(synthetic::Model, u64)>,
) -> Result<()> {
    if let Some(path) = file.filter(|p| crate::volume::sniff(p)) {
        return volume_info(path);
    }
    let (fibers, name) = load(file, tsf, model)?;
    let (lo, hi) = fibers.bounds();
    say!("{name}");
    say!("  fibers: {}", fibers.len());
    say!("  points: {}", fibers.points.len());
    say!("  bounding box: ({:.1}, {:.1}, {:.1}) to ({:.1}, {:.1}, {:.1}) mm", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    let range = |v: &[f32]| {
        let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        format!("{lo} to {hi}")
    };
    if fibers.fiber_scalars.is_empty() && fibers.point_scalars.is_empty() {
        say!("  scalars: none");
    }
    for s in &fibers.fiber_scalars {
        say!("  per-fiber scalar {:?}: {}", s.name, range(&s.values));
    }
    for s in &fibers.point_scalars {
        say!("  per-point scalar {:?}: {}", s.name, range(&s.values));
    }
    for (name, members) in &fibers.groups {
        say!("  group {name:?}: {} fibers", members.len());
    }
    for note in &fibers.notes {
        say!("  {note}");
    }
    let (values, source) = uncertainty::uncertainty(&fibers, scalar)?;
    say!("  uncertainty: {source}");
    say!("{}", uncertainty::histogram(&values, 12));
    Ok(())
}

/// A command-line error as one line: clap's message with its tip, and
/// where to read more (the help of `subcommand`, where there is one).
fn one_line(e: &clap::Error, subcommand: Option<&str>) -> String {
    let text = e.render().to_string();
    let mut parts = Vec::new();
    let mut more = String::new();
    let mut in_usage = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with("For more information") {
            more = format!(" (see fiberpencil {}--help)", subcommand.map(|s| format!("{s} ")).unwrap_or_default());
        } else if line.starts_with("Usage:") {
            in_usage = true;
        } else if line.is_empty() {
            in_usage = false;
        } else if !in_usage {
            parts.push(line.strip_prefix("error: ").unwrap_or(line).to_string());
        }
    }
    format!("{}{more}", parts.join("; "))
}

/// The command line of `fiberpencil`, from the process's arguments.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let sub = std::env::args().skip(1).find(|a| ["render", "bench", "view", "info"].contains(&a.as_str()));
            eprintln!("fiberpencil: {}", one_line(&e, sub.as_deref()));
            return ExitCode::from(e.exit_code().clamp(1, 255) as u8);
        }
    };
    if let Some(bytes) = cli.max_memory {
        budget::set_cap(bytes);
    }
    let result = match &cli.command {
        Command::Render(args) => render(args, true).map(drop),
        Command::Bench(args) => run_bench(args),
        Command::View(args) => view(args),
        Command::BenchCompare(args) => bench_compare(args),
        Command::Info { file, scalar, tsf, model, seed } => {
            info(file.as_deref(), scalar.as_deref(), tsf.as_deref(), model.map(|m| (m, *seed)))
        }
    };
    match result {
        Ok(()) | Err(Error::ClosedOutput) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fiberpencil: {e}");
            ExitCode::FAILURE
        }
    }
}
