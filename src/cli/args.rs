//! The flags the commands share, and each command's.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::bench::{self, Frames, Grid, Ssao};
use crate::fibers::{cut, synthetic};
use crate::gpu::GpuOptions;
use crate::scene::{Scene, SceneOptions};
use crate::session::{named_view, Framing, Look, Source, View};
use crate::settings::{GBuffer, Mode, Post, Settings};
use crate::slices::{parse_window, Anatomy, Colormap, SliceList, SliceStyle};
use crate::style::{Kernel, LevelStyle, Style, StyleName};
use crate::values::{finite, non_negative, parse_levels, parse_size, positive, unit, zoom};
use crate::{Error, Result};

#[derive(Args)]
pub struct InputArgs {
    /// A fiber file (.vtk, .vtp, .trk, .trk.gz, .tck, .trx or a TRX folder); none: the embedded scene.
    pub file: Option<PathBuf>,
    /// Scalar that gives each fiber's uncertainty (per fiber, or per point averaged along the fiber).
    #[arg(long)]
    pub scalar: Option<String>,
    /// Tube radius in millimetres.
    /// [default: render and view: an eighth of the fibers' mean spacing, at least 0.35 (0.35 with --style thesis); bench, whose style is thesis unless --style pencil: 0.35]
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub radius: Option<f32>,
    /// Seed of the random textures.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// MRtrix .tsf per-point scalars for a .tck FILE.
    #[arg(long, value_name = "TSF")]
    pub tsf: Option<PathBuf>,
    /// A generated model instead of a file: thesis-synthetic (the thesis's size, 4,493 fibers, 1.5 M triangles), or synthetic:N[xP] (N whole-brain-shaped fibers of P points, 50 by default), from --seed.
    #[arg(long, conflicts_with = "file")]
    pub model: Option<synthetic::Model>,
    /// Turn on the Vulkan validation layer (also FIBERPENCIL_VALIDATION=1).
    #[arg(long)]
    pub validation: bool,
    /// Keep only the streamlines that pass through this region: a NIfTI mask's nonzero voxels (placed by its affine) or sphere:X,Y,Z,R (world RAS+ mm); repeatable, each must be passed.
    #[arg(long, value_name = "FILE|sphere:X,Y,Z,R", value_parser = crate::fibers::selection::parse_region)]
    pub include: Vec<crate::fibers::selection::Region>,
    /// Drop the streamlines that pass through this region (as --include's); repeatable.
    #[arg(long, value_name = "FILE|sphere:X,Y,Z,R", value_parser = crate::fibers::selection::parse_region)]
    pub exclude: Vec<crate::fibers::selection::Region>,
    /// The streamlines the levels and their thresholds are computed on: those --include and --exclude keep, or all of the file's (then applied to the kept ones).
    #[arg(long, value_enum, default_value = "kept")]
    pub levels_from: crate::fibers::selection::LevelsFrom,
}

/// What `render` and `view` draw: the levels and the passes.
#[derive(Args)]
pub struct FrameArgs {
    /// Number of uncertainty levels, 1 to 4, at the quantiles (default: one per TRX group, else 2).
    #[arg(long, value_parser = parse_levels)]
    pub levels: Option<usize>,
    /// Thresholds between levels, increasing (instead of quantiles; sets the number of levels).
    #[arg(long, value_delimiter = ',', conflicts_with = "levels", allow_negative_numbers = true, value_parser = finite)]
    pub thresholds: Option<Vec<f32>>,
    /// Neighbourhood for mean direction, outline and SSAO.
    #[arg(long, value_enum, default_value_t = Kernel::Seven)]
    pub kernel: Kernel,
    /// Format of the two G-buffers.
    #[arg(long, value_enum, default_value_t = GBuffer::Rgba32f)]
    pub gbuffer: GBuffer,
    /// thesis: the three passes per level; fused: one of each for all levels [default: fused; thesis with --style thesis].
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// What colours the fibers: their uncertainty level, or their direction under each pixel (red left-right, green anterior-posterior, blue superior-inferior, the orientation marker drawn in those colours as the legend; the levels then told apart by their grey ranges and hatching density, outlines graphite).
    #[arg(long, value_enum, default_value = "level")]
    pub color_by: crate::settings::ColorBy,
    /// How each fiber is drawn: sided, the thesis's 4-sided tubes; round, round tubes from one quad a segment, each pixel on the segment's cylinder (fewer triangles).
    #[arg(long, value_enum, default_value = "sided")]
    pub tubes: crate::settings::Tubes,
    /// Draw every tube: no occlusion culling (which draws the geometry pass in depth slabs, nearest first, and leaves out of each the tubes hidden behind the slabs before; the picture is the same).
    #[arg(long)]
    pub no_culling: bool,
    /// Draw only the parts of the fibers within THICKNESS/2 mm of a plane (e.g. axial:-30:6), cut where they leave the slab, the cut ends capped; with --volume and no --slices, the slab's centre slice is drawn.
    #[arg(long, value_name = "PLANE:MM:THICKNESS", value_parser = cut::parse_slab, allow_hyphen_values = true)]
    pub slab: Option<cut::Slab>,
    /// Keep the fibers on one side of a plane, cut where they cross it: + above (right, anterior, superior), - below; e.g. sagittal:0:- keeps the left hemisphere; repeatable, up to 3.
    #[arg(long, value_name = "PLANE:MM:+|-", value_parser = cut::parse_clip, allow_hyphen_values = true)]
    pub clip: Vec<cut::Clip>,
}

