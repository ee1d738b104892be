//! The command line: `render`, `bench`, `view`, `info`.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use fiberpencil::bench::{self, Grid, Ssao, Workload};
use fiberpencil::camera::Camera;
use fiberpencil::fibers::{self, synthetic, uncertainty};
use fiberpencil::frame::{GBuffer, Mode, Post, Renderer, Settings};
use fiberpencil::gpu::{Gpu, GpuOptions};
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::texture;
use fiberpencil::{Error, Result};

#[derive(Parser)]
#[command(
    name = "fiberpencil",
    version,
    about = "Pencil-style illustrative rendering of DTI fiber tracts with uncertainty levels, on Vulkan"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render one frame offscreen to a PNG and print its per-pass GPU times.
    Render(RenderArgs),
    /// Time the thesis's grid (levels x kernel x resolution) with GPU timestamps.
    Bench(BenchArgs),
    /// Open a window with the model, DTITool's mouse controls and the plugin's panel.
    #[command(after_help = fiberpencil::viewer::panel::help())]
    View(ViewArgs),
    /// Print what a fiber file holds and the uncertainty it gives.
    Info {
        /// A fiber file (.vtk, .vtp, .trk, .trk.gz, .tck, .trx or a TRX folder); none: the embedded scene.
        file: Option<PathBuf>,
        #[arg(long)]
        scalar: Option<String>,
        /// MRtrix .tsf per-point scalars for a .tck FILE.
        #[arg(long, value_name = "TSF")]
        tsf: Option<PathBuf>,
    },
}

#[derive(Args)]
struct InputArgs {
    /// A fiber file (.vtk, .vtp, .trk, .trk.gz, .tck, .trx or a TRX folder); none: the embedded scene.
    file: Option<PathBuf>,
    /// Scalar that gives each fiber's uncertainty (per fiber, or per point averaged along the fiber).
    #[arg(long)]
    scalar: Option<String>,
    /// Tube radius in millimetres.
    #[arg(long, default_value_t = 0.35)]
    radius: f32,
    /// Seed of the random textures.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// MRtrix .tsf per-point scalars for a .tck FILE.
    #[arg(long, value_name = "TSF")]
    tsf: Option<PathBuf>,
    /// Turn on the Vulkan validation layer (also FIBERPENCIL_VALIDATION=1).
    #[arg(long)]
    validation: bool,
}

#[derive(Args)]
struct StyleArgs {
    /// Turn screen-space ambient occlusion off.
    #[arg(long)]
    no_ssao: bool,
    /// Screen directions: thesis (NDC, summed as they are) or aligned (in
    /// pixels, neighbours flipped to agree in sign before averaging).
    #[arg(long, default_value = "thesis", value_parser = ["thesis", "aligned"])]
    direction: String,
    /// Passes 2 and 3 as fragment shaders (the thesis) or compute shaders.
    #[arg(long, default_value = "fragment", value_parser = ["fragment", "compute"])]
    post: String,
    /// Stroke length: pixels (the thesis: strokes shrink on the model when
    /// zooming in) or model (the sweep grows with the zoom).
    #[arg(long, default_value = "pixels", value_parser = ["pixels", "model"])]
    strokes: String,
    /// Where SSAO finds occluders in thesis mode: the level's own fibers
    /// (level, the thesis) or every level's, from a depth pre-pass (global).
    #[arg(long, default_value = "level", value_parser = ["level", "global"])]
    ssao: String,
    /// Do not draw level I (1-based); repeatable.
    #[arg(long = "disable-level", value_name = "I")]
    disable_level: Vec<usize>,
    /// Linear-depth difference within which neighbours count as the same surface.
    #[arg(long, default_value_t = 0.01)]
    depth_threshold: f32,
    /// Outline radius in pixels (at most the kernel's half size).
    #[arg(long, default_value_t = 1)]
    outline_size: i32,
    /// Linear-depth difference that makes an outline.
    #[arg(long, default_value_t = 0.01)]
    outline_depth_threshold: f32,
    /// SSAO: depth difference below which a neighbour does not occlude.
    #[arg(long, default_value_t = 0.0005)]
    ssao_depth_threshold: f32,
    /// SSAO: depth difference of the strongest occlusion.
    #[arg(long, default_value_t = 0.01)]
    ssao_min_distance: f32,
    /// SSAO: depth range over which occlusion fades out again.
    #[arg(long, default_value_t = 0.05)]
    ssao_max_distance: f32,
    /// Background colour as R,G,B in 0..1.
    #[arg(long, value_delimiter = ',', default_value = "1,1,1")]
    background: Vec<f32>,
    /// Level colours as R,G,B in 0..1, one --color per level, least uncertain first.
    #[arg(long = "color", value_name = "R,G,B")]
    colors: Vec<String>,
}

