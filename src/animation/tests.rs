//! The animation writers' tests: what each format decodes to (by the png
//! and gif crates' decoders), GIF quantisation of many colours, refusals
//! and overwriting.

use super::*;
use std::cell::Cell;

/// A folder of the system's temporary one, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("fiberpencil-animation-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        Scratch(dir)
    }

    /// The names in the folder, sorted.
    fn names(&self) -> Vec<String> {
        let entries = std::fs::read_dir(&self.0).expect("the scratch folder");
        let mut names: Vec<String> = entries.flatten().map(|e| e.file_name().to_string_lossy().into()).collect();
        names.sort();
        names
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const SMALL: Animation = Animation { width: 7, height: 5, frames: 3, fps: 10.0 };

/// Frame `i` of a few colours (opaque, as GIF keeps them): stripes
/// whose colours and phase differ from frame to frame.
fn few_colours(i: u32, width: u32, height: u32) -> Rgba {
    let mut pixels = Vec::new();
    for y in 0..height {
        for x in 0..width {
            let band = ((x + y + i) % 4) as u8;
            pixels.extend([band * 60, 200 - band * 40 - i as u8 * 20, (i as u8) * 90, 255]);
        }
    }
    Rgba { width, height, pixels }
}

fn small_frames() -> Vec<Rgba> {
    (0..3).map(|i| few_colours(i, SMALL.width, SMALL.height)).collect()
}

/// Writes `frames` with `format`.
fn write_all(path: &Path, overwrite: bool, format: Format, animation: &Animation, frames: &[Rgba]) -> Result<()> {
    write(path, overwrite, format, animation, &mut |i| Ok(frames[i as usize].clone()))
}

fn decode_png(path: &Path) -> Rgba {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("the PNG"));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let mut pixels = vec![0; reader.output_buffer_size().expect("a size")];
    let info = reader.next_frame(&mut pixels).expect("a frame");
    pixels.truncate(info.buffer_size());
    Rgba { width: info.width, height: info.height, pixels }
}

/// The frames of a GIF as RGBA, with its repeat and delays.
fn decode_gif(path: &Path) -> (Vec<Rgba>, gif::Repeat, Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(path).expect("the GIF")).expect("a GIF");
    let (mut frames, mut delays) = (Vec::new(), Vec::new());
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        let (width, height) = (u32::from(frame.width), u32::from(frame.height));
        frames.push(Rgba { width, height, pixels: frame.buffer.to_vec() });
        delays.push(frame.delay);
    }
    (frames, decoder.repeat(), delays)
}

#[test]
fn apng_decodes_into_the_frames_written() {
    let scratch = Scratch::new("apng");
    let path = scratch.0.join("turn.png");
    let frames = small_frames();
    write_all(&path, false, Format::Apng, &SMALL, &frames).expect("written");
    let file = std::io::BufReader::new(std::fs::File::open(&path).expect("the APNG"));
    let mut reader = png::Decoder::new(file).read_info().expect("a PNG");
    let actl = *reader.info().animation_control().expect("an acTL");
    assert_eq!((actl.num_frames, actl.num_plays), (3, 0));
    let mut buffer = vec![0; reader.output_buffer_size().expect("a size")];
    for expected in &frames {
        let info = reader.next_frame(&mut buffer).expect("a frame");
        let fctl = reader.info().frame_control().expect("an fcTL");
        assert_eq!((fctl.delay_num, fctl.delay_den), (1, 10));
        assert_eq!(&buffer[..info.buffer_size()], &expected.pixels[..]);
    }
    assert!(reader.next_frame(&mut buffer).is_err(), "exactly 3 frames");
    assert_eq!(scratch.names(), ["turn.png"]);
}

#[test]
fn gif_of_few_colours_decodes_exactly() {
    let scratch = Scratch::new("gif");
    let path = scratch.0.join("turn.gif");
    let frames = small_frames();
    write_all(&path, false, Format::Gif, &SMALL, &frames).expect("written");
    let (decoded, repeat, delays) = decode_gif(&path);
    assert_eq!(repeat, gif::Repeat::Infinite);
    assert_eq!(delays, [10, 10, 10]);
    assert_eq!(decoded, frames, "at most 256 colours: an exact palette");
    assert_eq!(scratch.names(), ["turn.gif"]);
}

