//! `fiberpencil render`: one picture of a scene, to a PNG, with its times.

use crate::scene::Scene;
use crate::session::{Look, Picture, Session, View};
use crate::{Error, Result};

use super::args::{InputArgs, RenderArgs};

/// The scene of the flags (FILE, --model or the embedded scene), loaded
/// with a progress line on a terminal.
pub fn load(
    input: &InputArgs,
    options: &crate::scene::SceneOptions,
    style: &crate::style::LevelStyle,
) -> Result<Scene> {
    let what = match (&input.file, input.model) {
        (Some(path), _) => format!("loading {}", path.display()),
        (None, Some(model)) => format!("making {model}"),
        (None, None) => "loading the embedded scene".into(),
    };
    let step = crate::progress::Step::start(&what, None);
    let scene = input.scene(input.source()?, options, style)?;
    step.finish();
    Ok(scene)
}

/// What the loader worked around, as warnings: printed once the picture
/// is to be made (a refusal is one sentence alone).
fn warn(scene: &Scene) {
    for w in &scene.fibers.warnings {
        eprintln!("fiberpencil: warning: {w}");
    }
}

/// Refuses `--frame volume` of a scene without a volume.
pub fn refuse_volume_frame_without_volume(scene: &Scene, view: &View) -> Result<()> {
    if view.frame == crate::session::Framing::Volume && scene.volume.is_none() {
        return Err(Error::Usage("--frame volume frames the bounds of --volume: give it, or another --frame".into()));
    }
    Ok(())
}

/// A note for each level the frame cannot draw, and where greys cannot set
/// the levels well apart.
pub fn level_notes(scene: &Scene) -> Vec<String> {
    let mut notes = Vec::new();
    if scene.palette == crate::fibers::levels::Palette::Mono && scene.levels.len() >= 4 {
        notes.push(format!(
            "note: with --palette mono, {} levels cannot all lie 25 apart in CIEDE2000 lightness \
             (2 or 3 can; these lie about 18 apart), so their hatching tells them apart",
            scene.levels.len()
        ));
    }
    for i in scene.empty_levels() {
        let what = match (scene.levels[i].fibers, scene.cut.is_empty()) {
            (0, _) => "no fibers",
            (_, true) => "only fibers too short for a tube",
            (_, false) => "no part of a fiber inside --slab and --clip",
        };
        notes.push(format!("note: level {} holds {what}: it is not drawn", i + 1));
    }
    notes
}

/// Refuses a picture that would be blank because nothing is drawn.
pub fn refuse_nothing_drawn(scene: &Scene) -> Result<()> {
    if !scene.drawn().is_empty() {
        return Ok(());
    }
    let why = if scene.levels.iter().any(|l| l.shown) {
        match scene.cut.is_empty() {
            true => "no shown level has a tube to draw",
            false => "no part of a shown level's fibers is inside --slab and --clip",
        }
    } else {
        "every level is disabled (--disable-level)"
    };
    Err(Error::Usage(format!("the picture would be blank: {why}; pass --allow-empty to write it anyway")))
}

pub use crate::pictures::refuse_blank;

/// `render`: writes the PNG (and --stats) and prints the frame's times,
/// or prints the plan (--print-plan).
pub fn run(args: &RenderArgs) -> Result<()> {
    if args.stats.is_some() && (args.turntable.is_some() || args.views.is_some()) {
        return Err(Error::Usage("--stats measures one picture: not a --turntable's or --views' many".into()));
    }
    if args.turntable.is_some() && args.views.is_some() {
        return Err(Error::Usage(
            "--turntable turns one view and --views makes a sheet: give one (fiberpencil qc makes both)".into(),
        ));
    }
    if !args.print_plan {
        // An existing folder of frames is no output itself: each frame file is checked as it is written.
        let mut outputs: Vec<(&std::path::Path, &str)> = match &args.frames_dir {
            Some(dir) if dir.is_dir() => Vec::new(),
            Some(dir) => vec![(dir.as_path(), "--frames-dir")],
            None => vec![(args.output.as_path(), "-o")],
        };
        outputs.extend(args.stats.as_deref().map(|s| (s, "--stats")));
        let mut inputs = args.input.files();
        inputs.extend(args.anatomy.volume.as_deref());
        crate::output::check(&outputs, &inputs, args.overwrite)?;
    }
    let (options, style, settings) = args.frame.resolve(&args.input, &args.style)?;
    let mut scene = load(&args.input, &options, &style)?;
    scene.volume = args.anatomy.anatomy()?.map(std::sync::Arc::new);
    let (view, look) = (args.view(), args.look(settings));
    refuse_volume_frame_without_volume(&scene, &view)?;
    if let Some(pixels) = args.lod {
        let before: u64 = scene.tubes.iter().map(|t| t.points as u64).sum();
        let tolerance = pixels * view.camera(&scene)?.pixel_mm(view.size.0, view.size.1);
        scene.set_lod(tolerance);
        let after: u64 = scene.tubes.iter().map(|t| t.points as u64).sum();
        say!("level of detail: {after} of {before} points kept (within {tolerance:.3} mm, {pixels} px)");
    }
    if let Some(kept) = &scene.kept {
        say!("note: {}", kept.note());
    }
    if let Some(note) = scene.cut_note() {
        say!("note: {note}");
    }
    for note in level_notes(&scene) {
        say!("{note}");
    }
    if args.print_plan {
        warn(&scene);
        return print_plan(&scene, &view, &look);
    }
    if !args.allow_empty {
        refuse_nothing_drawn(&scene)?;
    } else if args.stats.is_some() && scene.drawn().is_empty() {
        return Err(Error::Usage("--stats measures the fibers drawn, and no level is drawn".into()));
    }
    warn(&scene);
    if let Some((frames, degrees)) = args.turntable {
        let turntable = crate::pictures::Turntable { frames, degrees, fps: args.fps };
        return draw_turntable(args, &scene, &view, &look, turntable);
    }
    if let Some(names) = &args.views {
        return draw_sheet(args, &scene, &view, &look, names);
    }
    draw(args, &scene, &view, &look)
}