/// What `render` and `view` draw: the levels and the passes.
#[derive(Args)]
struct FrameArgs {
    /// Number of uncertainty levels, 1 to 4.
    #[arg(long, default_value_t = 2)]
    levels: usize,
    /// Thresholds between levels, increasing (instead of quantiles; sets the number of levels).
    #[arg(long, value_delimiter = ',')]
    thresholds: Option<Vec<f32>>,
    /// Neighbourhood for mean direction, outline and SSAO: 5 (5x5) or 7 (7x7).
    #[arg(long, default_value_t = 7, value_parser = parse_kernel)]
    kernel: u32,
    /// Format of the two G-buffers: rgba32f or rgba16f.
    #[arg(long, default_value = "rgba32f", value_parser = ["rgba32f", "rgba16f"])]
    gbuffer: String,
    /// thesis: the three passes per level; fused: one of each for all levels.
    #[arg(long, default_value = "thesis", value_parser = parse_mode)]
    mode: Mode,
}

impl FrameArgs {
    /// The number of levels, the scene options and the pass settings.
    fn resolve(&self, input: &InputArgs, style: &StyleArgs) -> Result<(usize, SceneOptions, Settings)> {
        let levels = self.thresholds.as_ref().map_or(self.levels, |t| t.len() + 1);
        let mut settings = style.settings(levels, self.kernel)?;
        settings.mode = self.mode;
        Ok((levels, input.scene_options(self.levels, self.thresholds.clone())?, settings))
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
    /// Degrees about the superior axis; 0 looks from the right.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    azimuth: f32,
    /// Degrees above the axial plane.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    elevation: f32,
    /// 1 fits the model's bounding box in the image; 2 is twice as close.
    #[arg(long, default_value_t = 1.0)]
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
}

#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    style: StyleArgs,
    #[command(flatten)]
    frame: FrameArgs,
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
    #[arg(long, default_value_os_t = fiberpencil::shaders::source_dir())]
    shaders: PathBuf,
}

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    style: StyleArgs,
    /// A generated model instead of a file: thesis-synthetic (4,493 fibers, 1.5 M triangles).
    #[arg(long, conflicts_with = "file", value_parser = [synthetic::NAME])]
    model: Option<String>,
    /// Level counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4")]
    levels: Vec<usize>,
    /// Kernels to time: 5 (5x5), 7 (7x7).
    #[arg(long, value_delimiter = ',', default_value = "7,5", value_parser = parse_kernel)]
    kernels: Vec<u32>,
    /// Modes to time: thesis, fused.
    #[arg(long, value_delimiter = ',', default_value = "thesis", value_parser = parse_mode)]
    modes: Vec<Mode>,
    /// Post passes to time: fragment, compute.
    #[arg(long, value_delimiter = ',', default_value = "fragment", value_parser = ["fragment", "compute"])]
    posts: Vec<String>,
    /// SSAO variants to time: level (the thesis), global, off.
    #[arg(long = "ssao-variants", value_delimiter = ',', default_value = "level", value_parser = ["level", "global", "off"])]
    ssao_variants: Vec<String>,
    /// G-buffer formats to time: rgba32f, rgba16f.
    #[arg(long, value_delimiter = ',', default_value = "rgba32f", value_parser = ["rgba32f", "rgba16f"])]
    gbuffers: Vec<String>,
    /// Resolutions to time, WIDTHxHEIGHT.
    #[arg(long, value_delimiter = ',', default_value = "500x500,1380x900", value_parser = parse_size)]
    sizes: Vec<(u32, u32)>,
    /// Frames timed per cell.
    #[arg(long, default_value_t = Grid::default().frames)]
    frames: usize,
    /// Frames rendered and not timed before each cell.
    #[arg(long, default_value_t = Grid::default().warmup)]
    warmup: usize,
    /// Degrees the camera turns per frame.
    #[arg(long, default_value_t = Grid::default().orbit_degrees)]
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
}

fn parse_kernel(s: &str) -> std::result::Result<u32, String> {
    match s {
        "5" | "5x5" => Ok(5),
        "7" | "7x7" => Ok(7),
        _ => Err(format!("{s:?}: the kernel is 5 (5x5) or 7 (7x7)")),
    }
}

fn parse_gbuffer(s: &str) -> GBuffer {
    if s == "rgba16f" {
        GBuffer::Rgba16f
    } else {
        GBuffer::Rgba32f
    }
}

fn parse_mode(s: &str) -> std::result::Result<Mode, String> {
    match s {
        "thesis" => Ok(Mode::Thesis),
        "fused" => Ok(Mode::Fused),
        _ => Err(format!("{s:?}: the mode is thesis or fused")),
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

fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|source| Error::Io { path: path.to_path_buf(), action: "write", source })
}

