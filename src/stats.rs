//! What a picture achieves of the thesis's aim (its 5.2), measured from the
//! final image and the G-buffer of the front-most fibers: whether strokes
//! follow the fibers, how much of the drawing is outline, whether SSAO left
//! isolated dark pixels, how far apart the levels' tones are, and the
//! strokes' width and length.

/// The window of the structure tensor: a Gaussian of this many pixels.
const TENSOR_SIGMA: f32 = 1.5;
/// A stroke's orientation agrees with its fiber within this many degrees.
pub const AGREEMENT_DEGREES: f32 = 20.0;
/// A pixel's colour is a level's (an outline) within this much per channel.
const OUTLINE_TOLERANCE: f32 = 1.5 / 255.0;
/// A drawn pixel is a stroke where, fitted as a + b * (its level's colour),
/// b exceeds this times a: strokes are 0.5 grey + 0.5 colour (b / a at
/// least 1.3 for greys up to 0.75), the rest of a tube white, or washed
/// with the pencil style's 40 % of the colour (b / a 0.67; a wash above
/// 44 % would count as strokes), times the occlusion.
const STROKE_COLOUR_RATIO: f32 = 0.8;
/// With grey levels, a stroke is darker than the paper around it
/// (`grey_paper`, within this many pixels) by at least this ratio: mono's
/// strokes are at most 0.95 of their wash.
const GREY_PAPER_RADIUS: isize = 3;
const GREY_STROKE_RATIO: f32 = 0.95;
/// An isolated dark pixel is darker than each of its 8 neighbours by this.
const ISOLATED_DARKER: f32 = 0.2;

/// What `picture` reads: the final image and, for the same view, the
/// G-buffer of the front-most fibers of every level (a fused geometry pass).
pub struct Picture<'a> {
    pub width: usize,
    pub height: usize,
    /// The final image, RGBA8 display values.
    pub rgba: &'a [u8],
    /// G-buffer 0: grey (rgb), linear depth (w, 1 where no fiber).
    pub gbuffer0: &'a [[f32; 4]],
    /// G-buffer 1: screen direction (xy), window depth (z), level (w).
    pub gbuffer1: &'a [[f32; 4]],
    /// What G-buffer 1's xy are multiplied by to be pixels: (w/2, h/2) for
    /// the thesis's NDC directions, (1, 1) for pixel directions.
    pub direction_to_pixels: [f32; 2],
    /// Each level's colour, as the sweep draws it.
    pub level_colors: &'a [[f32; 3]],
    /// --color-by direction: each fiber pixel's colour is its direction's,
    /// which G-buffer 0 keeps in g and b; outlines are graphite.
    pub direction_colors: bool,
}

/// A distribution: median and the 10th and 90th percentiles.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Spread {
    pub p10: f32,
    pub median: f32,
    pub p90: f32,
}

impl Spread {
    fn of(mut v: Vec<f32>) -> Spread {
        if v.is_empty() {
            return Spread::default();
        }
        v.sort_by(f32::total_cmp);
        let at = |q: f32| v[((v.len() - 1) as f32 * q).round() as usize];
        Spread { p10: at(0.1), median: at(0.5), p90: at(0.9) }
    }
}

/// One level's share of the picture.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LevelStats {
    /// Pixels where this level's fibers are in front.
    pub pixels: usize,
    /// Their mean colour in the final image, CIE L*a*b* (D65).
    pub mean_lab: [f32; 3],
}