#[test]
fn frames_folder_holds_numbered_pngs() {
    let scratch = Scratch::new("frames");
    let folder = scratch.0.join("turn");
    let frames = small_frames();
    write_all(&folder, false, Format::Frames, &SMALL, &frames).expect("written");
    for (i, expected) in frames.iter().enumerate() {
        assert_eq!(&decode_png(&folder.join(format!("frame_{:04}.png", i + 1))), expected);
    }
    assert_eq!(std::fs::read_dir(&folder).expect("the folder").count(), 3);
    assert_eq!(frame_path(&folder, 0, 12000), folder.join("frame_00001.png"));
}

#[test]
fn a_failing_frame_is_returned_and_leaves_no_file() {
    let scratch = Scratch::new("failing");
    for (name, format) in [("turn.png", Format::Apng), ("turn.gif", Format::Gif), ("turn", Format::Frames)] {
        let path = scratch.0.join(name);
        let result = write(&path, false, format, &SMALL, &mut |i| match i {
            1 => Err(Error::Usage("frame 2 could not be drawn".into())),
            _ => Ok(few_colours(i, SMALL.width, SMALL.height)),
        });
        assert!(matches!(result, Err(Error::Usage(ref s)) if s == "frame 2 could not be drawn"), "{result:?}");
        if format == Format::Frames {
            assert!(path.join("frame_0001.png").is_file());
            assert!(!path.join("frame_0002.png").exists());
        } else {
            assert!(!path.exists(), "{name}");
        }
    }
    assert_eq!(scratch.names(), ["turn"], "no temporaries");
}

#[test]
fn a_wrong_sized_frame_is_refused() {
    let scratch = Scratch::new("sized");
    for (name, format) in [("turn.png", Format::Apng), ("turn.gif", Format::Gif), ("turn", Format::Frames)] {
        let path = scratch.0.join(name);
        let result = write(&path, false, format, &SMALL, &mut |i| Ok(few_colours(i, 6, 5)));
        let Err(Error::Usage(sentence)) = result else { panic!("{name}: {result:?}") };
        assert_eq!(sentence, "frame 1 is 6x5 pixels (120 bytes), not the animation's 7x5 (140 bytes)");
        assert!(!path.exists() || std::fs::read_dir(&path).expect("a folder").count() == 0);
    }
}

#[test]
fn format_is_chosen_by_extension() {
    use Format::{Apng, Gif, Video};
    let cases = [("a.png", Apng), ("a.gif", Gif), ("a.GIF", Gif), ("a.mp4", Video), ("a.webm", Video)];
    for (name, format) in cases.into_iter().chain([("a.mkv", Video), ("a.mov", Video)]) {
        assert_eq!(format_of(Path::new(name), false).expect(name), format);
    }
    assert_eq!(format_of(Path::new("out.png"), true).expect("a folder"), Format::Frames);
    for name in ["a.jpg", "a"] {
        let Err(Error::Usage(sentence)) = format_of(Path::new(name), false) else { panic!("{name} accepted") };
        assert!(sentence.contains(name) && sentence.contains(".gif") && sentence.contains("--frames-dir"));
    }
}

#[test]
fn an_existing_output_is_refused_before_any_frame() {
    let scratch = Scratch::new("existing");
    let folder = scratch.0.join("turn");
    std::fs::create_dir(&folder).expect("a folder");
    std::fs::write(folder.join("frame_0003.png"), b"kept").expect("a file");
    std::fs::write(scratch.0.join("turn.png"), b"kept").expect("a file");
    std::fs::write(scratch.0.join("turn.gif"), b"kept").expect("a file");
    let cases = [("turn.png", Format::Apng), ("turn.gif", Format::Gif), ("turn", Format::Frames)];
    for (name, format) in cases {
        let calls = Cell::new(0);
        let result = write(&scratch.0.join(name), false, format, &SMALL, &mut |i| {
            calls.set(calls.get() + 1);
            Ok(few_colours(i, SMALL.width, SMALL.height))
        });
        let Err(Error::Usage(sentence)) = result else { panic!("{name}: {result:?}") };
        assert!(sentence.contains("already exists"), "{sentence}");
        assert_eq!(calls.get(), 0, "{name}");
    }
    assert_eq!(std::fs::read(scratch.0.join("turn.png")).expect("kept"), b"kept");
    assert_eq!(std::fs::read_dir(&folder).expect("the folder").count(), 1);
}

