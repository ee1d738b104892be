//! The orientation marker: a small triad in a picture's bottom-left corner
//! that shows where the world's R (+x), A (+y) and S (+z) axes (RAS+)
//! point on screen.
//!
//! Each axis is a line from a common origin along its screen projection,
//! as long as that projection (a full axis is a tenth of the picture's
//! smaller side, at least 20 pixels), with its letter just past the tip.
//! An axis seen almost end-on (projection shorter than 0.15) has no line
//! but a dot at the origin when it points toward the viewer and a ring
//! when it points away, with its letter beside it. Axes farther from the
//! viewer are drawn first, so nearer ones lie on top.

use glam::{Vec2, Vec3};

use crate::image::Rgba;
use crate::text;

/// The axes' letters, in the order x, y, z.
const LETTERS: [&str; 3] = ["R", "A", "S"];

/// Below this projected length an axis is seen end-on: a dot or a ring, no line.
const END_ON: f32 = 0.15;

/// Half the width of an axis's line, in pixels.
const HALF_LINE: f32 = 1.0;

/// The space between an axis's tip and its letter's box, in pixels.
const LETTER_GAP: f32 = 2.0;

/// The marker's geometry in one picture.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    /// The axes' common origin, in pixels (x right, y down).
    pub(crate) origin: Vec2,
    /// The length of a full axis (one whose projection has length 1), in pixels.
    pub(crate) length: f32,
    /// The letters' pixel height.
    pub(crate) letter_px: f32,
    /// From an axis's tip to its letter's centre, in pixels.
    pub(crate) letter_reach: f32,
}

/// The marker's geometry for a `width` x `height` picture: the origin is
/// far enough from the left and bottom edges for a full axis and its
/// letter in any direction.
pub(crate) fn layout(width: u32, height: u32) -> Layout {
    let side = width.min(height) as f32;
    let length = (side / 10.0).max(20.0);
    let letter_px = (side / 30.0).max(10.0);
    let widest = LETTERS.iter().map(|l| text::width(l, letter_px)).max().unwrap_or(0) as f32;
    let letter_reach = LETTER_GAP + 0.5 * widest.hypot(text::line_height(letter_px) as f32);
    let reach = (length + 2.0 * letter_reach).ceil();
    Layout { origin: Vec2::new(reach, height as f32 - reach), length, letter_px, letter_reach }
}

/// The axes' colours where the marker is the legend of --color-by
/// direction: red R (left-right), green A (anterior-posterior), blue S
/// (superior-inferior), a little dark for legibility on white.
pub const DIRECTION_COLOURS: [[u8; 3]; 3] = [[215, 0, 0], [0, 150, 0], [0, 0, 225]];

/// Draws the orientation marker into the bottom-left corner of `image`,
/// each axis (R, A, S) in its `colours`, for a view whose screen right,
/// screen up and toward-the-viewer directions are `right`, `up` and
/// `toward_eye` in world (RAS+) coordinates (the camera's basis). The
/// marker is clipped to the picture.
pub fn draw(image: &mut Rgba, right: Vec3, up: Vec3, toward_eye: Vec3, colours: [[u8; 3]; 3]) {
    let layout = layout(image.width, image.height);
    for axis in far_to_near(toward_eye) {
        draw_axis(image, &layout, axis, right, up, toward_eye, colours[axis]);
    }
}

/// The axes (0 = R, 1 = A, 2 = S), the farthest from the viewer first.
fn far_to_near(toward_eye: Vec3) -> [usize; 3] {
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| toward_eye[a].total_cmp(&toward_eye[b]));
    order
}

