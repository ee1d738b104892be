//! `fiberpencil bench` and `bench-compare`.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::bench::{self, Workload};
use crate::fibers;
use crate::gpu::Gpu;
use crate::scene::{Scene, SceneOptions};
use crate::style::{Kernel, StyleName};
use crate::{Error, Result};

use super::args::{BenchArgs, CompareArgs};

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

/// Refuses, before any work, outputs that exist and flags that do not fit
/// together.
fn preflight(args: &BenchArgs) -> Result<()> {
    let runs = |path: &Option<PathBuf>| -> Vec<PathBuf> {
        path.iter().flat_map(|p| (1..=args.repeat).map(|r| run_path(p, r, args.repeat))).collect()
    };
    let (json, markdown) = (runs(&args.json), runs(&args.markdown));
    let mut outputs: Vec<(&Path, &str)> = json.iter().map(|p| (p.as_path(), "--json")).collect();
    outputs.extend(markdown.iter().map(|p| (p.as_path(), "--markdown")));
    crate::output::check(&outputs, &args.input.files(), args.overwrite)?;

    for &kernel in &args.kernels {
        args.style.resolve(StyleName::Thesis, kernel, args.input.radius, SceneOptions::default())?;
    }
    let style = args.style.level_style();
    if let Some(&n) = args.levels.iter().find(|&&n| !style.colors.is_empty() && style.colors.len() != n) {
        return Err(Error::Usage(format!("{} --color given for {n} levels: give one per level", style.colors.len())));
    }
    Ok(())
}

/// `--check`: refuses, naming every reason, a run whose figures would not
/// be benchmarks: a debug build, the validation layer, a CPU device
/// (unless `allow_cpu`; often a GPU whose driver is not visible, as in a
/// container without its graphics capability), and timed frames warmed for
/// less than a second (a GPU's clocks take about that long to rise).
fn check(device: &crate::gpu::DeviceInfo, validation: bool, allow_cpu: bool, args: &BenchArgs) -> Result<()> {
    let mut reasons = Vec::new();
    if cfg!(debug_assertions) {
        reasons.push("this is a debug build, whose figures are not benchmarks (build with --release)".to_string());
    }
    if validation {
        reasons.push("the validation layer is on, and its figures are not benchmarks".to_string());
    }
    if device.cpu && !allow_cpu {
        reasons.push(format!(
            "{} is a CPU device, not a GPU (if a GPU is there, its Vulkan driver is not visible: in a container, give it the graphics capability); pass --allow-cpu to time it anyway",
            device.name
        ));
    }
    if args.warmup_seconds < 1.0 && !args.counters {
        reasons.push(format!(
            "--warmup-seconds {} is too short for a GPU's clocks to rise: pass --warmup-seconds 1 or more",
            args.warmup_seconds
        ));
    }
    match reasons.is_empty() {
        true => Ok(()),
        false => Err(Error::Usage(format!("bench --check: {}", reasons.join("; ")))),
    }
}

/// The fibers timed: `given` (the Python package's), else the flags'.
fn workload(args: &BenchArgs, given: Option<(fibers::Fibers, String)>) -> Result<Workload> {
    let started = std::time::Instant::now();
    let (fibers, name) = match given {
        Some(given) if args.input.file.is_some() || args.input.model.is_some() => {
            return Err(Error::Usage(format!("give the fibers ({}) or a file (or --model), not both", given.1)))
        }
        Some(given) => given,
        None => {
            let (file, model) = (args.input.file.as_deref(), args.input.model.map(|m| (m, args.input.seed)));
            fibers::load_named(file, args.input.tsf.as_deref(), model)?
        }
    };
    for w in &fibers.warnings {
        eprintln!("fiberpencil: warning: {w}");
    }
    let load_s = started.elapsed().as_secs_f64();
    let bytes = match (&args.input.file, args.input.model) {
        (Some(path), _) => std::fs::metadata(path).ok().map(|m| m.len()),
        (None, Some(_)) => None,
        (None, None) => Some(fibers::DEFAULT_SCENE.len() as u64),
    };
    Ok(Workload { name, fibers, bytes, load_s })
}