/// Isolated dark pixels by their 3x3: with an outline pixel in it, else
/// with pixels of another level (in the G-buffer of the front-most fibers),
/// else all of one level.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct IsolatedKinds {
    pub beside_an_outline: usize,
    pub at_a_level_boundary: usize,
    pub within_one_level: usize,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Stats {
    pub width: usize,
    pub height: usize,
    /// Pixels of the final image that a fiber or an outline covers.
    pub drawn_pixels: usize,
    /// Drawn pixels in a level's flat colour.
    pub outline_pixels: usize,
    /// outline_pixels / drawn_pixels.
    pub outline_share: f32,
    /// Drawn, non-outline pixels of a stroke (grey blended with a colour).
    pub stroke_pixels: usize,
    /// Stroke pixels whose luminance orientation (structure tensor,
    /// Gaussian window of `TENSOR_SIGMA` px) is within `AGREEMENT_DEGREES`
    /// of their fiber's screen direction; a stroke pixel in a flat patch has
    /// no orientation and does not agree.
    pub orientation_agreement: f32,
    /// Pixels darker by 0.2 than each of their 8 neighbours, all 9 on fibers.
    pub isolated_dark_pixels: usize,
    /// The same pixels sorted by what their 3x3 holds.
    pub isolated_dark_kinds: IsolatedKinds,
    pub levels: Vec<LevelStats>,
    /// The smallest CIEDE2000 distance between two levels' mean colours
    /// (levels with pixels; none with fewer than two).
    pub min_level_distance: Option<f32>,
    /// Stroke pixels' run across their fiber's direction, in pixels.
    pub stroke_width: Spread,
    /// Stroke pixels' run along their fiber's direction, in pixels.
    pub stroke_length: Spread,
}

impl Stats {
    /// The figures in a line: "stats: 80.1 % of 1234 stroke pixels along ...".
    pub fn summary(&self) -> String {
        format!(
            "stats: {:.1} % of {} stroke pixels along their fiber, outline {:.1} % of {} drawn pixels, {} isolated dark pixels ({} beside an outline, {} at a level boundary), level colour distance {}, stroke width {:.1} px and length {:.1} px (medians)",
            100.0 * self.orientation_agreement,
            self.stroke_pixels,
            100.0 * self.outline_share,
            self.drawn_pixels,
            self.isolated_dark_pixels,
            self.isolated_dark_kinds.beside_an_outline,
            self.isolated_dark_kinds.at_a_level_boundary,
            self.min_level_distance.map_or("-".into(), |d| format!("{d:.1}")),
            self.stroke_width.median,
            self.stroke_length.median,
        )
    }
}

/// Measures the final image `rgba` that `renderer` just drew of `scene`:
/// the G-buffer of the front-most fibers comes from one more frame in fused
/// mode (thesis mode's G-buffer holds the last level only).
pub fn measure(
    renderer: &mut crate::frame::Renderer,
    scene: &crate::scene::Scene,
    camera: &crate::camera::Camera,
    settings: &crate::settings::Settings,
    rgba: &[u8],
) -> crate::Result<Stats> {
    use crate::frame::targets::Target;
    use crate::settings::{Mode, Settings};
    if settings.mode != Mode::Fused {
        renderer.render(scene, camera, &Settings { mode: Mode::Fused, ..settings.clone() })?;
    }
    let (g0, g1) = (renderer.read_f32(Target::GBuffer0)?, renderer.read_f32(Target::GBuffer1)?);
    let extent = renderer.extent().expect("resized before rendering");
    let (w, h) = (extent.width as usize, extent.height as usize);
    let direction_to_pixels = if settings.pixel_directions { [1.0, 1.0] } else { [w as f32 * 0.5, h as f32 * 0.5] };
    let colors: Vec<[f32; 3]> = scene.levels.iter().map(|l| l.color).collect();
    Ok(picture(&Picture {
        width: w,
        height: h,
        rgba,
        gbuffer0: &g0,
        gbuffer1: &g1,
        direction_to_pixels,
        level_colors: &colors,
        direction_colors: settings.color_by == crate::settings::ColorBy::Direction,
    }))
}

fn luminance(p: &[u8]) -> f32 {
    (0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32) / 255.0
}

fn rgb(p: &[u8]) -> [f32; 3] {
    [p[0] as f32 / 255.0, p[1] as f32 / 255.0, p[2] as f32 / 255.0]
}