impl FrameArgs {
    /// The scene options, the levels' style and the pass settings.
    pub fn resolve(&self, input: &InputArgs, style: &Style) -> Result<(SceneOptions, LevelStyle, Settings)> {
        let mut options = input.scene_options(self.levels, self.thresholds.clone());
        options.cut = cut::Cut::new(self.slab, self.clip.clone()).map_err(Error::Usage)?;
        let (options, mut settings) = style.resolve(StyleName::Pencil, self.kernel, input.radius, options)?;
        settings.mode = self.mode.unwrap_or(settings.mode);
        settings.color_by = self.color_by;
        settings.tubes = self.tubes;
        settings.occlusion_culling = !self.no_culling;
        Ok((options, style.level_style(), settings))
    }
}

/// Anatomy behind the fibers (src/slices.rs).
#[derive(Args)]
pub struct SliceArgs {
    /// A NIfTI volume (.nii, .nii.gz) whose slices are drawn with the fibers, where its affine puts them.
    #[arg(long, value_name = "FILE")]
    pub volume: Option<PathBuf>,
    /// The slices, comma-separated: any of axial:Z, coronal:Y and sagittal:X, in world millimetres [default: all three through the volume's centre].
    #[arg(long, value_name = "PLANE:MM,...", allow_hyphen_values = true)]
    pub slices: Option<SliceList>,
    /// The values drawn at the colour map's ends [default: the 2nd and 98th percentiles of the voxels that hold data].
    #[arg(long, value_name = "LOW:HIGH", value_parser = parse_window, allow_hyphen_values = true)]
    pub slice_window: Option<(f32, f32)>,
    /// The slices' colour map.
    #[arg(long, value_enum, default_value = "grey")]
    pub slice_colormap: Colormap,
    /// 1: the slices hide the fibers behind them; less: the fibers behind show through, the slices' colours mixed over them (and over the background) by this.
    #[arg(long, default_value_t = 1.0, value_parser = unit)]
    pub slice_opacity: f32,
    /// Which 3-D volume of a 4-D (to 7-D) --volume the slices show, from 0 (the dimensions past the third counted as one, the fourth fastest); only that volume's voxels are kept [default: 0, with a note].
    #[arg(long, value_name = "N")]
    pub volume_index: Option<usize>,
}

impl SliceArgs {
    pub fn style(&self) -> SliceStyle {
        SliceStyle { window: self.slice_window, colormap: self.slice_colormap, opacity: self.slice_opacity }
    }

    /// The slices --slices asks for; without it, a `slab`'s centre slice,
    /// else none (all three through the volume's centre).
    pub fn slices_with(&self, slab: Option<cut::Slab>) -> Option<Vec<crate::slices::SliceAt>> {
        let centre = slab.map(|s| vec![crate::slices::SliceAt { axis: s.axis, mm: s.mm }]);
        self.slices.as_ref().map(|l| l.0.clone()).or(centre)
    }