/// `bench`; `given` fibers stand for FILE. Ctrl-C stops after the frame
/// being drawn; what is finished is written.
pub fn run(args: &BenchArgs, given: Option<(fibers::Fibers, String)>) -> Result<()> {
    static STOP: AtomicBool = AtomicBool::new(false);
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed));
    let report = report(args, given, &STOP)?;
    say!("{}", bench::report::markdown(&report));
    for path in args.json.iter().chain(&args.markdown) {
        say!("wrote {}", path.display());
    }
    if report.interrupted {
        let files = ReportFiles { json: args.json.clone(), markdown: args.markdown.clone(), overwrite: true };
        return Err(Error::Usage(format!(
            "interrupted: {} of {} cells measured{}",
            report.cells.len(),
            grid(args).cells(),
            if args.json.is_some() || args.markdown.is_some() {
                format!(", written to {}", files.names())
            } else {
                String::new()
            }
        )));
    }
    Ok(())
}

fn grid(args: &BenchArgs) -> bench::Grid {
    bench::Grid {
        levels: args.levels.clone(),
        kernels: args.kernels.iter().map(|k| k.size()).collect(),
        modes: args.modes.clone(),
        posts: args.posts.clone(),
        ssao: args.ssao_variants.clone(),
        sizes: args.sizes.clone(),
        frames: args.frames,
        warmup: args.warmup,
        warmup_seconds: args.warmup_seconds,
        isolate_passes: args.isolate_passes,
        pipelined: args.pipelined,
        orbit_degrees: args.orbit,
        floor: args.floor,
        gbuffers: args.gbuffers.clone(),
        tubes: args.tubes.clone(),
        culling: args.culling.clone(),
    }
}

/// `bench`'s report, written to --json and --markdown after every cell,
/// until `stop` is set; nothing is printed.
pub fn report(args: &BenchArgs, given: Option<(fibers::Fibers, String)>, stop: &AtomicBool) -> Result<bench::Report> {
    preflight(args)?;
    let validation = args.input.gpu_options().validation;
    let gpu = Gpu::new(&args.input.gpu_options())?;
    if args.check {
        check(&gpu.info, validation, args.allow_cpu, args)?;
    }
    let style = args.style.level_style();
    let workload = workload(args, given)?;
    let grid = grid(args);
    let options = args.input.scene_options(None, None);
    let (options, settings) = args.style.resolve(StyleName::Thesis, Kernel::Seven, args.input.radius, options)?;
    let restyle = |scene: &mut Scene| scene.style(&style.colors, &style.hidden);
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
    // --repeat: the grid again and again, each run its own report (NAME-1.json, ...).
    let mut workload = Some(workload);
    let mut last = None;
    for run in 1..=args.repeat {
        let this = match run == args.repeat {
            true => workload.take().expect("taken by the last run only"),
            false => workload.clone().expect("kept for the later runs"),
        };
        let numbered = |path: &Option<PathBuf>| path.as_ref().map(|p| run_path(p, run, args.repeat));
        let mut files =
            ReportFiles { json: numbered(&args.json), markdown: numbered(&args.markdown), overwrite: args.overwrite };
        let hooks = bench::Hooks {
            style: &restyle,
            progress: &mut progress_bar,
            finished_cell: &mut |report| files.write(report),
            stop,
        };
        let report = bench::run(&gpu, this, &grid, &options, hooks);
        let report = report.map_err(|e| match (&files.json, &files.markdown) {
            (None, None) => e,
            _ => Error::Usage(format!("{e}; the cells finished before are in {}", files.names())),
        })?;
        // The files hold every finished cell already; write them once more for the last word.
        files.write(&report)?;
        last = Some(report);
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
    }
    gpu.check_validation()?;
    Ok(last.expect("--repeat is 1 at least"))
}

/// Run `run`'s file of `runs` for `path`: itself for one run, else
/// NAME-RUN.EXT.
fn run_path(path: &Path, run: u32, runs: u32) -> PathBuf {
    if runs == 1 {
        return path.to_path_buf();
    }
    let stem = path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let name = match path.extension() {
        Some(ext) => format!("{stem}-{run}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{run}"),
    };
    path.with_file_name(name)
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

pub fn compare(args: &CompareArgs) -> Result<()> {
    let read = |path: &Path| -> Result<serde_json::Value> {
        let bytes = fibers::read_regular_file(path)?;
        serde_json::from_slice(&bytes)
            .map_err(|e| Error::Usage(format!("{} is not a bench --json report ({e})", path.display())))
    };
    let a: Vec<serde_json::Value> = args.a.iter().map(|p| read(p)).collect::<Result<_>>()?;
    let b: Vec<serde_json::Value> = args.b.iter().map(|p| read(p)).collect::<Result<_>>()?;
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