/// Measures `pic`.
pub fn picture(pic: &Picture) -> Stats {
    let (w, h) = (pic.width, pic.height);
    let n = w * h;
    assert!(pic.rgba.len() == n * 4 && pic.gbuffer0.len() == n && pic.gbuffer1.len() == n);
    let covered: Vec<bool> = pic.gbuffer0.iter().map(|t| t[3] < 1.0).collect();
    let graphite = [[crate::shaders::interface::GRAPHITE; 3]];
    let outline_colors = if pic.direction_colors { &graphite[..] } else { pic.level_colors };
    let outline: Vec<bool> = (0..n)
        .map(|i| {
            let c = rgb(&pic.rgba[i * 4..]);
            outline_colors.iter().any(|l| (0..3).all(|k| (c[k] - l[k]).abs() <= OUTLINE_TOLERANCE))
        })
        .collect();
    let paper = grey_paper(pic, &covered, &outline);
    let stroke: Vec<bool> = (0..n)
        .map(|i| {
            let level = pic.gbuffer1[i][3].round() as usize;
            let color = match pic.direction_colors {
                true => pic.level_colors.get(level).map(|_| direction_color(pic.gbuffer0[i])),
                false => pic.level_colors.get(level).copied(),
            };
            match (color, &paper) {
                (Some(_), Some(paper)) if covered[i] && !outline[i] && paper[i] > 0.0 => {
                    luminance(&pic.rgba[i * 4..]) < GREY_STROKE_RATIO * paper[i]
                }
                (Some(c), _) if covered[i] && !outline[i] => is_stroke(rgb(&pic.rgba[i * 4..]), c),
                _ => false,
            }
        })
        .collect();
    let drawn = (0..n).filter(|&i| covered[i] || outline[i]).count();
    let outlines = outline.iter().filter(|&&o| o).count();
    let strokes = stroke.iter().filter(|&&s| s).count();

    let (agree, widths, lengths) = along_their_fibers(pic, &stroke);

    let levels = level_means(pic, &covered);
    let isolated = isolated_dark_at(pic.rgba, pic.gbuffer0, w, h);
    let kinds = isolated_kinds(pic, &outline, &isolated);
    let min_level_distance = least_distance(&levels);

    Stats {
        width: w,
        height: h,
        drawn_pixels: drawn,
        outline_pixels: outlines,
        outline_share: if drawn > 0 { outlines as f32 / drawn as f32 } else { 0.0 },
        stroke_pixels: strokes,
        orientation_agreement: if strokes > 0 { agree as f32 / strokes as f32 } else { 0.0 },
        isolated_dark_pixels: isolated.len(),
        isolated_dark_kinds: kinds,
        levels,
        min_level_distance,
        stroke_width: Spread::of(widths),
        stroke_length: Spread::of(lengths),
    }
}

/// Of the stroke pixels: how many run along their fiber (structure
/// tensor), and each one's stroke width and length in pixels.
fn along_their_fibers(pic: &Picture, stroke: &[bool]) -> (usize, Vec<f32>, Vec<f32>) {
    let (w, h, n) = (pic.width, pic.height, pic.width * pic.height);
    // The fiber's direction in pixels; None where it has none.
    let direction = |i: usize| {
        let d = pic.gbuffer1[i];
        let (x, y) = (d[0] * pic.direction_to_pixels[0], d[1] * pic.direction_to_pixels[1]);
        let len = (x * x + y * y).sqrt();
        (len > 1e-6).then(|| (x / len, y / len))
    };

    let tensor = structure_tensor(pic.rgba, w, h);
    let mut agree = 0;
    let (mut widths, mut lengths) = (Vec::new(), Vec::new());
    for i in (0..n).filter(|&i| stroke[i]) {
        let Some((dx, dy)) = direction(i) else { continue };
        let [jxx, jxy, jyy] = tensor[i];
        let energy = jxx + jyy;
        let lambda_gap = ((jxx - jyy).powi(2) + 4.0 * jxy * jxy).sqrt();
        // Coherent enough to have an orientation: the gradient mostly one way.
        if energy > 1e-4 && lambda_gap > 0.3 * energy {
            // The gradient's orientation; the stroke runs across it.
            let gradient = 0.5 * (2.0 * jxy).atan2(jxx - jyy);
            let along = gradient + std::f32::consts::FRAC_PI_2;
            let fiber = dy.atan2(dx);
            let mut diff = (along - fiber).rem_euclid(std::f32::consts::PI);
            diff = diff.min(std::f32::consts::PI - diff);
            agree += (diff.to_degrees() <= AGREEMENT_DEGREES) as usize;
        }
        let (x, y) = ((i % w) as f32, (i / w) as f32);
        lengths.push(run(stroke, w, h, x, y, dx, dy));
        widths.push(run(stroke, w, h, x, y, -dy, dx));
    }
    (agree, widths, lengths)
}

