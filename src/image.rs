//! Writing the final image as PNG.

use std::path::Path;

use crate::error::Result;

/// Writes tightly packed RGBA8 pixels, top row first, as a PNG file
/// (through a temporary file, see `output`).
pub fn write_png(path: &Path, overwrite: bool, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    crate::output::write_file(path, overwrite, |w| {
        let mut encoder = png::Encoder::new(w, width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer.write_image_data(rgba).map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}