    /// The volume of --volume (its --volume-index), if any; a slice flag
    /// without one is refused. A volume of several 3-D volumes without
    /// --volume-index gets a note on standard error, saying which it shows.
    pub fn anatomy(&self) -> Result<Option<Anatomy>> {
        let Some(path) = &self.volume else {
            let without = |what: &str| Err(Error::Usage(format!("{what}: give it with --volume FILE")));
            return match self.volume_index {
                _ if self.slices.is_some() || self.slice_window.is_some() => {
                    without("--slices and --slice-window draw a volume")
                }
                Some(_) => without("--volume-index picks a volume of --volume"),
                None => Ok(None),
            };
        };
        let index = self.volume_index.unwrap_or(0);
        let count = crate::volume::shape(path).map(|dims| crate::volume::volume_count(&dims));
        if let Some(count) = count.filter(|&n| index >= n) {
            let held = crate::volume::volumes(count);
            return Err(Error::Usage(format!("--volume-index {index}: {} holds {held}", path.display())));
        }
        let anatomy = Anatomy::load_index(path, index)?;
        if let Some(note) = anatomy.note().filter(|_| self.volume_index.is_none()) {
            eprintln!("fiberpencil: note: {note}; --volume-index N picks another");
        }
        Ok(Some(anatomy))
    }
}

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub style: Style,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub anatomy: SliceArgs,
    /// A view by its radiological name (RAS+), instead of --azimuth and --elevation.
    #[arg(long, value_enum, conflicts_with_all = ["azimuth", "elevation"])]
    pub view: Option<ViewName>,
    /// Degrees about the superior axis; 0 looks from the right.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = finite)]
    pub azimuth: f32,
    /// Degrees above the axial plane.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = finite)]
    pub elevation: f32,
    /// Degrees about the viewing axis, counter-clockwise on screen.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = finite)]
    pub roll: f32,
    /// A world direction X,Y,Z (RAS+) to point up on screen, by rolling the view (before --roll): 0,0,1 keeps superior up.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction, allow_hyphen_values = true)]
    pub up: Option<glam::Vec3>,
    /// perspective, or parallel (orthographic: sizes do not shrink with depth).
    #[arg(long, value_enum, default_value = "perspective")]
    pub projection: Projection,
    /// 1 fits the model's bounding box in the image; 2 is twice as close.
    #[arg(long, default_value_t = 1.0, value_parser = zoom, allow_hyphen_values = true)]
    pub zoom: f32,
    /// What zoom 1 frames: model (its bounding box), volume (--volume's bounds), mni (the MNI152 2009 template's, for every subject alike) or box:X0,Y0,Z0,X1,Y1,Z1 in millimetres.
    #[arg(long = "frame", value_name = "FRAMING", default_value = "model", value_parser = parse_framing, allow_hyphen_values = true)]
    pub framing: Framing,
    /// Image size as WIDTHxHEIGHT (a sheet's: each tile's) [default: 1380x900; qc: 320x240].
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Output: a PNG; with --turntable an animated .png, a .gif, or .mp4/.webm/.mkv/.mov (through ffmpeg).
    #[arg(short, long, default_value = "fiberpencil.png")]
    pub output: PathBuf,
    /// A contact sheet of these views, comma-separated (left,superior,anterior): one picture, a labelled tile a view [default for sheet and qc: left,superior,anterior].
    #[arg(long, value_delimiter = ',', value_name = "VIEW,...", conflicts_with_all = ["view", "azimuth", "elevation"])]
    pub views: Option<Vec<ViewName>>,
    /// A turntable: N frames turning by DEGREES in all (360 by default) about the view's vertical axis, written as -o's extension says or into --frames-dir [qc: 36].
    #[arg(long, value_name = "N[:DEGREES]", value_parser = parse_turntable)]
    pub turntable: Option<(u32, f32)>,
    /// Write the turntable's frames as numbered PNGs (frame_0001.png, ...) into this folder, instead of -o.
    #[arg(long, value_name = "DIR", requires = "turntable")]
    pub frames_dir: Option<PathBuf>,
    /// The turntable's frames a second.
    #[arg(long, default_value_t = 12.0, value_parser = positive)]
    pub fps: f32,
    /// Draw the orientation marker (the R, A and S axes) in the picture's bottom-left corner.
    #[arg(long)]
    pub marker: bool,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub overwrite: bool,
    /// Print the frame's plan (each pass, what it reads and writes, its timestamp) and exit without rendering.
    #[arg(long)]
    pub print_plan: bool,
    /// Write the picture even where it would be blank (every level hidden, no fiber in view).
    #[arg(long)]
    pub allow_empty: bool,
    /// Count each pass's work (pipeline statistics) and print it beside its time.
    #[arg(long)]
    pub counters: bool,
    /// Capture the frame in RenderDoc, when fiberpencil runs under it (docs/PROFILING.md).
    #[arg(long)]
    pub capture: bool,
    /// Level of detail: drop the points whose dropping moves a fiber by less than this many pixels (off by default).
    #[arg(long, value_name = "PIXELS", value_parser = positive)]
    pub lod: Option<f32>,
    /// Measure the picture (strokes along the fibers, outline share, isolated dark pixels, level colour distances, stroke sizes) into this JSON file.
    #[arg(long, value_name = "FILE.json")]
    pub stats: Option<PathBuf>,
}

