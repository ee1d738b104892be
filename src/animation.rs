//! Writing a sequence of frames (a turntable of the scene) as an animated
//! PNG, a GIF, numbered PNGs in a folder, or a video through ffmpeg.
//!
//! Frames are asked for one at a time and dropped once written, so a long
//! turntable of large frames is never all in memory. Every file goes through
//! `crate::output`'s rule: one that fails part way (a frame not drawn, a full
//! disk) leaves what was there before; a folder keeps the frames finished.

use std::ffi::{OsStr, OsString};
use std::io::{self, Read, Write};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use crate::error::{Error, Result};
use crate::image::Rgba;

/// How frames are written, chosen by the output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// One animated PNG (APNG), RGBA8, looping forever.
    Apng,
    /// One GIF, each frame quantised to its own palette, looping forever.
    Gif,
    /// A video encoded by ffmpeg, its container chosen by the extension.
    Video,
    /// A folder of numbered PNGs: frame_0001.png, frame_0002.png, ...
    Frames,
}

/// GIF quantiser speed (1 best and slowest, 30 fastest) for frames of
/// more than 256 colours: 10 keeps a 1380x900 frame well under half a
/// second on one core.
const GIF_SPEED: i32 = 10;

/// The format an output path asks for: a folder given with --frames-dir is
/// Frames; else by extension: .png APNG, .gif GIF, .mp4/.webm/.mkv/.mov
/// Video; any other extension is an Error::Usage sentence naming the ones
/// accepted.
pub fn format_of(path: &Path, frames_dir: bool) -> Result<Format> {
    if frames_dir {
        return Ok(Format::Frames);
    }
    match extension(path).as_str() {
        "png" => Ok(Format::Apng),
        "gif" => Ok(Format::Gif),
        "mp4" | "webm" | "mkv" | "mov" => Ok(Format::Video),
        _ => Err(Error::Usage(format!(
            "cannot tell how to write the animation {}: give a path ending in .png (animated PNG), .gif, \
             .mp4, .webm, .mkv or .mov, or a folder with --frames-dir",
            path.display()
        ))),
    }
}

/// The lower-case extension of `path` ("" where it has none).
fn extension(path: &Path) -> String {
    path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default()
}

/// An animation's size in pixels, its number of frames and frames per second.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// Width of every frame in pixels.
    pub width: u32,
    /// Height of every frame in pixels.
    pub height: u32,
    /// Number of frames.
    pub frames: u32,
    /// Frames per second (a positive number).
    pub fps: f32,
}

/// Writes `animation.frames` frames, frame i from `frame(i)` (called in
/// order, once each), to `path` in `format`.
///
/// An error of `frame(i)` ends the run and is returned as it is; an
/// animation file is then left as it was (no partial file, no temporary),
/// a folder of frames keeps the frames before it. Without `overwrite` an
/// existing output is refused before `frame` is called.
pub fn write(
    path: &Path,
    overwrite: bool,
    format: Format,
    animation: &Animation,
    frame: &mut dyn FnMut(u32) -> Result<Rgba>,
) -> Result<()> {
    check_animation(animation)?;
    let mut source = Source { animation, frame, failed: None };
    let result = match format {
        Format::Apng => crate::output::write_file(path, overwrite, |w| write_apng(w, &mut source)),
        Format::Gif => crate::output::write_file(path, overwrite, |w| write_gif(w, &mut source)),
        Format::Video => write_video(path, overwrite, &mut source, std::env::var_os("PATH").as_deref()),
        Format::Frames => write_frames(path, overwrite, &mut source),
    };
    source.finish(result)
}

/// Refuses an animation with no frames, no pixels or no positive frame rate.
fn check_animation(animation: &Animation) -> Result<()> {
    let Animation { width, height, frames, fps } = *animation;
    if width == 0 || height == 0 || frames == 0 || !(fps.is_finite() && fps > 0.0) {
        return Err(Error::Usage(format!(
            "an animation of {frames} frames of {width}x{height} pixels at {fps} frames per second cannot be \
             written: it needs a frame of a pixel at least, and a positive frame rate"
        )));
    }
    Ok(())
}

/// Where frames come from: `frame(i)`, checked against the animation's
/// size; its error is kept in `failed` (the output rule's closure can only
/// return an io error) and handed back by `finish`.
struct Source<'a> {
    animation: &'a Animation,
    frame: &'a mut dyn FnMut(u32) -> Result<Rgba>,
    failed: Option<Error>,
}

