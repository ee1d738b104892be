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
mod tests;