impl RenderArgs {
    /// The view the flags ask for.
    pub fn view(&self) -> View {
        let (azimuth, elevation) = match self.view {
            Some(v) => named_view(v.name()).expect("every ViewName is named"),
            None => (self.azimuth, self.elevation),
        };
        View {
            azimuth,
            elevation,
            frame: self.framing,
            roll: self.roll,
            up: self.up,
            parallel: self.projection == Projection::Parallel,
            zoom: self.zoom,
            size: self.size.unwrap_or((1380, 900)),
            ..View::default()
        }
    }

    /// The look of `settings` with the flags' G-buffers and slices.
    pub fn look(&self, settings: Settings) -> Look {
        Look {
            settings,
            gbuffer: self.frame.gbuffer,
            slices: self.anatomy.slices_with(self.frame.slab),
            slice_style: self.anatomy.style(),
            marker: self.marker,
        }
    }
}

/// `render`'s flags, with further files: `sheet` and `qc`.
#[derive(Args)]
pub struct ManyArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Further fiber files: a row (sheet) or a subject (qc) each, after FILE.
    #[arg(value_name = "FILES")]
    pub more: Vec<PathBuf>,
}

#[derive(Args)]
pub struct QcArgs {
    #[command(flatten)]
    pub many: ManyArgs,
    /// The cohort's folder: each subject's sheet, turntable and figures (JSON), and index.html. Outputs newer than their subject's file are kept, not redrawn.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// No turntable per subject.
    #[arg(long, conflicts_with = "turntable")]
    pub no_turntable: bool,
}

#[derive(Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub style: Style,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub anatomy: SliceArgs,
    /// Window size as WIDTHxHEIGHT (the panel takes 320 of the width).
    #[arg(long, default_value = "1380x900", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Present as fast as possible instead of at the display's rate (for measuring).
    #[arg(long)]
    pub no_vsync: bool,
    /// Run a scripted session (input events, panel actions, waits, screenshots, reports); see src/viewer/script.rs.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Where "reload shaders" compiles from.
    #[arg(long, default_value_os_t = crate::shaders::source_dir())]
    pub shaders: PathBuf,
}