/// The blank-picture refusal of `render` for each of many pictures, unless --allow-empty.
fn blank_check<'a>(
    args: &'a RenderArgs,
    scene: &'a Scene,
    look: &'a Look,
    zoom: f32,
) -> impl Fn(&Picture) -> Result<()> + 'a {
    move |picture| {
        if args.allow_empty || scene.drawn().is_empty() {
            return Ok(());
        }
        refuse_blank(picture, &look.settings, zoom)
    }
}

/// `render --views`: one picture, a labelled tile a view.
fn draw_sheet(
    args: &RenderArgs,
    scene: &Scene,
    view: &View,
    look: &Look,
    names: &[super::args::ViewName],
) -> Result<()> {
    let names: Vec<String> = names.iter().map(|n| n.name().to_string()).collect();
    let views = crate::pictures::named_views(&names, view)?;
    let mut session = Session::new(&args.input.gpu_options())?;
    let started = std::time::Instant::now();
    let tiles = crate::pictures::tiles(&mut session, scene, &views, look, &blank_check(args, scene, look, view.zoom))?;
    let row = crate::sheet::Row { label: Some(scene.name.clone()), tiles };
    let sheet = crate::sheet::compose(&[row], look.settings.background_u8())?;
    let image = &sheet.image;
    crate::image::write_png(&args.output, args.overwrite, image.width, image.height, &image.pixels)?;
    say!("device: {}", session.device().name);
    say!("{} views in {:.2} s", views.len(), started.elapsed().as_secs_f64());
    say!("wrote {} ({}x{})", args.output.display(), image.width, image.height);
    Ok(())
}

/// `render --turntable`: the frames, written as they are drawn.
fn draw_turntable(
    args: &RenderArgs,
    scene: &Scene,
    view: &View,
    look: &Look,
    turntable: crate::pictures::Turntable,
) -> Result<()> {
    let path = args.frames_dir.as_deref().unwrap_or(&args.output);
    let format = crate::animation::format_of(path, args.frames_dir.is_some())?;
    let mut session = Session::new(&args.input.gpu_options())?;
    let started = std::time::Instant::now();
    let check = blank_check(args, scene, look, view.zoom);
    let drawing = crate::pictures::write_turntable(
        &mut session,
        scene,
        view,
        look,
        turntable,
        (path, format, args.overwrite),
        &check,
    )?;
    let seconds = started.elapsed().as_secs_f64();
    say!("device: {}", session.device().name);
    say!(
        "{} frames over {} degrees in {seconds:.2} s ({:.1} ms a frame, {:.1} of them drawing)",
        turntable.frames,
        turntable.degrees,
        1e3 * seconds / turntable.frames as f64,
        1e3 * drawing / turntable.frames as f64
    );
    say!("wrote {}", path.display());
    Ok(())
}

fn print_plan(scene: &Scene, view: &View, look: &Look) -> Result<()> {
    let plan = look.plan(scene, view)?;
    let drawn: Vec<String> = scene.drawn().iter().map(|l| (l.index + 1).to_string()).collect();
    let (mode, post) = (format!("{:?}", look.settings.mode), format!("{:?}", look.settings.post));
    let (w, h) = view.size;
    say!(
        "{}: a {} frame ({} post passes) of level(s) {} at {w}x{h}:",
        scene.name,
        mode.to_lowercase(),
        post.to_lowercase(),
        drawn.join(", ")
    );
    say!("{plan}");
    Ok(())
}

/// Draws the picture through a session, writes it and prints what was measured.
fn draw(args: &RenderArgs, scene: &Scene, view: &View, look: &Look) -> Result<()> {
    let mut session = Session::new(&args.input.gpu_options())?;
    if args.counters && !session.set_counters(true) {
        eprintln!("fiberpencil: note: {} has no pipeline-statistics queries: no counters", session.device().name);
    }
    let mut capture = args.capture.then(start_capture).flatten();
    let picture = session.render(scene, view, look)?;
    if let Some(rd) = capture.as_mut() {
        rd.end_frame_capture(std::ptr::null(), std::ptr::null());
        say!("RenderDoc captured the frame");
    }
    if !args.allow_empty && !scene.drawn().is_empty() {
        refuse_blank(&picture, &look.settings, view.zoom)?;
    }
    picture.save_png(&args.output, args.overwrite)?;
    if let Some(path) = &args.stats {
        let stats = session.measure(scene, view, look, &picture)?;
        let text = serde_json::to_string_pretty(&stats).expect("stats serialise") + "\n";
        crate::output::write_text(path, args.overwrite, &text)?;
        say!("{}; wrote {}", stats.summary(), path.display());
    }
    say!(
        "{}: {} fibers, {} triangles drawn, {} levels, tubes of radius {:.2} mm",
        scene.name,
        scene.fibers.len(),
        picture.report.triangles,
        scene.levels.len(),
        look.tube_radius(scene, view)?
    );
    let device = session.device();
    say!("device: {}", device.name);
    say!("driver: {} {}", device.driver_name, device.driver_info);
    print_times(&picture)?;
    say!("wrote {}", args.output.display());
    Ok(())
}

/// Each pass's GPU time (and counters), the frame's.
fn print_times(picture: &Picture) -> Result<()> {
    let report = &picture.report;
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
    Ok(())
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
