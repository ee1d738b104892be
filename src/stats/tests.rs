//! stats' unit tests.

use super::*;

/// Sharma, Wu and Dalal's published test pairs (Table 1 of their
/// CIEDE2000 paper), to four decimals.
#[test]
fn ciede2000_matches_the_published_pairs() {
    let pairs = [
        ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
        ([50.0, -1.0, 2.0], [50.0, 0.0, 0.0], 2.3669),
        ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
        ([50.0, 2.5, 0.0], [50.0, 3.2592, 0.3350], 1.0),
        ([60.2574, -34.0099, 36.2677], [60.4626, -34.1751, 39.4387], 1.2644),
        ([22.7233, 20.0904, -46.6940], [23.0331, 14.9730, -42.5619], 2.0373),
        ([2.0776, 0.0795, -1.1350], [0.9033, -0.0636, -0.5514], 0.9082),
    ];
    for (a, b, want) in pairs {
        let got = ciede2000(a, b);
        assert!((got - want).abs() < 1e-3, "{a:?} {b:?}: {got} against {want}");
        assert!((ciede2000(b, a) - want).abs() < 1e-3);
    }
}

#[test]
fn lab_of_white_black_and_red() {
    let close = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 0.05);
    assert!(close(lab([1.0; 3]), [100.0, 0.0, 0.0]), "{:?}", lab([1.0; 3]));
    assert!(close(lab([0.0; 3]), [0.0, 0.0, 0.0]));
    assert!(close(lab([1.0, 0.0, 0.0]), [53.24, 80.09, 67.20]), "{:?}", lab([1.0, 0.0, 0.0]));
}

/// A picture of stripes in one colour on white over one fiber running
/// at `fiber` degrees: the stripes run at `stripes` degrees.
fn stripes(stripes: f32, fiber: f32) -> Stats {
    let (w, h) = (64, 64);
    let colour = [0.2, 0.4, 0.9];
    let (sx, sy) = (stripes.to_radians().cos(), stripes.to_radians().sin());
    let mut rgba = vec![255u8; w * h * 4];
    for y in 0..h {
        for x in 0..w {
            // Distance across the stripes; a 2-pixel stripe every 6.
            let across = -(x as f32) * sy + y as f32 * sx;
            if across.rem_euclid(6.0) < 2.0 {
                let p = &mut rgba[(y * w + x) * 4..];
                for k in 0..3 {
                    p[k] = ((0.5 * 0.3 + 0.5 * colour[k]) * 255.0) as u8;
                }
            }
        }
    }
    let g0 = vec![[1.0, 1.0, 1.0, 0.5]; w * h];
    let (fx, fy) = (fiber.to_radians().cos(), fiber.to_radians().sin());
    let g1 = vec![[fx, fy, 0.5, 0.0]; w * h];
    picture(&Picture {
        width: w,
        height: h,
        rgba: &rgba,
        gbuffer0: &g0,
        gbuffer1: &g1,
        direction_to_pixels: [1.0, 1.0],
        level_colors: &[colour],
        direction_colors: false,
    })
}

#[test]
fn isolated_dark_pixels_are_sorted_by_what_is_around_them() {
    // A light grey field of level 0 on fibers, with three dark pixels:
    // one beside an outline pixel, one beside level 1's pixels, one alone.
    let (w, h) = (24, 8);
    let colours = [[0.2, 0.4, 0.9], [0.9, 0.3, 0.2]];
    let mut rgba = vec![200u8; w * h * 4];
    let mut g1 = vec![[1.0, 0.0, 0.5, 0.0]; w * h];
    let set = |rgba: &mut Vec<u8>, x: usize, y: usize, c: [f32; 3]| {
        let p = &mut rgba[(y * w + x) * 4..];
        for k in 0..3 {
            p[k] = (c[k] * 255.0).round() as u8;
        }
    };
    for (x, y) in [(4, 4), (12, 4), (20, 4)] {
        set(&mut rgba, x, y, [0.1, 0.1, 0.1]);
    }
    // The outline: level 0's flat colour, lighter than the dark pixel by more than 0.2.
    set(&mut rgba, 5, 3, colours[0]);
    for y in 3..6 {
        g1[y * w + 13][3] = 1.0;
    }
    let g0 = vec![[1.0, 1.0, 1.0, 0.5]; w * h];
    let stats = picture(&Picture {
        width: w,
        height: h,
        rgba: &rgba,
        gbuffer0: &g0,
        gbuffer1: &g1,
        direction_to_pixels: [1.0, 1.0],
        level_colors: &colours,
        direction_colors: false,
    });
    assert_eq!(stats.isolated_dark_pixels, 3);
    let kinds = IsolatedKinds { beside_an_outline: 1, at_a_level_boundary: 1, within_one_level: 1 };
    assert_eq!(stats.isolated_dark_kinds, kinds);
}

#[test]
fn strokes_along_the_fiber_agree_and_across_it_do_not() {
    let along = stripes(30.0, 30.0);
    assert!(along.stroke_pixels > 1000, "{along:?}");
    assert!(along.orientation_agreement > 0.9, "{}", along.orientation_agreement);
    // The same stripes read the other way round (orientation, not sign).
    assert!(stripes(30.0, 210.0).orientation_agreement > 0.9);
    assert!(stripes(30.0, 120.0).orientation_agreement < 0.1);
    // Stripes 2 px wide: the run across them is about 2 px (more where
    // the slanted raster joins them), the run along them long.
    assert!((1.0..=3.5).contains(&along.stroke_width.median), "{:?}", along.stroke_width);
    assert!(along.stroke_length.median > 20.0, "{:?}", along.stroke_length);
    assert_eq!(along.outline_pixels, 0);
    assert_eq!(along.isolated_dark_pixels, 0);
}