fn rgb(values: &[f32], what: &str) -> Result<[f32; 3]> {
    match values {
        [r, g, b] if values.iter().all(|v| (0.0..=1.0).contains(v)) => Ok([*r, *g, *b]),
        _ => Err(Error::Usage(format!("{what} must be three numbers in 0..1 like 1,0.5,0"))),
    }
}

impl InputArgs {
    fn scene_options(&self, levels: usize, thresholds: Option<Vec<f32>>) -> Result<SceneOptions> {
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(Error::Usage("--radius must be a positive number of millimetres".into()));
        }
        Ok(SceneOptions { scalar: self.scalar.clone(), levels, thresholds, radius: self.radius })
    }

    fn gpu(&self) -> Result<std::sync::Arc<Gpu>> {
        let mut options = GpuOptions::from_env();
        options.validation |= self.validation;
        Gpu::new(&options)
    }
}

impl StyleArgs {
    /// Pass parameters for `levels` levels and a kernel of `kernel` x `kernel`.
    fn settings(&self, levels: usize, kernel: u32) -> Result<Settings> {
        let mut s = Settings::new(levels);
        s.kernel_size = (kernel / 2) as i32;
        s.ssao = !self.no_ssao;
        s.ssao_global = self.ssao == "global";
        s.aligned_directions = self.direction == "aligned";
        s.strokes_model = self.strokes == "model";
        s.post = if self.post == "compute" { Post::Compute } else { Post::Fragment };
        s.depth_threshold = self.depth_threshold;
        s.outline_size = self.outline_size;
        if !(0..=s.kernel_size).contains(&self.outline_size) {
            return Err(Error::Usage(format!(
                "--outline-size must be 0 to {} for a {kernel}x{kernel} kernel",
                s.kernel_size
            )));
        }
        s.outline_depth_threshold = self.outline_depth_threshold;
        s.ssao_depth_threshold = self.ssao_depth_threshold;
        s.ssao_min_depth_distance = self.ssao_min_distance;
        s.ssao_max_depth_distance = self.ssao_max_distance;
        if s.ssao_min_depth_distance <= 0.0 || s.ssao_max_depth_distance <= 0.0 {
            return Err(Error::Usage("--ssao-min-distance and --ssao-max-distance must be positive".into()));
        }
        s.background = rgb(&self.background, "--background")?;
        if !self.colors.is_empty() {
            if self.colors.len() < levels {
                return Err(Error::Usage(format!("{} --color given for {levels} levels", self.colors.len())));
            }
            for (i, c) in self.colors.iter().take(levels).enumerate() {
                let values: Vec<f32> = c.split(',').map(|v| v.trim().parse().unwrap_or(f32::NAN)).collect();
                s.colors[i] = rgb(&values, "--color")?;
            }
        }
        for &i in &self.disable_level {
            if !(1..=levels).contains(&i) {
                return Err(Error::Usage(format!("--disable-level {i}: the levels are 1 to {levels}")));
            }
            s.enabled[i - 1] = false;
        }
        Ok(s)
    }
}

fn render(args: &RenderArgs) -> Result<()> {
    check_output(&args.output, args.overwrite)?;
    let (levels, options, settings) = args.frame.resolve(&args.input, &args.style)?;
    let (fibers, name) = fibers::load_named(args.input.file.as_deref(), args.input.tsf.as_deref())?;
    let scene = Scene::new(fibers, &options)?;
    let gpu = args.input.gpu()?;
    let mut renderer = Renderer::with_gbuffer(&gpu, parse_gbuffer(&args.frame.gbuffer))?;
    renderer.set_scene(&scene, &texture::level_textures(levels), args.input.seed)?;
    let (w, h) = args.size;
    renderer.resize(w, h)?;
    let camera = Camera::framing(scene.aabb.0, scene.aabb.1, args.azimuth, args.elevation, args.zoom);
    let report = renderer.render(&camera, &settings)?;
    let pixels = renderer.targets().read_color()?;
    fiberpencil::image::write_png(&args.output, w, h, &pixels)?;

    println!("{name}: {} fibers, {} triangles drawn, {levels} levels", scene.fibers.len(), report.triangles);
    println!("device: {}", gpu.info.name);
    println!("driver: {} {}", gpu.info.driver_name, gpu.info.driver_info);
    match report.gpu_ms {
        Some(total) => {
            for p in &report.passes {
                println!("  {:<24} {:>9.3} ms", p.name, p.ms);
            }
            println!("  {:<24} {:>9.3} ms", "frame (GPU)", total);
        }
        None => println!("  this device takes no timestamps on its graphics queue: wall time only"),
    }
    println!("  {:<24} {:>9.3} ms", "frame (submit to fence)", report.wall_ms);
    println!("wrote {}", args.output.display());
    drop(renderer);
    gpu.check_validation()
}

