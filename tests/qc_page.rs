//! The cohort's page in a browser (headless Chromium): every picture loads
//! and shows, a failed subject's error is text, a row a subject.

mod common;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::Scratch;
use fiberpencil::qc::{page, Figures, Histogram, LevelFigures, Subject};

const MAGENTA: [u8; 3] = [255, 0, 255];
const CYAN: [u8; 3] = [0, 255, 255];
const SHEET: (u32, u32) = (200, 100);
const TURNTABLE: (u16, u16) = (120, 80);
/// How long Chromium may take before it is killed and the test fails.
const CHROMIUM_TIMEOUT: Duration = Duration::from_secs(60);

/// Chromium: /usr/bin/chromium, else `chromium` on PATH; the test fails
/// without it.
fn chromium() -> PathBuf {
    let on_path = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).map(|d| d.join("chromium")).collect::<Vec<_>>())
        .unwrap_or_default();
    std::iter::once(PathBuf::from("/usr/bin/chromium")).chain(on_path).find(|p| p.is_file()).unwrap_or_else(|| {
        panic!(
            "Chromium was not found (/usr/bin/chromium or chromium on PATH): run scripts/setup-debian.sh to install it"
        )
    })
}

/// Runs headless Chromium with `args` and the page's URL; its standard
/// output. It is killed, and the test fails, past `CHROMIUM_TIMEOUT`.
fn run_chromium(scratch: &Scratch, args: &[&str], page: &Path) -> String {
    let (out, err) = (scratch.path("chromium.out"), scratch.path("chromium.err"));
    let profile = scratch.path("chromium-profile");
    let mut child = Command::new(chromium())
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(File::create(&out).unwrap())
        .stderr(File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > CHROMIUM_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("Chromium ran past {CHROMIUM_TIMEOUT:?}: {}", std::fs::read_to_string(&err).unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "Chromium failed ({status}): {}", std::fs::read_to_string(&err).unwrap_or_default());
    std::fs::read_to_string(&out).unwrap()
}

/// A solid `colour` PNG, RGB8.
fn write_png(path: &Path, (width, height): (u32, u32), colour: [u8; 3]) {
    let mut encoder = png::Encoder::new(File::create(path).unwrap(), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let pixels: Vec<u8> = (0..width * height).flat_map(|_| colour).collect();
    encoder.write_header().unwrap().write_image_data(&pixels).unwrap();
}

/// A 3-frame GIF of `colour` with a small black square moving along it.
fn write_gif(path: &Path, (width, height): (u16, u16), colour: [u8; 3]) {
    let palette = [colour[0], colour[1], colour[2], 0, 0, 0];
    let mut encoder = gif::Encoder::new(File::create(path).unwrap(), width, height, &palette).unwrap();
    encoder.set_repeat(gif::Repeat::Infinite).unwrap();
    for frame in 0..3usize {
        let indices: Vec<u8> = (0..height as usize)
            .flat_map(|y| (0..width as usize).map(move |x| u8::from(y < 8 && (frame * 8..frame * 8 + 8).contains(&x))))
            .collect();
        let frame = gif::Frame { width, height, delay: 20, buffer: indices.into(), ..Default::default() };
        encoder.write_frame(&frame).unwrap();
    }
}

/// Subject `i`, rendered: its pictures written in `scratch` under names
/// that need escaping in a URL.
fn subject(scratch: &Scratch, i: usize) -> Subject {
    let name = format!("sub {i} #&.vtk");
    let (sheet, turntable) = (format!("sub {i} #&.sheet.png"), format!("sub {i} #&.turntable.gif"));
    write_png(&scratch.path(&sheet), SHEET, MAGENTA);
    write_gif(&scratch.path(&turntable), TURNTABLE, CYAN);
    let fibers = 1000 + 100 * i;
    let figures = Figures {
        fibers,
        points: fibers * 20,
        bounds: [[-70.0, -100.0, -50.0], [70.0, 70.0, 80.0 + i as f32]],
        levels: vec![
            LevelFigures { fibers: fibers / 2, low: 0.0, high: 0.4 },
            LevelFigures { fibers: fibers - fibers / 2, low: 0.4, high: 1.0 },
        ],
        uncertainty: "bundle distance".to_string(),
        histogram: Histogram { low: 0.0, high: 1.0, counts: vec![5, 20, 40, 25, 10, 3] },
        // The last one is far from the template: a flagged row.
        template_distance_mm: if i == 3 { 31.5 } else { 4.0 },
    };
    Subject {
        file: format!("/data/cohort/{name}"),
        name,
        error: None,
        figures: Some(figures),
        sheet: Some(sheet),
        turntable: Some(turntable),
    }
}

/// The screenshot's pixels, RGB.
fn screenshot_rgb(path: &Path) -> Vec<[u8; 3]> {
    let mut decoder = png::Decoder::new(std::io::BufReader::new(File::open(path).unwrap()));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("the screenshot is {other:?}, not RGB or RGBA"),
    };
    buf[..info.buffer_size()].chunks_exact(channels).map(|p| [p[0], p[1], p[2]]).collect()
}

fn pixels_of(pixels: &[[u8; 3]], colour: [u8; 3]) -> usize {
    pixels.iter().filter(|p| p.iter().zip(colour).all(|(&a, b)| a.abs_diff(b) <= 8)).count()
}

#[test]
fn the_cohort_page_shows_every_picture_in_chromium() {
    let scratch = Scratch::new("qc-page");
    let mut subjects: Vec<Subject> = (0..4).map(|i| subject(&scratch, i)).collect();
    subjects.insert(
        2,
        Subject {
            file: "/data/cohort/broken.vtk".to_string(),
            name: "broken.vtk".to_string(),
            error: Some("/data/cohort/broken.vtk is not a valid fiber file: <b>& is not a header".to_string()),
            figures: None,
            sheet: None,
            turntable: None,
        },
    );
    let index = page::write(&scratch.path(""), &subjects).unwrap();

    let dom = run_chromium(&scratch, &["--virtual-time-budget=5000", "--dump-dom"], &index);
    assert!(dom.contains("loaded 8 of 8"), "not every picture loaded:\n{dom}");
    assert!(dom.contains("&lt;b&gt;&amp; is not a header"), "the error is not shown as text:\n{dom}");
    assert!(!dom.contains("<b>"), "the error became markup:\n{dom}");
    assert_eq!(dom.matches("<tr class=\"subject").count(), 5, "{dom}");
    assert_eq!(dom.matches("<tr class=\"subject flagged\"").count(), 1, "{dom}");

    let shot = scratch.path("screenshot.png");
    let screenshot = format!("--screenshot={}", shot.display());
    run_chromium(&scratch, &["--hide-scrollbars", "--window-size=1400,1600", screenshot.as_str()], &index);
    let pixels = screenshot_rgb(&shot);
    let (magenta, cyan) = (pixels_of(&pixels, MAGENTA), pixels_of(&pixels, CYAN));
    let sheet = (SHEET.0 * SHEET.1) as usize;
    let turntable = TURNTABLE.0 as usize * TURNTABLE.1 as usize;
    assert!(magenta * 10 >= 4 * sheet * 9, "{magenta} magenta pixels: not all 4 contact sheets are shown");
    assert!(cyan * 10 >= 4 * turntable * 8, "{cyan} cyan pixels: not all 4 turntables are shown");
}