/// Draws one axis (0 = R, 1 = A, 2 = S) of the marker: its line and
/// letter, or its dot or ring and letter when it is seen end-on. Axes whose
/// directions are not finite are left out.
pub(crate) fn draw_axis(
    image: &mut Rgba,
    layout: &Layout,
    axis: usize,
    right: Vec3,
    up: Vec3,
    toward_eye: Vec3,
    colour: [u8; 3],
) {
    let Some(letter) = LETTERS.get(axis) else { return };
    // On screen, y up; in the picture, rows go down.
    let screen = Vec2::new(right[axis], -up[axis]).clamp_length_max(1.0);
    if !screen.is_finite() || !toward_eye[axis].is_finite() {
        return;
    }
    let origin = layout.origin;
    if screen.length() < END_ON {
        let radius = 0.35 * layout.letter_px;
        if toward_eye[axis] >= 0.0 {
            paint(image, origin, radius + 1.0, colour, |p| radius + 0.5 - p.distance(origin));
        } else {
            paint(image, origin, radius + 1.0, colour, |p| HALF_LINE + 0.5 - (p.distance(origin) - radius).abs());
        }
        let beside = Vec2::new(-1.0, 1.0).normalize() * (radius + layout.letter_reach);
        draw_letter(image, layout, origin + beside, colour, letter);
        return;
    }
    let tip = origin + screen * layout.length;
    let half = 0.5 * (tip - origin);
    paint(image, origin + half, half.length() + HALF_LINE + 1.0, colour, |p| {
        HALF_LINE + 0.5 - distance_to_segment(p, origin, tip)
    });
    draw_letter(image, layout, tip + screen.normalize() * layout.letter_reach, colour, letter);
}

/// Draws `letter` with its box centred on `centre`.
fn draw_letter(image: &mut Rgba, layout: &Layout, centre: Vec2, colour: [u8; 3], letter: &str) {
    let size = Vec2::new(text::width(letter, layout.letter_px) as f32, text::line_height(layout.letter_px) as f32);
    let corner = (centre - 0.5 * size).round();
    text::draw(image, corner.x as i32, corner.y as i32, layout.letter_px, colour, letter);
}

/// Blends `colour` over the pixels within `reach` of `centre` (a square
/// around it, clipped to the picture) by `coverage` of each pixel's centre.
fn paint(image: &mut Rgba, centre: Vec2, reach: f32, colour: [u8; 3], coverage: impl Fn(Vec2) -> f32) {
    let clip = |v: f32, size: u32| v.clamp(0.0, size as f32) as i32;
    let (x0, x1) = (clip((centre.x - reach).floor(), image.width), clip((centre.x + reach).ceil(), image.width));
    let (y0, y1) = (clip((centre.y - reach).floor(), image.height), clip((centre.y + reach).ceil(), image.height));
    for y in y0..y1 {
        for x in x0..x1 {
            let c = coverage(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            if c > 0.0 {
                text::blend(image, x, y, colour, c);
            }
        }
    }
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + t * ab)
}

#[cfg(test)]
mod tests {
    use glam::{EulerRot, Quat};

    use super::*;

    const WHITE: [u8; 4] = [255, 255, 255, 255];
    const BLACK: [u8; 3] = [0, 0, 0];

    /// Seen from behind the head (the viewer at -y): R to the right, S up, A away.
    const RIGHT: Vec3 = Vec3::X;
    const UP: Vec3 = Vec3::Z;
    const TOWARD: Vec3 = Vec3::NEG_Y;