fn view(args: &ViewArgs) -> Result<()> {
    let (_, scene, settings) = args.frame.resolve(&args.input, &args.style)?;
    fiberpencil::viewer::run(fiberpencil::viewer::Options {
        file: args.input.file.clone(),
        tsf: args.input.tsf.clone(),
        scene,
        seed: args.input.seed,
        settings,
        gbuffer: parse_gbuffer(&args.frame.gbuffer),
        size: args.size,
        vsync: !args.no_vsync,
        script: args.script.clone(),
        validation: args.input.validation || GpuOptions::from_env().validation,
        shaders: args.shaders.clone(),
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
    if let Some(&bad) = args.levels.iter().find(|l| !(1..=fibers::levels::MAX_LEVELS).contains(l)) {
        return Err(Error::Usage(format!("--levels {bad}: a level count is 1 to {}", fibers::levels::MAX_LEVELS)));
    }
    if args.frames == 0 {
        return Err(Error::Usage("--frames must be at least 1".into()));
    }
    // Check the pass parameters once before any work.
    for &levels in &args.levels {
        for &kernel in &args.kernels {
            args.style.settings(levels, kernel)?;
        }
    }
    let workload = match &args.model {
        Some(_) => Workload {
            name: format!("{} (seed {})", synthetic::NAME, args.input.seed),
            fibers: synthetic::thesis_synthetic(args.input.seed),
            bytes: None,
        },
        None => {
            let (fibers, name) = fibers::load_named(args.input.file.as_deref(), args.input.tsf.as_deref())?;
            let bytes = match &args.input.file {
                Some(path) => std::fs::metadata(path).ok().map(|m| m.len()),
                None => Some(fibers::DEFAULT_SCENE.len() as u64),
            };
            Workload { name, fibers, bytes }
        }
    };
    let grid = Grid {
        levels: args.levels.clone(),
        kernels: args.kernels.clone(),
        modes: args.modes.clone(),
        posts: args.posts.iter().map(|p| if p == "compute" { Post::Compute } else { Post::Fragment }).collect(),
        ssao: args
            .ssao_variants
            .iter()
            .map(|s| match s.as_str() {
                "global" => Ssao::Global,
                "off" => Ssao::Off,
                _ => Ssao::Level,
            })
            .collect(),
        sizes: args.sizes.clone(),
        frames: args.frames,
        warmup: args.warmup,
        orbit_degrees: args.orbit,
        floor: args.floor,
        gbuffers: args.gbuffers.iter().map(|g| parse_gbuffer(g)).collect(),
    };
    let options = args.input.scene_options(1, None)?;
    let gpu = args.input.gpu()?;
    let settings = |levels| args.style.settings(levels, 7);
    let report = bench::run(&gpu, workload, &options, args.input.seed, &grid, &settings, &mut progress_bar)?;
    let markdown = bench::markdown(&report);
    print!("{markdown}");
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&report).expect("the report serialises");
        write_file(path, &json)?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.markdown {
        write_file(path, &markdown)?;
        println!("wrote {}", path.display());
    }
    gpu.check_validation()
}

fn info(file: Option<&Path>, scalar: Option<&str>, tsf: Option<&Path>) -> Result<()> {
    let (fibers, name) = fibers::load_named(file, tsf)?;
    let (lo, hi) = fibers.bounds();
    println!("{name}");
    println!("  fibers: {}", fibers.len());
    println!("  points: {}", fibers.points.len());
    println!("  bounding box: ({:.1}, {:.1}, {:.1}) to ({:.1}, {:.1}, {:.1}) mm", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    let range = |v: &[f32]| {
        let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        format!("{lo} to {hi}")
    };
    if fibers.fiber_scalars.is_empty() && fibers.point_scalars.is_empty() {
        println!("  scalars: none");
    }
    for s in &fibers.fiber_scalars {
        println!("  per-fiber scalar {:?}: {}", s.name, range(&s.values));
    }
    for s in &fibers.point_scalars {
        println!("  per-point scalar {:?}: {}", s.name, range(&s.values));
    }
    for (name, members) in &fibers.groups {
        println!("  group {name:?}: {} fibers", members.len());
    }
    for note in &fibers.notes {
        println!("  {note}");
    }
    let (values, source) = uncertainty::uncertainty(&fibers, scalar)?;
    println!("  uncertainty: {source}");
    print!("{}", uncertainty::histogram(&values, 12));
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Render(args) => render(args),
        Command::Bench(args) => run_bench(args),
        Command::View(args) => view(args),
        Command::Info { file, scalar, tsf } => info(file.as_deref(), scalar.as_deref(), tsf.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fiberpencil: {e}");
            ExitCode::FAILURE
        }
    }
}