#[test]
fn delays_follow_the_frame_rate() {
    assert_eq!(apng_delay(30.0), (1, 30));
    assert_eq!(apng_delay(29.97), (100, 2997));
    assert_eq!(apng_delay(0.5), (2, 1));
    assert_eq!(apng_delay(100_000.0), (1, 65535));
    assert_eq!(apng_delay(0.0001), (10000, 1));
    assert_eq!(gif_delay(10.0), 10);
    assert_eq!(gif_delay(30.0), 3);
    assert_eq!(gif_delay(60.0), 2);
    assert_eq!(gif_delay(200.0), 2);
    assert_eq!(gif_delay(0.5), 200);
}

#[test]
fn missing_ffmpeg_is_one_sentence_before_any_frame() {
    let scratch = Scratch::new("ffmpeg");
    let empty = scratch.0.join("bin");
    std::fs::create_dir(&empty).expect("a folder");
    assert_eq!(find_on_path("ffmpeg", Some(empty.as_os_str())), None);
    assert_eq!(find_on_path("ffmpeg", None), None);
    assert!(find_on_path("sh", Some(OsStr::new("/nonexistent:/bin:/usr/bin"))).is_some());
    let path = scratch.0.join("turn.mp4");
    let calls = Cell::new(0);
    let mut frame = |i| {
        calls.set(calls.get() + 1);
        Ok(few_colours(i, SMALL.width, SMALL.height))
    };
    let mut source = Source { animation: &SMALL, frame: &mut frame, failed: None };
    let result = write_video(&path, false, &mut source, Some(empty.as_os_str()));
    let Err(Error::Usage(sentence)) = result else { panic!("{result:?}") };
    let shown = path.display();
    let expected = "needs ffmpeg, which is not on the PATH: write a .gif or .png (animated), or --frames-dir DIR";
    assert_eq!(sentence, format!("writing {shown} {expected}"));
    assert_eq!(calls.get(), 0);
    assert_eq!(scratch.names(), ["bin"]);
}

#[test]
fn ffmpeg_reads_raw_frames_and_pads_mp4() {
    let animation = Animation { width: 7, height: 5, frames: 3, fps: 29.97 };
    let args = |ext| ffmpeg_args(&animation, ext, Path::new("t.x")).join(OsStr::new(" "));
    let input = "-y -loglevel error -f rawvideo -pix_fmt rgba -s 7x5 -r 29.97 -i -";
    let pad = "-pix_fmt yuv420p -vf pad=ceil(iw/2)*2:ceil(ih/2)*2";
    assert_eq!(args("mkv"), OsString::from(format!("{input} t.x")));
    assert_eq!(args("mp4"), OsString::from(format!("{input} {pad} t.x")));
}

/// A smooth gradient, every pixel its own colour: the quantiser's worst case.
fn gradient(i: u32, width: u32, height: u32) -> Rgba {
    let mut pixels = Vec::new();
    for y in 0..height {
        for x in 0..width {
            pixels.extend([(x * 255 / (width - 1)) as u8, (y * 255 / (height - 1)) as u8, (i * 80) as u8, 255]);
        }
    }
    Rgba { width, height, pixels }
}

/// Frame `i` of grey hatching with noise over two colours, like a drawn
/// frame (hundreds of colours).
fn hatching(i: u32, width: u32, height: u32) -> Rgba {
    let mut pixels = Vec::new();
    let mut state = 12345 + i;
    for y in 0..height {
        for x in 0..width {
            state = state.wrapping_mul(1664525).wrapping_add(1013904223);
            let grey = ((x + 2 * y + 5 * i) % 23 * 8) as u8 ^ (state >> 28) as u8;
            let tint: [u8; 3] = if x < width / 2 { [255, 140, 40] } else { [60, 120, 255] };
            pixels.extend(tint.map(|c| (u32::from(c) * u32::from(255 - grey) / 255) as u8));
            pixels.push(255);
        }
    }
    Rgba { width, height, pixels }
}

fn colours(frame: &Rgba) -> usize {
    frame.pixels.chunks_exact(4).collect::<std::collections::HashSet<_>>().len()
}

/// Mean absolute difference of the red, green and blue channels, in
/// 1/255; alpha must be equal.
fn mean_difference(a: &Rgba, b: &Rgba) -> f64 {
    assert_eq!(a.pixels.len(), b.pixels.len());
    assert!(a.pixels.iter().zip(&b.pixels).skip(3).step_by(4).all(|(x, y)| x == y), "alpha differs");
    let colour = a.pixels.iter().zip(&b.pixels).enumerate().filter(|(i, _)| i % 4 != 3);
    let sum: u64 = colour.map(|(_, (x, y))| u64::from(x.abs_diff(*y))).sum();
    sum as f64 / (a.pixels.len() / 4 * 3) as f64
}

