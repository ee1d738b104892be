//! The command line: `render`, `bench`, `view`, `info`, `bench-compare`,
//! each a file that parses its flags (args.rs), calls the library and
//! prints; `keywords` reads the Python package's keywords as these flags.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::fibers::{budget, synthetic};
use crate::values::parse_gib;
use crate::{Error, Result};

/// Prints a line to standard output; once it is closed (a pipe whose
/// reader ended), the command ends quietly, with its files written.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let text = format!($($arg)*);
        let mut out = std::io::stdout().lock();
        let end = if text.ends_with('\n') { "" } else { "\n" };
        write!(out, "{text}{end}").and_then(|()| out.flush()).map_err(|_| crate::Error::ClosedOutput)?
    }};
}

pub mod args;
mod bench;
mod info;
pub mod keywords;
mod many;
mod render;

use args::{BenchArgs, CompareArgs, ManyArgs, QcArgs, RenderArgs, ViewArgs};

#[derive(Parser)]
#[command(
    name = "fiberpencil",
    version,
    about = "Pencil-style illustrative rendering of DTI fiber tracts with uncertainty levels, on Vulkan"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// The most a fiber file may hold, in GiB, and what compressed data may inflate to at most (default 16).
    #[arg(long, global = true, value_name = "GIB", value_parser = parse_gib)]
    pub max_memory: Option<u64>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Render one frame offscreen to a PNG and print its per-pass GPU times.
    Render(RenderArgs),
    /// A contact sheet of fiber files: a row a file, labelled with its name, a tile a view (render's flags).
    Sheet(ManyArgs),
    /// Cohort QC: per file a sheet, a turntable and its figures, and one index.html that flags outliers (render's flags); a file that fails is a row with its sentence.
    Qc(QcArgs),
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

/// Parses `fiberpencil SUBCOMMAND ARGS`; a bad flag is one sentence.
pub fn parse(subcommand: &str, args: &[String]) -> Result<Cli> {
    let argv = ["fiberpencil".to_string(), subcommand.to_string()].into_iter().chain(args.iter().cloned());
    Cli::try_parse_from(argv).map_err(|e| Error::Usage(one_line(&e, Some(subcommand))))
}

fn view(args: &ViewArgs) -> Result<()> {
    let (scene, style, settings) = args.frame.resolve(&args.input, &args.style)?;
    crate::session::refuse_mono_in_colour(scene.palette, &settings)?;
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
        validation: args.input.gpu_options().validation,
        shaders: args.shaders.clone(),
        volume: args.anatomy.volume.clone(),
        volume_index: args.anatomy.volume_index.unwrap_or(0),
        slices: args.anatomy.slices_with(args.frame.slab).unwrap_or_default(),
        slice_style: args.anatomy.style(),
    })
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
    ExitCode::from(main_from(std::env::args_os()).clamp(0, 255) as u8)
}

/// The command line of `fiberpencil` with `argv` (the program's name
/// first); its exit status.
pub fn main_from<T: Into<std::ffi::OsString> + Clone>(argv: impl IntoIterator<Item = T>) -> i32 {
    let argv: Vec<std::ffi::OsString> = argv.into_iter().map(Into::into).collect();
    let cli = match Cli::try_parse_from(&argv) {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            let commands = ["render", "sheet", "qc", "bench", "view", "info"];
            let sub = argv.iter().skip(1).filter_map(|a| a.to_str()).find(|a| commands.contains(a));
            eprintln!("fiberpencil: {}", one_line(&e, sub));
            return e.exit_code().clamp(1, 255);
        }
    };
    if let Some(bytes) = cli.max_memory {
        budget::set_cap(bytes);
    }
    crate::progress::show_on_terminal();
    if !matches!(cli.command, Command::Bench(_)) {
        // Ctrl-C leaves no temporary behind (bench stops after its frame instead).
        let _ = ctrlc::set_handler(|| {
            crate::output::remove_temporaries();
            std::process::exit(130);
        });
    }
    let result = match &cli.command {
        Command::Render(args) => render::run(args),
        Command::Sheet(args) => many::sheet(args),
        Command::Qc(args) => many::run(args),
        Command::Bench(args) => bench::run(args, None),
        Command::View(args) => view(args),
        Command::BenchCompare(args) => bench::compare(args),
        Command::Info { file, scalar, tsf, model, seed } => {
            info::run(file.as_deref(), scalar.as_deref(), tsf.as_deref(), model.map(|m| (m, *seed)))
        }
    };
    match result {
        Ok(()) | Err(Error::ClosedOutput) => 0,
        Err(e) => {
            eprintln!("fiberpencil: {e}");
            1
        }
    }
}
