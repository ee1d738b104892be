//! `cargo bench --bench session`: where the time of a picture goes, part by
//! part (process start, device, pipelines, load, uncertainty, upload,
//! frame, readback, PNG), for the one-shot command line, the one-shot
//! Python call and the Nth picture of one session, on the embedded scene
//! at 500x500 and on ukf_seeds_tc.vtk at 256x256. Medians of `ROUNDS`
//! runs, in milliseconds, as a markdown table. The Python rows need the
//! package installed in target/python (the README's test command does it).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use fiberpencil::fibers;
use fiberpencil::frame::Renderer;
use fiberpencil::gpu::{Gpu, GpuOptions};
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::session::{Look, Session, Source, View};
use fiberpencil::settings::GBuffer;

const ROUNDS: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// The library's parts of a first picture, each timed alone.
fn parts(file: Option<&Path>, size: (u32, u32)) -> Vec<(&'static str, f64)> {
    let mut rows: Vec<Vec<f64>> = vec![Vec::new(); 8];
    for _ in 0..ROUNDS {
        let t = Instant::now();
        let gpu = Gpu::new(&GpuOptions::from_env()).expect("a device");
        rows[0].push(ms(t));
        let t = Instant::now();
        let mut renderer = Renderer::with_gbuffer(&gpu, GBuffer::Rgba32f).expect("pipelines");
        rows[1].push(ms(t));
        let t = Instant::now();
        let (fibers, _) = fibers::load_named(file, None, None).expect("the file loads");
        rows[2].push(ms(t));
        let t = Instant::now();
        let scene = Scene::new(fibers, &SceneOptions::pencil()).expect("a scene");
        rows[3].push(ms(t));
        let t = Instant::now();
        renderer.set_scene(&scene, 1).expect("upload");
        renderer.resize(size.0, size.1).expect("targets");
        rows[4].push(ms(t));
        let view = View { size, ..View::default() };
        let report = renderer
            .render(&scene, &view.camera(&scene).expect("a camera"), &Look::default().settings)
            .expect("a frame");
        rows[5].push(report.wall_ms);
        let t = Instant::now();
        let rgba = renderer.read_color().expect("readback");
        rows[6].push(ms(t));
        let t = Instant::now();
        fiberpencil::image::png_bytes(size.0, size.1, &rgba).expect("PNG");
        rows[7].push(ms(t));
    }
    let names = ["device", "pipelines", "load", "uncertainty", "upload", "frame", "readback", "PNG"];
    names.into_iter().zip(rows.into_iter().map(median)).collect()
}

/// The Nth picture of one session, and its frame and readback, median over N = 2..
fn session_picture(file: Option<&Path>, size: (u32, u32)) -> (f64, f64) {
    let source = match file {
        Some(path) => Source::File { path: path.into(), tsf: None },
        None => Source::Embedded,
    };
    let scene = Scene::load(source, &SceneOptions::pencil()).expect("a scene");
    let mut session = Session::new(&GpuOptions::from_env()).expect("a session");
    let look = Look::default();
    let (mut total, mut frame) = (Vec::new(), Vec::new());
    for i in 0..=ROUNDS {
        let view = View { azimuth: 10.0 * i as f32, size, ..View::default() };
        let t = Instant::now();
        let picture = session.render(&scene, &view, &look).expect("a picture");
        let all = ms(t);
        if i > 0 {
            total.push(all);
            // The frame from submission to fence; the readback is the rest.
            frame.push(picture.report.wall_ms);
        }
    }
    (median(total), median(frame))
}

/// The wall time of `command`, median of `ROUNDS` runs.
fn wall(mut command: impl FnMut() -> Command) -> f64 {
    median(
        (0..ROUNDS)
            .map(|_| {
                let t = Instant::now();
                let out = command().output().expect("the command runs");
                assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
                ms(t)
            })
            .collect(),
    )
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let cli = root.join("target/release/fiberpencil");
    let python = root.join("target/python/bin/python");
    let out = std::env::temp_dir().join(format!("fiberpencil-session-bench-{}.png", std::process::id()));
    let bundle = root.join("data/ukf_seeds_tc.vtk");
    let device = Gpu::new(&GpuOptions::from_env()).expect("a device").info.name.clone();
    println!("Device: {device}; medians of {ROUNDS} runs, ms.\n");
    println!("| workload | process start | device | pipelines | load | uncertainty | upload | first frame | readback | PNG | one-shot CLI | one-shot Python | Nth session picture | its frame + readback | ratio |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, file, size) in
        [("embedded, 500x500", None, (500, 500)), ("ukf_seeds_tc.vtk, 256x256", Some(bundle.as_path()), (256, 256))]
    {
        let start = wall(|| {
            let mut c = Command::new(&cli);
            c.arg("--version");
            c
        });
        let parts = parts(file, size);
        let one_shot = wall(|| {
            let mut c = Command::new(&cli);
            c.arg("render").args(file).args(["--size", &format!("{}x{}", size.0, size.1), "-o"]).arg(&out);
            c.arg("--overwrite");
            c
        });
        let python_one_shot = if python.exists() {
            let path = file.map_or("None".to_string(), |f| format!("{:?}", f.display().to_string()));
            let code = format!("import fiberpencil; fiberpencil.render({path}, size={size:?})");
            format!(
                "{:.0}",
                wall(|| {
                    let mut c = Command::new(&python);
                    c.args(["-c", &code]);
                    c
                })
            )
        } else {
            "-".into()
        };
        let (nth, frame) = session_picture(file, size);
        let frame_readback = frame + parts[6].1;
        let cells: Vec<String> = parts.iter().map(|(_, v)| format!("{v:.1}")).collect();
        println!(
            "| {name} | {start:.0} | {} | {one_shot:.0} | {python_one_shot} | {nth:.1} | {frame_readback:.1} | {:.2} |",
            cells.join(" | "),
            nth / frame_readback
        );
    }
    let _ = std::fs::remove_file(&out);
}