#[derive(Args)]
pub struct CompareArgs {
    /// The report to compare against, or several runs of it comma-separated (bench --repeat writes them), whose drift then widens the interval.
    #[arg(value_delimiter = ',', required = true, num_args = 1)]
    pub a: Vec<PathBuf>,
    /// The report compared, or several runs of it comma-separated.
    #[arg(value_delimiter = ',', required = true, num_args = 1)]
    pub b: Vec<PathBuf>,
    /// A difference is real when the interval lies beyond 1 by this many percent: the interval covers the
    /// noise within each run, the margin the shift between runs of the same build (a few percent on a shared machine).
    #[arg(long, default_value_t = 5.0, value_parser = non_negative)]
    pub margin: f32,
    /// Exit with 1 when a cell or pass of B is really slower by more than this many percent.
    #[arg(long, value_parser = non_negative)]
    pub fail_above: Option<f32>,
}

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub style: Style,
    /// Level counts to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4", value_parser = parse_levels)]
    pub levels: Vec<usize>,
    /// Kernels to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "7,5")]
    pub kernels: Vec<Kernel>,
    /// Modes to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "thesis")]
    pub modes: Vec<Mode>,
    /// Post passes to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "fragment")]
    pub posts: Vec<Post>,
    /// SSAO variants to time: level (the thesis), global, off.
    #[arg(long = "ssao-variants", value_enum, value_delimiter = ',', default_value = "level")]
    pub ssao_variants: Vec<Ssao>,
    /// G-buffer formats to time.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "rgba32f")]
    pub gbuffers: Vec<GBuffer>,
    /// Tubes to time: sided (the thesis's 4-sided tubes), round (a quad a segment).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "sided")]
    pub tubes: Vec<crate::settings::Tubes>,
    /// Occlusion culling of the geometry pass to time: on (in depth slabs, the tubes hidden behind those before left out; the picture is the same), off (every tube drawn, as the thesis).
    #[arg(long, value_enum, value_delimiter = ',', default_value = "on")]
    pub culling: Vec<crate::bench::Culling>,
    /// Resolutions to time, WIDTHxHEIGHT.
    #[arg(long, value_delimiter = ',', default_value = "500x500,1380x900", value_parser = parse_size)]
    pub sizes: Vec<(u32, u32)>,
    /// Frames timed per cell, 1 to 1,000,000, or auto (until the median's 95 % interval is within ±2 % of it).
    #[arg(long, default_value = "5", value_parser = parse_frames)]
    pub frames: Frames,
    /// Frames rendered and not timed before each cell, up to 1,000,000.
    #[arg(long, default_value_t = Grid::default().warmup, value_parser = parse_warmup)]
    pub warmup: usize,
    /// Run the whole grid this many times, one after the other, each run its own report (--json NAME.json: NAME-1.json, NAME-2.json, ...), for bench-compare to see the drift between runs.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub repeat: u32,
    /// Go on warming up each cell until this many seconds have passed too (a GPU's clocks take about a second to rise), up to 600.
    #[arg(long, default_value_t = 0.0, value_parser = parse_warmup_seconds)]
    pub warmup_seconds: f64,
    /// A full barrier before each timestamp, so that each pass's time is its own work alone on every device (a GPU may otherwise overlap a pass with the one before); the frame is then slower than a viewer's.
    #[arg(long)]
    pub isolate_passes: bool,
    /// Submit each frame without waiting for the one before, both frame slots busy, as the viewer runs them (without it each frame is waited for, and a GPU idles between frames).
    #[arg(long, conflicts_with = "floor")]
    pub pipelined: bool,
    /// Degrees the camera turns per frame.
    #[arg(long, default_value_t = Grid::default().orbit_degrees, allow_hyphen_values = true, value_parser = finite)]
    pub orbit: f32,
    /// Also time the tubes alone with a trivial shader (the floor) in every cell.
    #[arg(long)]
    pub floor: bool,
    /// Write every figure as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the tables as markdown here (they are printed either way).
    #[arg(long)]
    pub markdown: Option<PathBuf>,
    /// Replace the JSON and markdown files if they exist.
    #[arg(long)]
    pub overwrite: bool,
    /// Count each pass's work (pipeline statistics) and its overdraw, into the reports.
    #[arg(long)]
    pub counters: bool,
    /// Refuse to run where the figures would not be benchmarks: a debug build, the validation layer on, a CPU device (lavapipe) unless --allow-cpu, timed frames warmed for less than --warmup-seconds 1 (runs with --counters, whose times are not the figures, excepted).
    #[arg(long)]
    pub check: bool,
    /// With --check, time a CPU device (lavapipe) too.
    #[arg(long, requires = "check")]
    pub allow_cpu: bool,
}

/// How the view projects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Projection {
    Perspective,
    Parallel,
}

/// A direction X,Y,Z: three finite numbers, not all 0.
pub fn parse_direction(s: &str) -> std::result::Result<glam::Vec3, String> {
    let bad = || format!("{s:?} is not a direction X,Y,Z (three numbers, not all 0)");
    let values: Vec<f32> = s
        .split(',')
        .map(|v| v.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(bad))
        .collect::<std::result::Result<_, _>>()?;
    let [x, y, z] = values[..] else { return Err(bad()) };
    let v = glam::Vec3::new(x, y, z);
    if v.length() > 0.0 {
        Ok(v)
    } else {
        Err(bad())
    }
}

/// The six views by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewName {
    Left,
    Right,
    Superior,
    Inferior,
    Anterior,
    Posterior,
}

impl ViewName {
    pub fn name(self) -> &'static str {
        match self {
            ViewName::Left => "left",
            ViewName::Right => "right",
            ViewName::Superior => "superior",
            ViewName::Inferior => "inferior",
            ViewName::Anterior => "anterior",
            ViewName::Posterior => "posterior",
        }
    }
}

