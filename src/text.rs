//! Text for labels of contact sheets and the orientation marker: the
//! embedded DejaVu Sans (assets/fonts, its licence beside it) rasterised by
//! ab_glyph and alpha-blended into an [`Rgba`] picture.
//!
//! Sizes are pixel heights: a font at `px` has ascent minus descent `px`
//! pixels tall, and a line of text is [`line_height`] rows tall with its
//! baseline one ascent below its top.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};

use crate::image::Rgba;

/// The embedded font's bytes.
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// What a shortened label starts with.
const ELLIPSIS: &str = "…";

/// The embedded font, parsed on first use.
fn font() -> &'static FontRef<'static> {
    static PARSED: OnceLock<FontRef<'static>> = OnceLock::new();
    PARSED.get_or_init(|| FontRef::try_from_slice(FONT).expect("the embedded DejaVu Sans is a valid TrueType font"))
}

/// The largest pixel height drawn; larger ones are drawn at this height.
const MAX_PX: f32 = 1024.0;

/// The pixel scale for a pixel height; non-finite or negative heights draw nothing.
fn scale(px: f32) -> PxScale {
    PxScale::from(if px.is_finite() { px.clamp(0.0, MAX_PX) } else { 0.0 })
}

/// Each glyph of `text` with its pen position (pixels from the text's left edge).
fn layout(text: &str, px: f32) -> (Vec<(GlyphId, f32)>, f32) {
    let scaled = font().as_scaled(scale(px));
    let mut caret = 0.0;
    let mut previous: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(previous) = previous {
            caret += scaled.kern(previous, id);
        }
        glyphs.push((id, caret));
        caret += scaled.h_advance(id);
        previous = Some(id);
    }
    (glyphs, caret)
}

/// The advance width of `text` at pixel height `px`, kerning included,
/// rounded up to whole pixels.
pub fn width(text: &str, px: f32) -> u32 {
    layout(text, px).1.max(0.0).ceil() as u32
}

/// The height of one line of text at pixel height `px` (ascent to
/// descent), rounded up to whole pixels.
pub fn line_height(px: f32) -> u32 {
    font().as_scaled(scale(px)).height().max(0.0).ceil() as u32
}

/// Blends `colour` over the pixel at (x, y) with `coverage` (0 to 1); a
/// pixel outside the image is left alone. The alpha channel goes toward
/// 255 by the coverage, so an opaque pixel stays opaque.
pub(crate) fn blend(image: &mut Rgba, x: i32, y: i32, colour: [u8; 3], coverage: f32) {
    if x < 0 || y < 0 || x as u32 >= image.width || y as u32 >= image.height {
        return;
    }
    let a = if coverage.is_finite() { coverage.clamp(0.0, 1.0) } else { 0.0 };
    if a == 0.0 {
        return;
    }
    let i = (y as usize * image.width as usize + x as usize) * 4;
    let Some(pixel) = image.pixels.get_mut(i..i + 4) else { return };
    for (channel, &c) in pixel.iter_mut().zip(&colour) {
        *channel = (*channel as f32 + (c as f32 - *channel as f32) * a).round() as u8;
    }
    pixel[3] = (pixel[3] as f32 + (255.0 - pixel[3] as f32) * a).round() as u8;
}

/// Draws `text` at pixel height `px` in `colour` with its top-left corner
/// at (x, top): each glyph's coverage is alpha-blended over the picture.
/// Only pixels inside both the picture and the text's box
/// (`[x, x + width) x [top, top + line_height)`) change, so text partly
/// or wholly outside the picture is clipped.
pub fn draw(image: &mut Rgba, x: i32, top: i32, px: f32, colour: [u8; 3], text: &str) {
    let (glyphs, advance) = layout(text, px);
    let right = x as i64 + advance.max(0.0).ceil() as i64;
    let bottom = top as i64 + line_height(px) as i64;
    let visible = right > 0 && bottom > 0 && (x as i64) < image.width as i64 && (top as i64) < image.height as i64;
    if !visible {
        return;
    }
    let font = font();
    let scaled = font.as_scaled(scale(px));
    let baseline = top as f32 + scaled.ascent();
    for (id, caret) in glyphs {
        let glyph = id.with_scale_and_position(scale(px), point(x as f32 + caret, baseline));
        let Some(outline) = font.outline_glyph(glyph) else { continue };
        let bounds = outline.px_bounds();
        let (left, upper) = (bounds.min.x as i64, bounds.min.y as i64);
        outline.draw(|gx, gy, coverage| {
            let (px_x, px_y) = (left + gx as i64, upper + gy as i64);
            let inside = px_x >= x as i64 && px_x < right && px_y >= top as i64 && px_y < bottom;
            if inside {
                if let (Ok(px_x), Ok(px_y)) = (i32::try_from(px_x), i32::try_from(px_y)) {
                    blend(image, px_x, px_y, colour, coverage);
                }
            }
        });
    }
}