/// Each level's covered pixels and their mean CIELAB colour.
fn level_means(pic: &Picture, covered: &[bool]) -> Vec<LevelStats> {
    let n = pic.width * pic.height;
    let mut levels: Vec<LevelStats> =
        pic.level_colors.iter().map(|_| LevelStats { pixels: 0, mean_lab: [0.0; 3] }).collect();
    let mut sums = vec![[0.0f64; 3]; levels.len()];
    for i in (0..n).filter(|&i| covered[i]) {
        let level = pic.gbuffer1[i][3].round() as usize;
        if let Some(l) = levels.get_mut(level) {
            l.pixels += 1;
            let lab = lab(rgb(&pic.rgba[i * 4..]));
            for k in 0..3 {
                sums[level][k] += lab[k] as f64;
            }
        }
    }
    for (l, s) in levels.iter_mut().zip(&sums) {
        if l.pixels > 0 {
            l.mean_lab = s.map(|v| (v / l.pixels as f64) as f32);
        }
    }
    levels
}

/// Where the isolated dark pixels are: beside an outline, at a level
/// boundary or within one level.
fn isolated_kinds(pic: &Picture, outline: &[bool], isolated: &[usize]) -> IsolatedKinds {
    let w = pic.width;
    let mut kinds = IsolatedKinds::default();
    for &i in isolated {
        let around = || (0..9).map(move |k| i + k % 3 + (k / 3) * w - 1 - w);
        let level = |j: usize| pic.gbuffer1[j][3];
        if around().any(|j| outline[j]) {
            kinds.beside_an_outline += 1;
        } else if around().any(|j| level(j) != level(i)) {
            kinds.at_a_level_boundary += 1;
        } else {
            kinds.within_one_level += 1;
        }
    }
    kinds
}

/// The least CIEDE2000 distance between two shown levels' mean colours.
fn least_distance(levels: &[LevelStats]) -> Option<f32> {
    let shown: Vec<&LevelStats> = levels.iter().filter(|l| l.pixels > 0).collect();
    let mut min_level_distance: Option<f32> = None;
    for (a, la) in shown.iter().enumerate() {
        for lb in &shown[a + 1..] {
            let d = ciede2000(la.mean_lab, lb.mean_lab);
            min_level_distance = Some(min_level_distance.map_or(d, |m| m.min(d)));
        }
    }
    min_level_distance
}

/// The colour --color-by direction gives a fiber pixel whose G-buffer 0
/// is `texel` (its direction's absolute x and y in g and b).
pub fn direction_color(texel: [f32; 4]) -> [f32; 3] {
    let (x, y) = (texel[1], texel[2]);
    [x, y, (1.0 - x * x - y * y).max(0.0).sqrt()]
}

/// Where levels are grey (--palette mono), SSAO's shade and a stroke
/// cannot be told apart by colour: per pixel of a grey level, the paper
/// around it, the lightest luminance of its level's covered pixels within
/// `GREY_PAPER_RADIUS` (0 where a pixel's level is not grey); None where
/// no level is grey.
fn grey_paper(pic: &Picture, covered: &[bool], outline: &[bool]) -> Option<Vec<f32>> {
    let grey = |c: &[f32; 3]| (c[0] - c[1]).abs() < 1e-3 && (c[1] - c[2]).abs() < 1e-3;
    if pic.direction_colors || !pic.level_colors.iter().any(grey) {
        return None;
    }
    let (w, h, r) = (pic.width as isize, pic.height as isize, GREY_PAPER_RADIUS);
    let level = |i: usize| pic.gbuffer1[i][3].round() as usize;
    let lum: Vec<f32> = pic.rgba.chunks_exact(4).map(luminance).collect();
    let paper = (0..pic.width * pic.height).map(|i| {
        if !covered[i] || !pic.level_colors.get(level(i)).is_some_and(grey) {
            return 0.0;
        }
        let (x, y) = ((i % pic.width) as isize, (i / pic.width) as isize);
        let around = (-r..=r).flat_map(|dy| (-r..=r).map(move |dx| (x + dx, y + dy)));
        let inside = around.filter(|&(u, v)| u >= 0 && v >= 0 && u < w && v < h).map(|(u, v)| (v * w + u) as usize);
        inside.filter(|&j| covered[j] && !outline[j] && level(j) == level(i)).map(|j| lum[j]).fold(0.0, f32::max)
    });
    Some(paper.collect())
}