impl Source<'_> {
    /// Frame `i`, of the animation's size.
    fn get(&mut self, i: u32) -> Result<Rgba> {
        let picture = (self.frame)(i)?;
        let (w, h, bytes) = (picture.width, picture.height, picture.pixels.len());
        let (width, height) = (self.animation.width, self.animation.height);
        let expected = width as usize * height as usize * 4;
        if (w, h, bytes) == (width, height, expected) {
            return Ok(picture);
        }
        let n = i + 1;
        Err(Error::Usage(format!(
            "frame {n} is {w}x{h} pixels ({bytes} bytes), not the animation's {width}x{height} ({expected} bytes)"
        )))
    }

    /// Frame `i` inside the output rule's closure: its error kept, an io
    /// error in its place.
    fn next(&mut self, i: u32) -> io::Result<Rgba> {
        self.get(i).map_err(|e| {
            let sentence = e.to_string();
            self.failed = Some(e);
            io::Error::other(sentence)
        })
    }

    /// The write's result, with a frame's own error in place of the io
    /// error it caused.
    fn finish(&mut self, result: Result<()>) -> Result<()> {
        match self.failed.take() {
            Some(e) => Err(e),
            None => result,
        }
    }
}

/// The APNG frame delay 1/fps as a fraction of u16s, exact to 1/1000 s
/// where it fits.
fn apng_delay(fps: f32) -> (u16, u16) {
    let fps = f64::from(fps);
    if fps * 1000.0 < 1.0 {
        // Over 1000 s a frame: whole seconds.
        return ((1.0 / fps).round().min(65535.0) as u16, 1);
    }
    for scale in [1000u32, 100, 10, 1] {
        let den = (fps * f64::from(scale)).round();
        if den <= 65535.0 {
            let den = den as u32;
            let divisor = gcd(scale, den);
            return ((scale / divisor) as u16, (den / divisor) as u16);
        }
    }
    // Over 65535 frames per second: as short a delay as APNG can say.
    (1, 65535)
}

fn gcd(mut a: u32, mut b: u32) -> u32 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The GIF frame delay in centiseconds: 100/fps rounded, at least 2 (most
/// viewers play shorter delays slowly).
fn gif_delay(fps: f32) -> u16 {
    (100.0 / f64::from(fps)).round().clamp(2.0, 65535.0) as u16
}

/// Writes the frames as an APNG looping forever.
fn write_apng(w: &mut dyn Write, source: &mut Source) -> io::Result<()> {
    let animation = source.animation;
    let mut encoder = png::Encoder::new(w, animation.width, animation.height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_animated(animation.frames, 0).map_err(io::Error::other)?;
    let (num, den) = apng_delay(animation.fps);
    encoder.set_frame_delay(num, den).map_err(io::Error::other)?;
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    for i in 0..animation.frames {
        let picture = source.next(i)?;
        writer.write_image_data(&picture.pixels).map_err(io::Error::other)?;
    }
    writer.finish().map_err(io::Error::other)
}

/// Writes the frames as a GIF looping forever, each quantised to its own
/// palette (exactly where it has at most 256 colours).
fn write_gif(w: &mut dyn Write, source: &mut Source) -> io::Result<()> {
    let animation = source.animation;
    let too_large = || {
        io::Error::other(format!("a GIF is at most 65535x65535 pixels, not {}x{}", animation.width, animation.height))
    };
    let width = u16::try_from(animation.width).map_err(|_| too_large())?;
    let height = u16::try_from(animation.height).map_err(|_| too_large())?;
    let mut encoder = gif::Encoder::new(w, width, height, &[]).map_err(io::Error::other)?;
    encoder.set_repeat(gif::Repeat::Infinite).map_err(io::Error::other)?;
    let delay = gif_delay(animation.fps);
    for i in 0..animation.frames {
        let mut picture = source.next(i)?;
        let mut frame = gif::Frame::from_rgba_speed(width, height, &mut picture.pixels, GIF_SPEED);
        frame.delay = delay;
        // Transparent pixels show the background, not the frame before.
        frame.dispose = gif::DisposalMethod::Background;
        encoder.write_frame(&frame).map_err(io::Error::other)?;
    }
    encoder.into_inner().map_err(io::Error::other)?;
    Ok(())
}

/// The path of frame `i` (from 0) in `folder`: frame_0001.png, ... with
/// at least 4 digits, as many as the last frame needs.
fn frame_path(folder: &Path, i: u32, frames: u32) -> PathBuf {
    let digits = frames.to_string().len().max(4);
    folder.join(format!("frame_{:0digits$}.png", i + 1))
}

/// Writes the frames as numbered PNGs in the folder `path` (made if
/// missing); a frame that fails stops the run, those before it kept.
fn write_frames(path: &Path, overwrite: bool, source: &mut Source) -> Result<()> {
    let frames = source.animation.frames;
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            for i in 0..frames {
                crate::output::check(&[(&frame_path(path, i, frames), "--frames-dir")], &[], overwrite)?;
            }
        }
        Ok(_) => {
            return Err(Error::Usage(format!(
                "{} is not a folder: give --frames-dir a folder, or a path that does not exist yet",
                path.display()
            )))
        }
        Err(_) => std::fs::create_dir_all(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            action: "create the folder",
            source,
        })?,
    }
    let (width, height) = (source.animation.width, source.animation.height);
    for i in 0..frames {
        let picture = source.get(i)?;
        crate::image::write_png(&frame_path(path, i, frames), overwrite, width, height, &picture.pixels)?;
    }
    Ok(())
}