    /// The pixels of `image` that are no longer white.
    fn changed(image: &Rgba) -> Vec<Vec2> {
        let mut out = Vec::new();
        for y in 0..image.height {
            for x in 0..image.width {
                if image.at(x, y) != WHITE {
                    out.push(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                }
            }
        }
        out
    }

    /// The centroid of the pixels one axis draws alone on a white 600x400 picture.
    fn centroid_of(axis: usize, right: Vec3, up: Vec3, toward: Vec3) -> (Vec2, Layout, Rgba) {
        let mut image = Rgba::filled(600, 400, WHITE);
        let layout = layout(image.width, image.height);
        draw_axis(&mut image, &layout, axis, right, up, toward, BLACK);
        let pixels = changed(&image);
        assert!(!pixels.is_empty(), "axis {axis} draws nothing");
        (pixels.iter().sum::<Vec2>() / pixels.len() as f32, layout, image)
    }

    #[test]
    fn r_points_right_and_s_points_up() {
        let (r, layout, _) = centroid_of(0, RIGHT, UP, TOWARD);
        assert!(r.x > layout.origin.x + 0.5 * layout.length, "R's centroid {r} against the origin {}", layout.origin);
        assert!((r.y - layout.origin.y).abs() < 3.0, "R's centroid {r} against the origin {}", layout.origin);
        let (s, layout, _) = centroid_of(2, RIGHT, UP, TOWARD);
        assert!(s.y < layout.origin.y - 0.5 * layout.length, "S's centroid {s} against the origin {}", layout.origin);
        assert!((s.x - layout.origin.x).abs() < 3.0, "S's centroid {s} against the origin {}", layout.origin);
    }

    #[test]
    fn end_on_axis_is_a_ring_away_and_a_dot_toward() {
        let (_, layout, away) = centroid_of(1, RIGHT, UP, TOWARD);
        let (x, y) = (layout.origin.x as u32, layout.origin.y as u32);
        assert_eq!(away.at(x, y), WHITE, "pointing away, the origin is a ring's hole");
        for p in changed(&away) {
            assert!(p.distance(layout.origin) < 2.0 * layout.length, "{p} is far from the origin");
        }
        // Seen from the front (the viewer at +y): A points toward the viewer.
        let (_, _, toward) = centroid_of(1, Vec3::NEG_X, UP, Vec3::Y);
        assert_ne!(toward.at(x, y), WHITE, "pointing toward the viewer, the origin is a dot");
    }

    #[test]
    fn farther_axes_are_drawn_first() {
        assert_eq!(far_to_near(TOWARD), [1, 0, 2]);
        assert_eq!(far_to_near(Vec3::new(0.5, -0.2, 0.8)), [1, 0, 2]);
        assert_eq!(far_to_near(Vec3::new(0.9, 0.1, -0.4)), [2, 1, 0]);
    }

    #[test]
    fn the_marker_stays_in_the_bottom_left_quarter() {
        for (w, h) in [(600, 400), (400, 700), (1380, 900)] {
            for step in 0..64 {
                let angles = (step as f32 * 0.7, step as f32 * 1.3, step as f32 * 0.37);
                let view = Quat::from_euler(EulerRot::ZXY, angles.0, angles.1, angles.2);
                let mut image = Rgba::filled(w, h, WHITE);
                draw(&mut image, view * Vec3::X, view * Vec3::Y, view * Vec3::Z, [BLACK; 3]);
                let pixels = changed(&image);
                assert!(!pixels.is_empty());
                for p in pixels {
                    assert!(p.x < w as f32 / 2.0 && p.y > h as f32 / 2.0, "{p} is outside the quarter of {w}x{h}");
                }
            }
        }
    }

    #[test]
    fn small_or_odd_pictures_are_clipped_not_a_panic() {
        for (w, h) in [(0, 0), (1, 1), (7, 3), (3, 200), (40, 30), (100, 100)] {
            let mut image = Rgba::filled(w, h, WHITE);
            draw(&mut image, RIGHT, UP, TOWARD, [BLACK; 3]);
            draw(&mut image, Vec3::splat(f32::NAN), Vec3::splat(f32::INFINITY), Vec3::ZERO, [BLACK; 3]);
            draw(&mut image, Vec3::splat(50.0), Vec3::splat(-50.0), Vec3::ONE, [BLACK; 3]);
            assert_eq!(image.pixels.len(), w as usize * h as usize * 4);
            assert!(image.pixels.chunks(4).all(|p| p[3] == 255), "the picture stays opaque");
        }
    }
}
