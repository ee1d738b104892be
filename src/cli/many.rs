//! `fiberpencil sheet` (a contact sheet of many files, a row each) and
//! `fiberpencil qc` (a cohort's pictures, figures and index.html): one
//! session for all the files, each loaded once.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::pictures::{self, Turntable};
use crate::qc::{self, Plan, Subject};
use crate::session::Session;
use crate::{Error, Result};

use super::args::{ManyArgs, QcArgs, RenderArgs, ViewName};

/// The views of a sheet: --views, or left, superior and anterior.
fn view_names(args: &RenderArgs) -> Vec<String> {
    let names = args.views.clone().unwrap_or(vec![ViewName::Left, ViewName::Superior, ViewName::Anterior]);
    names.iter().map(|n| n.name().to_string()).collect()
}

/// Refuses render's flags that a command of many files does not take.
fn refuse_render_only(args: &RenderArgs, command: &str) -> Result<()> {
    let given = [
        (args.stats.is_some(), "--stats"),
        (args.print_plan, "--print-plan"),
        (args.capture, "--capture"),
        (args.counters, "--counters"),
        (args.lod.is_some(), "--lod"),
        (args.frames_dir.is_some(), "--frames-dir"),
        (args.input.model.is_some(), "--model"),
        (args.input.tsf.is_some(), "--tsf"),
    ];
    match given.iter().find(|(on, _)| *on) {
        Some((_, flag)) => Err(Error::Usage(format!("{flag} is render's: {command} does not take it"))),
        None => Ok(()),
    }
}

/// The files given, in order (one at least), and their names.
fn files(args: &ManyArgs, command: &str) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let files: Vec<PathBuf> = args.render.input.file.iter().chain(&args.more).cloned().collect();
    if files.is_empty() {
        return Err(Error::Usage(format!("{command} needs the fiber files: fiberpencil {command} FILES...")));
    }
    let names = qc::names(&files)?;
    Ok((files, names))
}

/// The plan of every file's pictures of the flags, with `size` unless --size.
fn plan(args: &RenderArgs, size: (u32, u32), turntable: Option<(Turntable, &'static str)>) -> Result<Plan> {
    let (options, style, settings) = args.frame.resolve(&args.input, &args.style)?;
    let mut view = args.view();
    view.size = args.size.unwrap_or(size);
    Ok(Plan {
        options,
        style,
        seed: args.input.seed,
        volume: args.anatomy.anatomy()?.map(std::sync::Arc::new),
        views: pictures::named_views(&view_names(args), &view)?,
        look: args.look(settings),
        turntable,
        allow_empty: args.allow_empty,
    })
}

/// `sheet FILES... -o SHEET.png`: a row a file, labelled with its name.
pub fn sheet(args: &ManyArgs) -> Result<()> {
    let render = &args.render;
    refuse_render_only(render, "sheet")?;
    if render.turntable.is_some() {
        return Err(Error::Usage("--turntable is render's and qc's: sheet draws still views".into()));
    }
    let (files, names) = files(args, "sheet")?;
    let mut inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    inputs.extend(render.anatomy.volume.as_deref());
    crate::output::check(&[(render.output.as_path(), "-o")], &inputs, render.overwrite)?;
    let plan = plan(render, (320, 240), None)?;
    let mut session = Session::new(&render.input.gpu_options())?;
    let started = Instant::now();
    let mut rows = Vec::with_capacity(files.len());
    for (file, name) in files.iter().zip(names) {
        let scene = qc::load(&plan, file)?;
        let check = |p: &crate::session::Picture| plan.check(p);
        let tiles = pictures::tiles(&mut session, &scene, &plan.views, &plan.look, &check)?;
        rows.push(crate::sheet::Row { label: Some(name), tiles });
    }
    let sheet = crate::sheet::compose(&rows, plan.background())?;
    let image = &sheet.image;
    crate::image::write_png(&render.output, render.overwrite, image.width, image.height, &image.pixels)?;
    say!("device: {}", session.device().name);
    say!("{} files x {} views in {:.2} s", files.len(), plan.views.len(), started.elapsed().as_secs_f64());
    say!("wrote {} ({}x{})", render.output.display(), image.width, image.height);
    Ok(())
}

/// The qc plan of the flags: sheets at 320x240 a tile, and unless
/// --no-turntable a GIF turntable of 36 frames.
pub fn qc_plan(args: &QcArgs) -> Result<Plan> {
    let render = &args.many.render;
    refuse_render_only(render, "qc")?;
    if render.output != Path::new("fiberpencil.png") || render.overwrite {
        return Err(Error::Usage(
            "qc writes into --out DIR, replacing its own outputs there: not -o or --overwrite".into(),
        ));
    }
    let (frames, degrees) = render.turntable.unwrap_or((36, 360.0));
    let turntable = (!args.no_turntable).then_some((Turntable { frames, degrees, fps: render.fps }, "gif"));
    plan(render, (320, 240), turntable)
}

/// `qc FILES... --out DIR`: a subject a file, then DIR/index.html.
pub fn run(args: &QcArgs) -> Result<()> {
    let (files, names) = files(&args.many, "qc")?;
    let plan = qc_plan(args)?;
    let dir = &args.out;
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Usage(format!("--out {} is not a folder", dir.display())));
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Io { path: dir.clone(), action: "create", source })?;
    let mut session = Session::new(&args.many.render.input.gpu_options())?;
    let started = Instant::now();
    let mut subjects: Vec<Subject> = Vec::with_capacity(files.len());
    let mut all = qc::Timing::default();
    for (i, (file, name)) in files.iter().zip(&names).enumerate() {
        let (subject, t) = qc::subject(&mut session, &plan, file, name, dir);
        let of = format!("subject {} of {}: {}", i + 1, files.len(), subject.name);
        match (&subject.error, t.drawn) {
            (Some(e), _) => eprintln!("fiberpencil: {of}: {e}"),
            (None, 0) => say!("{of}: up to date"),
            (None, n) => say!("{of}: load {:.2} s, {n} pictures {:.2} s, in all {:.2} s", t.load, t.pictures, t.total),
        }
        all = qc::Timing {
            load: all.load + t.load,
            pictures: all.pictures + t.pictures,
            total: all.total + t.total,
            drawn: all.drawn + t.drawn,
        };
        subjects.push(subject);
    }
    let page = qc::page::write(dir, &subjects)?;
    let failed = subjects.iter().filter(|s| s.error.is_some()).count();
    let seconds = started.elapsed().as_secs_f64();
    say!("device: {}", session.device().name);
    say!(
        "{} subjects ({failed} failed) in {seconds:.2} s, {:.2} s a subject: loads {:.2} s, {} pictures {:.2} s, the rest (encoding, writing) {:.2} s",
        files.len(),
        seconds / files.len() as f64,
        all.load,
        all.drawn,
        all.pictures,
        all.total - all.load - all.pictures
    );
    say!("wrote {}", page.display());
    Ok(())
}
