//! Animations through the public API (src/animation.rs holds the unit
//! tests): GIF quantisation of frames of many colours, what is refused,
//! and overwriting.

mod common;

use std::path::Path;

use common::Scratch;

use fiberpencil::animation::{write, Animation, Format};
use fiberpencil::image::Rgba;
use fiberpencil::Error;

/// How many entries the scratch folder holds.
fn entries(scratch: &Scratch) -> usize {
    std::fs::read_dir(scratch.path("")).expect("the scratch folder").count()
}

const SMALL: Animation = Animation { width: 7, height: 5, frames: 3, fps: 10.0 };

fn write_all(
    path: &Path,
    overwrite: bool,
    format: Format,
    animation: &Animation,
    frames: &[Rgba],
) -> fiberpencil::Result<()> {
    write(path, overwrite, format, animation, &mut |i| Ok(frames[i as usize].clone()))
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

/// The frames of a GIF as RGBA, with their delays.
fn decode_gif(path: &Path) -> (Vec<Rgba>, Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(std::fs::File::open(path).expect("the GIF")).expect("a GIF");
    let (mut frames, mut delays) = (Vec::new(), Vec::new());
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        let (width, height) = (u32::from(frame.width), u32::from(frame.height));
        frames.push(Rgba { width, height, pixels: frame.buffer.to_vec() });
        delays.push(frame.delay);
    }
    (frames, delays)
}

#[test]
fn gif_of_many_colours_is_near() {
    let scratch = Scratch::new("animation-gif-many");
    let path = scratch.path("turn.gif");
    let animation = Animation { width: 96, height: 64, frames: 3, fps: 25.0 };
    // Measured at 96x64: hatching 0.6 to 0.9/255, gradients 6.2 to 6.9/255
    // (3 to 4/255 at 1380x900, where the quantiser learns from more pixels).
    let drawn: Vec<Rgba> = (0..3).map(|i| hatching(i, 96, 64)).collect();
    let smooth: Vec<Rgba> = (0..3).map(|i| gradient(i, 96, 64)).collect();
    for (frames, tolerance) in [(drawn, 2.0), (smooth, 12.0)] {
        assert!(frames.iter().all(|f| colours(f) > 256), "the quantiser, not the exact palette");
        write_all(&path, true, Format::Gif, &animation, &frames).expect("written");
        let (decoded, delays) = decode_gif(&path);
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
    let scratch = Scratch::new("animation-short");
    let result = write(&scratch.path("turn.png"), false, Format::Apng, &SMALL, &mut |_| {
        Ok(Rgba { width: 7, height: 5, pixels: vec![0; 10] })
    });
    assert!(
        matches!(result, Err(Error::Usage(ref s)) if s.starts_with("frame 1 is 7x5 pixels (10 bytes)")),
        "{result:?}"
    );
    assert_eq!(entries(&scratch), 0);
}

#[test]
fn a_file_given_as_frames_folder_is_refused() {
    let scratch = Scratch::new("animation-not-folder");
    let path = scratch.path("turn");
    std::fs::write(&path, b"kept").expect("a file");
    let frames: Vec<Rgba> = (0..3).map(|i| hatching(i, 7, 5)).collect();
    let result = write_all(&path, true, Format::Frames, &SMALL, &frames);
    assert!(matches!(result, Err(Error::Usage(ref s)) if s.contains("is not a folder")), "{result:?}");
    assert_eq!(std::fs::read(&path).expect("kept"), b"kept");
}

#[test]
fn bad_animations_are_refused() {
    let scratch = Scratch::new("animation-bad");
    for animation in [
        Animation { frames: 0, ..SMALL },
        Animation { width: 0, ..SMALL },
        Animation { fps: 0.0, ..SMALL },
        Animation { fps: f32::NAN, ..SMALL },
    ] {
        let result =
            write(&scratch.path("turn.gif"), false, Format::Gif, &animation, &mut |_| panic!("no frame is asked for"));
        assert!(matches!(result, Err(Error::Usage(_))), "{animation:?}: {result:?}");
    }
    assert_eq!(entries(&scratch), 0);
}

#[test]
fn overwrite_replaces_an_animation_and_frames() {
    let scratch = Scratch::new("animation-overwrite");
    let (file, folder) = (scratch.path("turn.png"), scratch.path("turn"));
    std::fs::write(&file, b"old").expect("a file");
    std::fs::create_dir(&folder).expect("a folder");
    std::fs::write(folder.join("frame_0002.png"), b"old").expect("a file");
    let frames: Vec<Rgba> = (0..3).map(|i| hatching(i, 7, 5)).collect();
    write_all(&file, true, Format::Apng, &SMALL, &frames).expect("overwritten");
    write_all(&folder, true, Format::Frames, &SMALL, &frames).expect("overwritten");
    assert_eq!(&std::fs::read(&file).expect("the APNG")[1..4], b"PNG");
    let second = std::fs::read(folder.join("frame_0002.png")).expect("a frame");
    assert_eq!(second, fiberpencil::image::png_bytes(7, 5, &frames[1].pixels).expect("encoded"));
}