/// Whether `p` is a stroke of a level of colour `c`: the least-squares fit
/// p = a + b c over the three channels has b above `STROKE_COLOUR_RATIO` a
/// (a grey `c` has no such fit: `grey_paper`).
fn is_stroke(p: [f32; 3], c: [f32; 3]) -> bool {
    let mean = |v: [f32; 3]| (v[0] + v[1] + v[2]) / 3.0;
    let (mp, mc) = (mean(p), mean(c));
    let var: f32 = c.iter().map(|x| (x - mc).powi(2)).sum();
    if var < 1e-3 {
        return false;
    }
    let b = (0..3).map(|k| (p[k] - mp) * (c[k] - mc)).sum::<f32>() / var;
    let a = mp - b * mc;
    b > 0.0 && b > STROKE_COLOUR_RATIO * a
}

/// The length of the run of `mask` pixels through (x, y) along (dx, dy),
/// both ways, in pixels (at most 64 each way).
fn run(mask: &[bool], w: usize, h: usize, x: f32, y: f32, dx: f32, dy: f32) -> f32 {
    let inside = |t: f32| {
        let (px, py) = ((x + 0.5 + dx * t).floor(), (y + 0.5 + dy * t).floor());
        px >= 0.0 && py >= 0.0 && (px as usize) < w && (py as usize) < h && mask[py as usize * w + px as usize]
    };
    let steps = |sign: f32| (1..=64).take_while(|&k| inside(sign * k as f32)).count() as f32;
    1.0 + steps(1.0) + steps(-1.0)
}

/// Per pixel (Jxx, Jxy, Jyy) of the luminance's gradients (central
/// differences), smoothed by a separable Gaussian of `TENSOR_SIGMA`.
fn structure_tensor(rgba: &[u8], w: usize, h: usize) -> Vec<[f32; 3]> {
    let lum: Vec<f32> = rgba.chunks_exact(4).map(luminance).collect();
    let at = |x: isize, y: isize| lum[y.clamp(0, h as isize - 1) as usize * w + x.clamp(0, w as isize - 1) as usize];
    let mut j = vec![[0.0f32; 3]; w * h];
    for y in 0..h as isize {
        for x in 0..w as isize {
            let gx = 0.5 * (at(x + 1, y) - at(x - 1, y));
            let gy = 0.5 * (at(x, y + 1) - at(x, y - 1));
            j[y as usize * w + x as usize] = [gx * gx, gx * gy, gy * gy];
        }
    }
    let radius = (3.0 * TENSOR_SIGMA).ceil() as isize;
    let kernel: Vec<f32> =
        (-radius..=radius).map(|k| (-(k * k) as f32 / (2.0 * TENSOR_SIGMA * TENSOR_SIGMA)).exp()).collect();
    let total: f32 = kernel.iter().sum();
    let blur = |src: &[[f32; 3]], horizontal: bool| {
        let mut out = vec![[0.0f32; 3]; w * h];
        for y in 0..h as isize {
            for x in 0..w as isize {
                let mut s = [0.0f32; 3];
                for (k, weight) in (-radius..=radius).zip(&kernel) {
                    let (sx, sy) = if horizontal { (x + k, y) } else { (x, y + k) };
                    let (sx, sy) = (sx.clamp(0, w as isize - 1) as usize, sy.clamp(0, h as isize - 1) as usize);
                    let v = src[sy * w + sx];
                    for c in 0..3 {
                        s[c] += weight * v[c];
                    }
                }
                out[y as usize * w + x as usize] = s.map(|v| v / total);
            }
        }
        out
    };
    blur(&blur(&j, true), false)
}

/// Pixels of the final image darker by `ISOLATED_DARKER` than each of their
/// 8 neighbours, all 9 on fibers: what SSAO makes of cracks between
/// segments.
pub fn isolated_dark(rgba: &[u8], gbuffer0: &[[f32; 4]], w: usize, h: usize) -> usize {
    isolated_dark_at(rgba, gbuffer0, w, h).len()
}