/// `model`, `volume`, `mni` or `box:X0,Y0,Z0,X1,Y1,Z1`.
pub fn parse_framing(s: &str) -> std::result::Result<Framing, String> {
    let bad = || format!("{s:?} is not model, volume, mni or box:X0,Y0,Z0,X1,Y1,Z1 (millimetres, X0 < X1 ...)");
    match s {
        "model" => Ok(Framing::Model),
        "volume" => Ok(Framing::Volume),
        "mni" => Ok(Framing::MNI),
        _ => {
            let values: Vec<f32> = s
                .strip_prefix("box:")
                .ok_or_else(bad)?
                .split(',')
                .map(|v| v.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(bad))
                .collect::<std::result::Result<_, _>>()?;
            let [x0, y0, z0, x1, y1, z1] = values[..] else { return Err(bad()) };
            let (lo, hi) = (glam::Vec3::new(x0, y0, z0), glam::Vec3::new(x1, y1, z1));
            if lo.cmplt(hi).all() {
                Ok(Framing::Box(lo, hi))
            } else {
                Err(bad())
            }
        }
    }
}

/// A turntable: N frames (1 to 100,000) and DEGREES (finite, not 0; 360 by default).
pub fn parse_turntable(s: &str) -> std::result::Result<(u32, f32), String> {
    let bad = || format!("{s:?} is not N[:DEGREES]: a frame count from 1 to 100000, and degrees other than 0");
    let (n, degrees) = s.split_once(':').unwrap_or((s, "360"));
    let n = n.trim().parse::<u32>().ok().filter(|n| (1..=100_000).contains(n)).ok_or_else(bad)?;
    let degrees = degrees.trim().parse::<f32>().ok().filter(|d| d.is_finite() && *d != 0.0).ok_or_else(bad)?;
    Ok((n, degrees))
}

/// A frame count, 1 to 1,000,000, or auto.
pub fn parse_frames(s: &str) -> std::result::Result<Frames, String> {
    match s.parse::<usize>() {
        _ if s == "auto" => Ok(Frames::Auto),
        Ok(n) if (1..=bench::MAX_FRAMES).contains(&n) => Ok(Frames::Count(n)),
        _ => Err("a frame count is a whole number from 1 to 1000000, or auto".into()),
    }
}

/// A warm-up in seconds, 0 to 600.
pub fn parse_warmup_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if (0.0..=600.0).contains(&v) => Ok(v),
        _ => Err("a warm-up is a number of seconds from 0 to 600".into()),
    }
}

/// A warm-up frame count, 0 to 1,000,000.
pub fn parse_warmup(s: &str) -> std::result::Result<usize, String> {
    if s == "0" {
        return Ok(0);
    }
    match parse_frames(s) {
        Ok(Frames::Count(n)) => Ok(n),
        _ => Err("a warm-up is a whole number of frames from 0 to 1000000".into()),
    }
}

impl InputArgs {
    pub fn scene_options(&self, levels: Option<usize>, thresholds: Option<Vec<f32>>) -> SceneOptions {
        SceneOptions {
            scalar: self.scalar.clone(),
            levels,
            thresholds,
            radius: Some(self.radius.unwrap_or(0.35)),
            selection: crate::fibers::selection::Selection {
                include: self.include.clone(),
                exclude: self.exclude.clone(),
                levels_from: self.levels_from,
            },
            ..Default::default()
        }
    }

    /// The device options of the environment and --validation.
    pub fn gpu_options(&self) -> GpuOptions {
        let mut options = GpuOptions::from_env();
        options.validation |= self.validation;
        options
    }

    /// The files the run reads.
    pub fn files(&self) -> Vec<&Path> {
        let masks = self.include.iter().chain(&self.exclude).filter_map(|r| match r {
            crate::fibers::selection::Region::Mask(path) => Some(path),
            crate::fibers::selection::Region::Sphere { .. } => None,
        });
        self.file.iter().chain(&self.tsf).chain(masks).map(PathBuf::as_path).collect()
    }

    /// Where the fibers come from: FILE, --model or the embedded scene.
    pub fn source(&self) -> Result<Source> {
        if self.file.is_none() && self.tsf.is_some() {
            return Err(Error::Usage("--tsf gives the per-point scalars of a .tck FILE: give the FILE too".into()));
        }
        Ok(match (&self.file, self.model) {
            (Some(path), _) => Source::File { path: path.clone(), tsf: self.tsf.clone() },
            (None, Some(model)) => Source::Model { model, seed: self.seed },
            (None, None) => Source::Embedded,
        })
    }

    /// The scene of `source` with `options`, its levels styled by `style`
    /// and its textures from --seed.
    pub fn scene(&self, source: Source, options: &SceneOptions, style: &LevelStyle) -> Result<Scene> {
        let mut scene = Scene::load(source, options)?;
        scene.style(&style.colors, &style.hidden)?;
        scene.seed = self.seed;
        Ok(scene)
    }
}
