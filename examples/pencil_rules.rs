//! The pencil style's rules of pass 3, each turned off in turn, over
//! the 18 views of docs/PICTURES.md (the embedded scene and
//! data/ukf_seeds_tc.vtk, 2 to 4 levels, zoom 1, 2 and 4, 1380x900, camera
//! from the right): the worst view's figures, then the mean (for isolated
//! dark pixels the sum), as the table "The pencil style's rules" gives them.
//!   cargo run --release --example pencil_rules [-- round [all]]
//! With `round`, on round tubes (`--tubes round`); with `all`, the first row only.

use std::path::PathBuf;

use fiberpencil::gpu::GpuOptions;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::session::{Look, Session, Source, View};
use fiberpencil::settings::{Settings, Style, Tubes};
use fiberpencil::shaders::interface::rule;

/// What turns one rule off.
type TurnOff = fn(&mut Settings);

fn main() -> fiberpencil::Result<()> {
    let mut session = Session::new(&GpuOptions::from_env())?;
    let bundle = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/ukf_seeds_tc.vtk");
    let groups: [(&str, TurnOff); 10] = [
        ("all", |_| {}),
        ("no lone pixels", |s| s.rules = s.rules.without(rule::LONE_PIXELS)),
        ("no lone outlines", |s| s.rules = s.rules.without(rule::LONE_OUTLINES)),
        ("no runs", |s| s.rules = s.rules.without(rule::RUNS)),
        ("no SSAO along runs", |s| s.rules = s.rules.without(rule::RUN_SSAO)),
        ("no SSAO off runs", |s| s.rules = s.rules.without(rule::OFF_RUN_SSAO)),
        ("no SSAO cap", |s| s.rules = s.rules.without(rule::SSAO_CAP)),
        ("no shared dots", |s| s.rules = s.rules.without(rule::SHARED_DOTS)),
        ("no crossed pixels", |s| s.rules = s.rules.without(rule::CROSSED_PIXELS)),
        ("no taper", |s| {
            if let Style::Pencil(p) = &mut s.style {
                p.taper = 0.0
            }
        }),
    ];
    let args: Vec<String> = std::env::args().skip(1).collect();
    let tubes = if args.iter().any(|a| a == "round") { Tubes::Round } else { Tubes::Sided };
    let rows = if args.iter().any(|a| a == "all") { 1 } else { groups.len() };
    println!("| rules | along % | outline % | isolated dark pixels | level distance |\n|---|---|---|---|---|");
    for (name, off) in groups.into_iter().take(rows) {
        let (mut worst, mut sum) = ((f32::MAX, 0.0f32, 0, f32::MAX), (0.0f32, 0.0f32, 0, 0.0f32));
        for file in [None, Some(&bundle)] {
            for levels in [2, 3, 4] {
                let source = match file {
                    None => Source::Embedded,
                    Some(path) => Source::File { path: path.clone(), tsf: None },
                };
                let scene = Scene::load(source, &SceneOptions { levels: Some(levels), ..SceneOptions::pencil() })?;
                for zoom in [1.0, 2.0, 4.0] {
                    let view = View { zoom, ..View::default() };
                    let mut look = Look::default();
                    look.settings.tubes = tubes;
                    off(&mut look.settings);
                    let picture = session.render(&scene, &view, &look)?;
                    let s = session.measure(&scene, &view, &look, &picture)?;
                    let (along, outline) = (100.0 * s.orientation_agreement, 100.0 * s.outline_share);
                    let distance = s.min_level_distance.unwrap_or(0.0);
                    worst = (
                        worst.0.min(along),
                        worst.1.max(outline),
                        worst.2.max(s.isolated_dark_pixels),
                        worst.3.min(distance),
                    );
                    sum = (sum.0 + along, sum.1 + outline, sum.2 + s.isolated_dark_pixels, sum.3 + distance);
                }
            }
        }
        println!(
            "| {name} | {:.1} ({:.1}) | {:.1} ({:.1}) | {} ({}) | {:.1} ({:.1}) |",
            worst.0,
            sum.0 / 18.0,
            worst.1,
            sum.1 / 18.0,
            worst.2,
            sum.2,
            worst.3,
            sum.3 / 18.0
        );
    }
    Ok(())
}