#[test]
fn gif_of_many_colours_is_near() {
    let scratch = Scratch::new("gif-many");
    let path = scratch.0.join("turn.gif");
    let animation = Animation { width: 96, height: 64, frames: 3, fps: 25.0 };
    // Measured at 96x64: hatching 0.6 to 0.9/255, gradients 6.2 to 6.9/255
    // (3 to 4/255 at 1380x900, where the quantiser learns from more pixels).
    let drawn: Vec<Rgba> = (0..3).map(|i| hatching(i, 96, 64)).collect();
    let smooth: Vec<Rgba> = (0..3).map(|i| gradient(i, 96, 64)).collect();
    for (frames, tolerance) in [(drawn, 2.0), (smooth, 12.0)] {
        assert!(frames.iter().all(|f| colours(f) > 256), "the quantiser, not the exact palette");
        write_all(&path, true, Format::Gif, &animation, &frames).expect("written");
        let (decoded, _, delays) = decode_gif(&path);
        assert_eq!(delays, [4, 4, 4]);
        assert_eq!(decoded.len(), 3);
        for (got, expected) in decoded.iter().zip(&frames) {
            assert_eq!((got.width, got.height), (96, 64));
            let difference = mean_difference(got, expected);
            assert!(difference < tolerance, "a mean difference of {difference}/255");
        }
    }
}

#[test]
fn a_short_pixel_buffer_is_refused() {
    let scratch = Scratch::new("short");
    let result = write(&scratch.0.join("turn.png"), false, Format::Apng, &SMALL, &mut |_| {
        Ok(Rgba { width: 7, height: 5, pixels: vec![0; 10] })
    });
    assert!(
        matches!(result, Err(Error::Usage(ref s)) if s.starts_with("frame 1 is 7x5 pixels (10 bytes)")),
        "{result:?}"
    );
    assert_eq!(scratch.names().len(), 0);
}

#[test]
fn a_file_given_as_frames_folder_is_refused() {
    let scratch = Scratch::new("not-folder");
    let path = scratch.0.join("turn");
    std::fs::write(&path, b"kept").expect("a file");
    let frames: Vec<Rgba> = (0..3).map(|i| hatching(i, 7, 5)).collect();
    let result = write_all(&path, true, Format::Frames, &SMALL, &frames);
    assert!(matches!(result, Err(Error::Usage(ref s)) if s.contains("is not a folder")), "{result:?}");
    assert_eq!(std::fs::read(&path).expect("kept"), b"kept");
}

#[test]
fn bad_animations_are_refused() {
    let scratch = Scratch::new("bad");
    for animation in [
        Animation { frames: 0, ..SMALL },
        Animation { width: 0, ..SMALL },
        Animation { fps: 0.0, ..SMALL },
        Animation { fps: f32::NAN, ..SMALL },
    ] {
        let result = write(&scratch.0.join("turn.gif"), false, Format::Gif, &animation, &mut |_| {
            panic!("no frame is asked for")
        });
        assert!(matches!(result, Err(Error::Usage(_))), "{animation:?}: {result:?}");
    }
    assert_eq!(scratch.names().len(), 0);
}

#[test]
fn overwrite_replaces_an_animation_and_frames() {
    let scratch = Scratch::new("overwrite");
    let (file, folder) = (scratch.0.join("turn.png"), scratch.0.join("turn"));
    std::fs::write(&file, b"old").expect("a file");
    std::fs::create_dir(&folder).expect("a folder");
    std::fs::write(folder.join("frame_0002.png"), b"old").expect("a file");
    let frames: Vec<Rgba> = (0..3).map(|i| hatching(i, 7, 5)).collect();
    write_all(&file, true, Format::Apng, &SMALL, &frames).expect("overwritten");
    write_all(&folder, true, Format::Frames, &SMALL, &frames).expect("overwritten");
    assert_eq!(&std::fs::read(&file).expect("the APNG")[1..4], b"PNG");
    let second = std::fs::read(folder.join("frame_0002.png")).expect("a frame");
    assert_eq!(second, crate::image::png_bytes(7, 5, &frames[1].pixels).expect("encoded"));
}