/// Where `isolated_dark`'s pixels are (indices, row by row).
fn isolated_dark_at(rgba: &[u8], gbuffer0: &[[f32; 4]], w: usize, h: usize) -> Vec<usize> {
    let lum = |x: usize, y: usize| {
        let p = &rgba[(y * w + x) * 4..];
        (p[0] as f32 + p[1] as f32 + p[2] as f32) / 765.0
    };
    let mut at = Vec::new();
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let around = (0..9).map(|k| (x + k % 3 - 1, y + k / 3 - 1));
            let inside = around.clone().all(|(a, b)| gbuffer0[b * w + a][3] < 1.0);
            let darker = around.filter(|&p| p != (x, y)).all(|(a, b)| lum(a, b) > lum(x, y) + ISOLATED_DARKER);
            if inside && darker {
                at.push(y * w + x);
            }
        }
    }
    at
}

/// sRGB display values in 0..1 to CIE L*a*b* (D65 white).
pub fn lab(c: [f32; 3]) -> [f32; 3] {
    let linear = c.map(|v| if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) });
    let [r, g, b] = linear;
    let x = (0.4124 * r + 0.3576 * g + 0.1805 * b) / 0.95047;
    let y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    let z = (0.0193 * r + 0.1192 * g + 0.9505 * b) / 1.08883;
    let f = |t: f32| if t > 216.0 / 24389.0 { t.cbrt() } else { (24389.0 / 27.0 * t + 16.0) / 116.0 };
    let (fx, fy, fz) = (f(x), f(y), f(z));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The CIEDE2000 colour difference (Sharma, Wu and Dalal's formulation).
pub fn ciede2000(a: [f32; 3], b: [f32; 3]) -> f32 {
    let (a, b) = (a.map(f64::from), b.map(f64::from));
    let c1 = a[1].hypot(a[2]);
    let c2 = b[1].hypot(b[2]);
    let c_mean = 0.5 * (c1 + c2);
    let g = 0.5 * (1.0 - (c_mean.powi(7) / (c_mean.powi(7) + 25f64.powi(7))).sqrt());
    let (a1, a2) = (a[1] * (1.0 + g), b[1] * (1.0 + g));
    let (c1, c2) = (a1.hypot(a[2]), a2.hypot(b[2]));
    let hue = |x: f64, y: f64| if x == 0.0 && y == 0.0 { 0.0 } else { y.atan2(x).to_degrees().rem_euclid(360.0) };
    let (h1, h2) = (hue(a1, a[2]), hue(a2, b[2]));
    let dl = b[0] - a[0];
    let dc = c2 - c1;
    let dh = if c1 * c2 == 0.0 {
        0.0
    } else if (h2 - h1).abs() <= 180.0 {
        h2 - h1
    } else if h2 - h1 > 180.0 {
        h2 - h1 - 360.0
    } else {
        h2 - h1 + 360.0
    };
    let dh_big = 2.0 * (c1 * c2).sqrt() * (dh.to_radians() / 2.0).sin();
    let l_mean = 0.5 * (a[0] + b[0]);
    let c_mean = 0.5 * (c1 + c2);
    let h_mean = if c1 * c2 == 0.0 {
        h1 + h2
    } else if (h1 - h2).abs() <= 180.0 {
        0.5 * (h1 + h2)
    } else if h1 + h2 < 360.0 {
        0.5 * (h1 + h2 + 360.0)
    } else {
        0.5 * (h1 + h2 - 360.0)
    };
    let t = 1.0 - 0.17 * (h_mean - 30.0).to_radians().cos()
        + 0.24 * (2.0 * h_mean).to_radians().cos()
        + 0.32 * (3.0 * h_mean + 6.0).to_radians().cos()
        - 0.20 * (4.0 * h_mean - 63.0).to_radians().cos();
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let rc = 2.0 * (c_mean.powi(7) / (c_mean.powi(7) + 25f64.powi(7))).sqrt();
    let sl = 1.0 + 0.015 * (l_mean - 50.0).powi(2) / (20.0 + (l_mean - 50.0).powi(2)).sqrt();
    let sc = 1.0 + 0.045 * c_mean;
    let sh = 1.0 + 0.015 * c_mean * t;
    let rt = -(2.0 * d_theta).to_radians().sin() * rc;
    let (l, c, hh) = (dl / sl, dc / sc, dh_big / sh);
    (l * l + c * c + hh * hh + rt * c * hh).sqrt() as f32
}

#[cfg(test)]
mod tests;