/// The executable `name` in the first folder of `path_var` (a PATH value)
/// holding one.
fn find_on_path(name: &str, path_var: Option<&OsStr>) -> Option<PathBuf> {
    std::env::split_paths(path_var?).map(|folder| folder.join(name)).find(|candidate| {
        std::fs::metadata(candidate).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    })
}

/// ffmpeg's arguments: raw RGBA frames on standard input, encoded into
/// `temp` (whose extension picks the container and codec). MP4 and MOV
/// (H.264 by default) get yuv420p, which every player decodes, and so an
/// even size, padded by a column or row where odd.
fn ffmpeg_args(animation: &Animation, ext: &str, temp: &Path) -> Vec<OsString> {
    let size = format!("{}x{}", animation.width, animation.height);
    let fps = animation.fps.to_string();
    let mut args: Vec<OsString> =
        ["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"].iter().map(OsString::from).collect();
    args.extend([size.into(), "-r".into(), fps.into(), "-i".into(), "-".into()]);
    if ext == "mp4" || ext == "mov" {
        args.extend(["-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"].iter().map(OsString::from));
    }
    args.push(temp.as_os_str().to_owned());
    args
}

/// Writes the frames as a video through ffmpeg, found on `path_var`: it
/// encodes into a temporary file of the output's folder, whose bytes then
/// go through the output rule (so that overwriting, modes and links are as
/// for every other output). A frame's error is left in `source`.
fn write_video(path: &Path, overwrite: bool, source: &mut Source, path_var: Option<&OsStr>) -> Result<()> {
    let Some(ffmpeg) = find_on_path("ffmpeg", path_var) else {
        return Err(Error::Usage(format!(
            "writing {} needs ffmpeg, which is not on the PATH: write a .gif or .png (animated), or --frames-dir DIR",
            path.display()
        )));
    };
    crate::output::write_file(path, overwrite, |w| run_ffmpeg(&ffmpeg, path, source, w))
}

/// Runs ffmpeg into a temporary file beside `path`, feeding it every
/// frame, then copies the video into `w`.
fn run_ffmpeg(ffmpeg: &Path, path: &Path, source: &mut Source, w: &mut dyn Write) -> io::Result<()> {
    let ext = extension(path);
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let temp = tempfile::Builder::new().prefix(".fiberpencil-").suffix(&format!(".{ext}")).tempfile_in(folder)?;
    let _tracked = crate::output::Tracked::new(temp.path());
    let mut child = Command::new(ffmpeg)
        .args(ffmpeg_args(source.animation, &ext, temp.path()))
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()?;
    // Read while frames are fed, so that ffmpeg never blocks on a full pipe.
    let mut stderr = child.stderr.take();
    let messages = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(err) = stderr.as_mut() {
            let _ = err.read_to_string(&mut text);
        }
        text
    });
    if let Err(e) = feed(&mut child, source) {
        let _ = child.kill();
        let _ = child.wait();
        return Err(e);
    }
    let status = child.wait()?;
    let text = messages.join().unwrap_or_default();
    if !status.success() {
        let last = text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("it printed nothing");
        return Err(io::Error::other(format!("ffmpeg failed ({status}): {}", last.trim())));
    }
    io::copy(&mut std::fs::File::open(temp.path())?, w)?;
    Ok(())
}

/// Writes every frame to ffmpeg's standard input, then closes it; a pipe
/// ffmpeg closed early only ends the feeding (its exit says why).
fn feed(child: &mut Child, source: &mut Source) -> io::Result<()> {
    let mut stdin = child.stdin.take().ok_or_else(|| io::Error::other("ffmpeg's standard input is not a pipe"))?;
    for i in 0..source.animation.frames {
        let picture = source.next(i)?;
        match stdin.write_all(&picture.pixels) {
            Ok(()) => {}
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => break,
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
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
}