/// `text` itself if it fits `max_width` pixels at pixel height `px`, or
/// else its longest end that fits behind a leading "…" (a file name keeps
/// its end); the empty string if not even "…" fits.
pub fn fit(text: &str, px: f32, max_width: u32) -> String {
    if width(text, px) <= max_width {
        return text.to_string();
    }
    // Where each shorter end may start; dropping more never widens it much
    // (only kerning could), so a binary search finds the longest end that
    // fits, and a short walk forward covers a kerning pair.
    let starts: Vec<usize> = text.char_indices().map(|(i, _)| i).skip(1).chain([text.len()]).collect();
    let shortened = |k: usize| format!("{ELLIPSIS}{}", &text[starts[k]..]);
    let first = starts.partition_point(|&i| width(&format!("{ELLIPSIS}{}", &text[i..]), px) > max_width);
    (first..starts.len()).map(shortened).find(|s| width(s, px) <= max_width).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    const WHITE: [u8; 4] = [255, 255, 255, 255];

    /// The pixels that differ between two pictures of the same size.
    fn changed(a: &Rgba, b: &Rgba) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for y in 0..a.height {
            for x in 0..a.width {
                if a.at(x, y) != b.at(x, y) {
                    out.push((x, y));
                }
            }
        }
        out
    }

    #[test]
    fn drawing_stays_in_the_text_box() {
        let blank = Rgba::filled(200, 60, WHITE);
        let mut image = blank.clone();
        let (x, top, px, text) = (13, 17, 16.0, "Ajg|fy, left.vtk");
        draw(&mut image, x, top, px, [0, 0, 0], text);
        let pixels = changed(&blank, &image);
        assert!(!pixels.is_empty());
        let (w, h) = (width(text, px), line_height(px));
        for (px_x, px_y) in pixels {
            assert!(px_x as i32 >= x && px_x < x as u32 + w, "column {px_x} outside [{x}, {})", x as u32 + w);
            assert!(px_y as i32 >= top && px_y < top as u32 + h, "row {px_y} outside [{top}, {})", top as u32 + h);
        }
    }

    #[test]
    fn narrow_letters_are_narrower() {
        assert!(width("Il", 16.0) < width("WW", 16.0));
        assert!(width("WW", 16.0) < width("WW", 32.0));
        assert_eq!(width("", 16.0), 0);
    }

    #[test]
    fn line_height_follows_the_pixel_height() {
        assert!((15..=17).contains(&line_height(16.0)));
        assert!(line_height(9.0) < line_height(16.0));
        assert_eq!(line_height(f32::NAN), 0);
    }

    #[test]
    fn black_on_white_darkens_and_keeps_alpha() {
        let blank = Rgba::filled(80, 30, WHITE);
        let mut image = blank.clone();
        draw(&mut image, 2, 2, 16.0, [0, 0, 0], "Hello");
        let pixels = changed(&blank, &image);
        assert!(pixels.len() > 20);
        let mut darkest = 255;
        for (x, y) in pixels {
            let [r, g, b, a] = image.at(x, y);
            assert!(r < 255 && r == g && g == b);
            assert_eq!(a, 255);
            darkest = darkest.min(r);
        }
        assert!(darkest < 64, "the darkest pixel is {darkest}");
    }

    #[test]
    fn clipping_at_the_edges_does_not_panic() {
        let mut image = Rgba::filled(40, 20, WHITE);
        for (x, top) in [(-10, -8), (30, 12), (-500, 5), (5, 500), (i32::MIN, i32::MIN), (i32::MAX, i32::MAX)] {
            draw(&mut image, x, top, 16.0, [0, 0, 0], "Wide text");
        }
        draw(&mut Rgba::filled(0, 0, WHITE), 0, 0, 16.0, [0, 0, 0], "none");
        draw(&mut image, 0, 0, f32::INFINITY, [0, 0, 0], "huge");
        assert_eq!(image.pixels.len(), 40 * 20 * 4);
        let mut partly = Rgba::filled(40, 20, WHITE);
        draw(&mut partly, -6, -4, 16.0, [0, 0, 0], "Wide");
        assert!(partly != Rgba::filled(40, 20, WHITE), "the visible part is drawn");
    }

    #[test]
    fn fit_shortens_from_the_start() {
        let name = "subject-0042_tractography_left.vtk";
        assert_eq!(fit(name, 16.0, 10_000), name);
        for max in [0, 5, 20, 60, 120, 200] {
            let short = fit(name, 16.0, max);
            assert!(width(&short, 16.0) <= max, "{short:?} is wider than {max}");
            if !short.is_empty() && short != name {
                assert!(short.starts_with('…'));
                assert!(name.ends_with(short.trim_start_matches('…')));
            }
        }
        assert!(fit(name, 16.0, 120).ends_with("left.vtk"));
        assert_eq!(fit("", 16.0, 0), "");
    }
}
