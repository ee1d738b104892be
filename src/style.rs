//! A picture's style as its flags give it: which flags belong to the
//! pencil style and which to the thesis's, and the pass settings and scene
//! options they give (`Style::resolve`). The command line parses it
//! (clap), the viewer starts from it and the Python package's keywords
//! are its flags.

use clap::{Args, ValueEnum};

use crate::fibers::levels::Palette;
use crate::scene::SceneOptions;
use crate::settings::{Post, Settings, Style as Scales};
use crate::values::{non_negative, parse_rgb, positive, unit, Rgb};
use crate::{Error, Result};

/// The neighbourhood of passes 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Kernel {
    #[value(name = "7", alias = "7x7")]
    Seven,
    #[value(name = "5", alias = "5x5")]
    Five,
}

impl Kernel {
    pub fn size(self) -> u32 {
        match self {
            Kernel::Seven => 7,
            Kernel::Five => 5,
        }
    }
}

/// Where the passes' scales come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StyleName {
    /// Scales in tube diameters and pixels: strokes, silhouettes and tones for any model and zoom.
    Pencil,
    /// The thesis's literal values (the benchmark's tables).
    Thesis,
}

/// Screen directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Direction {
    /// In NDC (the thesis): skewed at non-square sizes.
    Ndc,
    /// In pixels.
    Pixels,
}

/// How pass 2 sums its neighbours' directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Signs {
    /// As they are (the thesis): d and -d cancel.
    Summed,
    /// Flipped to agree with the centre's first.
    Aligned,
}

/// Stroke length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Strokes {
    /// A fixed number of pixels (the thesis): strokes shrink on the model when zooming in.
    Pixels,
    /// The sweep grows with the zoom.
    Model,
}

/// Where SSAO finds occluders in thesis mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SsaoScope {
    /// The level's own fibers (the thesis).
    Level,
    /// Every level's, from a depth pre-pass.
    Global,
}

/// The flags of a picture's style.
#[derive(Args, Clone, Debug)]
pub struct Style {
    /// pencil: scales in tube diameters and pixels; thesis: the thesis's literal values [default: pencil; bench: thesis].
    #[arg(long, value_enum)]
    pub style: Option<StyleName>,
    /// Turn screen-space ambient occlusion off.
    #[arg(long)]
    pub no_ssao: bool,
    /// Screen directions (default: pixels; ndc with --style thesis).
    #[arg(long, value_enum)]
    pub direction: Option<Direction>,
    /// How pass 2 sums directions (default: aligned; summed with --style thesis).
    #[arg(long, value_enum)]
    pub signs: Option<Signs>,
    /// Passes 2 and 3 as fragment shaders (the thesis) or compute shaders.
    #[arg(long, value_enum, default_value_t = Post::Fragment)]
    pub post: Post,
    /// Stroke length with --style thesis (the pencil style's strokes are --stroke-pixels long).
    #[arg(long, value_enum)]
    pub strokes: Option<Strokes>,
    /// Where SSAO finds occluders in thesis mode.
    #[arg(long, value_enum, default_value_t = SsaoScope::Level)]
    pub ssao: SsaoScope,
    /// Do not draw level I (1-based); repeatable.
    #[arg(long = "disable-level", value_name = "I")]
    pub disable_level: Vec<usize>,
    /// Pencil: depth difference, in tube diameters, within which neighbours are the same surface [default: 3].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub surface_diameters: Option<f32>,
    /// Pencil: depth jump, in tube diameters, that makes a silhouette [default: 30].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub outline_diameters: Option<f32>,
    /// Pencil: the size of a texture dot on screen, in pixels [default: 1.5].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub dot_pixels: Option<f32>,
    /// Pencil: a stroke's length in pixels [default: 13].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub stroke_pixels: Option<f32>,
    /// Pencil: how much of the level's colour tints a tube where no stroke falls, 0 to 1 [default: 0.4].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    pub wash: Option<f32>,
    /// Pencil: how far a stroke lightens towards its ends, 0 (as dark to its end) to 1 (white a step past it) [default: 1].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    pub taper: Option<f32>,
    /// Pencil: the least tube radius on screen, in pixels, 0 for none [default: 2.5; 0 with --radius].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub tube_pixels: Option<f32>,
    /// Thesis: linear-depth difference within which neighbours count as the same surface [default: 0.01].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub depth_threshold: Option<f32>,
    /// Outline radius in pixels (at most the kernel's half size).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub outline_size: i32,
    /// Thesis: linear-depth difference that makes an outline [default: 0.01].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub outline_depth_threshold: Option<f32>,
    /// Thesis: SSAO's depth difference below which a neighbour does not occlude [default: 0.0005].
    #[arg(long, value_parser = non_negative, allow_hyphen_values = true)]
    pub ssao_depth_threshold: Option<f32>,
    /// Thesis: SSAO's depth difference of the strongest occlusion [default: 0.01].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub ssao_min_distance: Option<f32>,
    /// Thesis: SSAO's depth range over which occlusion fades out again [default: 0.05].
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub ssao_max_distance: Option<f32>,
    /// Background colour as R,G,B in 0..1.
    #[arg(long, default_value = "1,1,1", value_parser = parse_rgb, allow_hyphen_values = true)]
    pub background: Rgb,
    /// The share of the random textures' columns that hold dots, 0 to 1 [default: 0.1; 0.35 with --style thesis].
    #[arg(long, value_parser = unit, allow_hyphen_values = true)]
    pub texture_density: Option<f32>,
    /// The levels' default colours and grey ranges (default: distinct; thesis with --style thesis).
    #[arg(long, value_enum)]
    pub palette: Option<Palette>,
    /// Level colours as R,G,B in 0..1, one --color per level, least uncertain first.
    #[arg(long = "color", value_name = "R,G,B", value_parser = parse_rgb, allow_hyphen_values = true)]
    pub colors: Vec<Rgb>,
}

