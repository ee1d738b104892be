//! The Python package's keywords, read as `render`'s flags: a keyword
//! takes what its flag takes, with the flag's defaults, and is refused in
//! the flag's sentence (which the package words as its keyword). A scene is
//! loaded from the load flags; each picture of it parses the load flags
//! and its own together, so that it is the picture `render` gives for all
//! of them.

use std::sync::Arc;

use crate::bench::Report;
use crate::fibers::Fibers;
use crate::scene::Scene;
use crate::session::{Look, Source, View};
use crate::slices::Anatomy;
use crate::{Error, Result};

use super::args::RenderArgs;
use super::Command;

/// What a picture asks for beyond its view and look.
pub struct Request {
    pub view: View,
    pub look: Look,
    /// Write it even where it would be blank.
    pub allow_empty: bool,
    /// Level of detail, in pixels.
    pub lod: Option<f32>,
    /// The slab and clip planes.
    pub cut: crate::fibers::cut::Cut,
}

fn render_args(args: &[String]) -> Result<RenderArgs> {
    let cli = super::parse("render", args)?;
    if cli.max_memory.is_some() {
        return Err(Error::Usage("--max-memory is the command line's; it is not taken here".into()));
    }
    match cli.command {
        Command::Render(a) => Ok(a),
        _ => unreachable!("parsed as render"),
    }
}

/// The scene of `render`'s load flags ARGS: `fibers` (and their name)
/// stand for FILE, `volume` for --volume.
pub fn load(args: &[String], fibers: Option<(Fibers, String)>, volume: Option<Anatomy>) -> Result<Scene> {
    let a = render_args(args)?;
    let (options, style, _) = a.frame.resolve(&a.input, &a.style)?;
    let source = match fibers {
        Some((fibers, name)) => {
            if a.input.file.is_some() || a.input.model.is_some() {
                return Err(Error::Usage("give the fibers or a file (or --model), not both".into()));
            }
            Source::Fibers { fibers, name }
        }
        None => a.input.source()?,
    };
    let mut scene = a.input.scene(source, &options, &style)?;
    scene.volume = match volume {
        Some(v) => Some(Arc::new(v)),
        None => a.anatomy.anatomy()?.map(Arc::new),
    };
    Ok(scene)
}

/// The picture `render` ARGS asks for (the scene's load flags and the
/// picture's together), of a scene loaded with them.
pub fn request(args: &[String], scene: &Scene) -> Result<Request> {
    let a = render_args(args)?;
    let (options, _, settings) = a.frame.resolve(&a.input, &a.style)?;
    if scene.volume.is_none() && (a.anatomy.slices.is_some() || a.anatomy.slice_window.is_some()) {
        return Err(Error::Usage("--slices and --slice-window draw a volume: give it with --volume FILE".into()));
    }
    let view = a.view();
    super::render::refuse_volume_frame_without_volume(scene, &view)?;
    Ok(Request { view, look: a.look(settings), allow_empty: a.allow_empty, lod: a.lod, cut: options.cut })
}

/// Refuses the picture, as `render` would, where it came out blank (after
/// `refuse_nothing_drawn`).
pub fn refuse_blank(request: &Request, picture: &crate::session::Picture) -> Result<()> {
    if request.allow_empty {
        return Ok(());
    }
    super::render::refuse_blank(picture, &request.look.settings, request.view.zoom)
}

/// Refuses, before drawing, a picture `render` would refuse.
pub fn refuse_nothing_drawn(scene: &Scene, request: &Request) -> Result<()> {
    if request.allow_empty {
        return Ok(());
    }
    super::render::refuse_nothing_drawn(scene)
}

/// `bench` ARGS' report; `fibers`, when given, stand for FILE. Its tables
/// are not printed: give --json FILE to keep them.
pub fn bench(args: &[String], fibers: Option<(Fibers, String)>) -> Result<Report> {
    static NEVER: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let cli = super::parse("bench", args)?;
    match &cli.command {
        Command::Bench(a) => super::bench::report(a, fibers, &NEVER),
        _ => unreachable!("parsed as bench"),
    }
}

/// The plan `qc ARGS --out OUT` makes of each subject (the files are given one at a time).
pub fn qc_plan(args: &[String], out: &std::path::Path) -> Result<crate::qc::Plan> {
    let mut all = args.to_vec();
    all.extend(["--out".to_string(), out.display().to_string()]);
    let cli = super::parse("qc", &all)?;
    match &cli.command {
        Command::Qc(a) if a.many.render.input.file.is_none() && a.many.more.is_empty() => super::many::qc_plan(a),
        Command::Qc(_) => Err(Error::Usage("the files are qc()'s first argument, not keywords".into())),
        _ => unreachable!("parsed as qc"),
    }
}
