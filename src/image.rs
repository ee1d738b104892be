//! Writing the final image as PNG.

use std::io::Write;
use std::path::Path;

use crate::error::Result;

/// A picture's pixels: RGBA8, tightly packed, top row first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgba {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl Rgba {
    /// A `width` x `height` image of one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 4]) -> Rgba {
        Rgba { width, height, pixels: colour.repeat(width as usize * height as usize) }
    }

    /// The pixel at (x, y).
    pub fn at(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.pixels[i..i + 4].try_into().expect("four channels")
    }
}

/// Encodes tightly packed RGBA8 pixels, top row first, as PNG into `w`.
fn encode(w: &mut dyn Write, width: u32, height: u32, rgba: &[u8]) -> std::io::Result<()> {
    let mut encoder = png::Encoder::new(w, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
    writer.write_image_data(rgba).map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}

/// Writes the pixels as a PNG file (through a temporary file, see `output`).
pub fn write_png(path: &Path, overwrite: bool, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    crate::output::write_file(path, overwrite, |w| encode(w, width, height, rgba))
}

/// The pixels as the bytes of a PNG file.
pub fn png_bytes(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    encode(&mut bytes, width, height, rgba)
        .map_err(|e| crate::Error::Usage(format!("the picture could not be encoded as PNG: {e}")))?;
    Ok(bytes)
}