/// The colours of the levels and the levels hidden, as the flags give
/// them, applied to a scene once it is loaded (`Scene::style`).
#[derive(Clone, Debug, Default)]
pub struct LevelStyle {
    pub colors: Vec<[f32; 3]>,
    pub hidden: Vec<usize>,
}

impl Style {
    /// The scene options and pass settings of the style given, else of
    /// `default` (the command's), for a kernel of `kernel`.
    pub fn resolve(
        &self,
        default: StyleName,
        kernel: Kernel,
        radius: Option<f32>,
        mut options: SceneOptions,
    ) -> Result<(SceneOptions, Settings)> {
        let name = self.style.unwrap_or(default);
        let mut settings = self.settings(name, kernel)?;
        if let (Scales::Pencil(p), Some(_), None) = (&mut settings.style, radius, self.tube_pixels) {
            // A radius asked for is the one drawn.
            p.tube_pixels = 0.0;
        }
        if name == StyleName::Pencil {
            let pencil = SceneOptions::pencil();
            (options.radius, options.texture_density, options.palette) =
                (radius.or(pencil.radius), pencil.texture_density, pencil.palette);
        }
        options.texture_density = self.texture_density.unwrap_or(options.texture_density);
        options.palette = self.palette.unwrap_or(options.palette);
        Ok((options, settings))
    }

    /// The pass parameters of style `name` for a kernel of `kernel`.
    pub fn settings(&self, name: StyleName, kernel: Kernel) -> Result<Settings> {
        let mut s = match name {
            StyleName::Pencil => self.pencil()?,
            StyleName::Thesis => self.thesis()?,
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
    pub fn level_style(&self) -> LevelStyle {
        LevelStyle { colors: self.colors.iter().map(|c| c.0).collect(), hidden: self.disable_level.clone() }
    }
}

/// Refuses a flag of the other style: `flag` (given) is a --style `style`
/// setting; `instead` says what this style does.
fn only(given: bool, flag: &str, style: &str, instead: &str) -> Result<()> {
    if given {
        Err(Error::Usage(format!("{flag} is a --style {style} setting; {instead}")))
    } else {
        Ok(())
    }
}

impl Style {
    /// The pencil style's settings with its flags; the thesis's refused.
    fn pencil(&self) -> Result<Settings> {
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
        only(self.strokes.is_some(), "--strokes", "thesis", "the pencil style's strokes are --stroke-pixels long")?;
        let mut s = Settings::pencil();
        let Scales::Pencil(p) = &mut s.style else { unreachable!("Settings::pencil is the pencil style") };
        p.surface_diameters = self.surface_diameters.unwrap_or(p.surface_diameters);
        p.outline_diameters = self.outline_diameters.unwrap_or(p.outline_diameters);
        p.dot_pixels = self.dot_pixels.unwrap_or(p.dot_pixels);
        p.stroke_pixels = self.stroke_pixels.unwrap_or(p.stroke_pixels);
        p.wash = self.wash.unwrap_or(p.wash);
        p.taper = self.taper.unwrap_or(p.taper);
        p.tube_pixels = self.tube_pixels.unwrap_or(p.tube_pixels);
        Ok(s)
    }

    /// The thesis's settings with its flags; the pencil style's refused.
    fn thesis(&self) -> Result<Settings> {
        let thesis_only = "--style thesis takes the thesis's fractions of the depth range";
        only(self.surface_diameters.is_some(), "--surface-diameters", "pencil", thesis_only)?;
        only(self.outline_diameters.is_some(), "--outline-diameters", "pencil", thesis_only)?;
        only(self.dot_pixels.is_some(), "--dot-pixels", "pencil", "the thesis's texture spans the bounding box")?;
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
        Ok(s)
    }
}
