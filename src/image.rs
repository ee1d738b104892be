//! Writing the final image as PNG.

use std::path::Path;

use crate::error::{Error, Result};

/// Writes tightly packed RGBA8 pixels, top row first, as a PNG file.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "write", source };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| io(std::io::Error::other(e)))?;
    writer.write_image_data(rgba).map_err(|e| io(std::io::Error::other(e)))?;
    writer.finish().map_err(|e| io(std::io::Error::other(e)))
}
