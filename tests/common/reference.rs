//! A plain-Rust implementation of pass 2 (neighbourhood_pass.glsl, thesis
//! and fused mode) and pass 3 (sweep_pass.glsl, thesis mode), line for
//! line, run on G-buffers read back from the GPU.

use fiberpencil::passes::neighbourhood::NeighbourhoodParams;
use fiberpencil::passes::sweep::{SweepCommon, SweepParams};
use fiberpencil::shaders::interface::rule;

pub struct Texels<'a> {
    pub width: usize,
    pub height: usize,
    pub texels: &'a [[f32; 4]],
}

impl Texels<'_> {
    /// `texture()` with a nearest, clamp-to-edge sampler.
    fn texture(&self, u: f32, v: f32) -> [f32; 4] {
        let x = ((u * self.width as f32).floor() as i64).clamp(0, self.width as i64 - 1) as usize;
        let y = ((v * self.height as f32).floor() as i64).clamp(0, self.height as i64 - 1) as usize;
        self.texels[y * self.width + x]
    }
}

fn normalize_or_zero(x: f32, y: f32) -> [f32; 2] {
    let len2 = x * x + y * y;
    if len2 > 0.0 {
        let l = len2.sqrt();
        [x / l, y / l]
    } else {
        [0.0, 0.0]
    }
}

/// What pass 2 reads of one pixel (neighbourhood_pass.glsl's `Pixel`).
struct Pixel {
    direction: [f32; 2],
    window_depth: f32,
    level: f32,
    depth: f32,
    occluder: f32,
}

/// Pass 2 for every pixel, as neighbourhood_pass.glsl in thesis mode or
/// (`fused`) over one G-buffer of every level: (mean direction xy, depth or
/// -outline depth, AO), in fused mode an outline's level in x.
pub fn neighbourhood(
    depth_tex: &Texels,
    direction_tex: &Texels,
    p: &NeighbourhoodParams,
    fused: bool,
) -> Vec<[f32; 4]> {
    let (w, h) = (p.screen_width, p.screen_height);
    let k = p.kernel_size;
    let (slice_grey, slice_level) =
        (fiberpencil::shaders::interface::SLICE_GREY, fiberpencil::shaders::interface::SLICE_LEVEL);
    // The fragment entry point's `neighbour`: G-buffer 0 is its own occluder (no --ssao global here).
    let neighbour = |fx: f32, fy: f32| {
        let (u, v) = (fx / w, fy / h);
        let (g0, g1) = (depth_tex.texture(u, v), direction_tex.texture(u, v));
        let occluder = if g0[0] >= slice_grey { 1.0 } else { g0[3] };
        Pixel { direction: [g1[0], g1[1]], window_depth: g1[2], level: g1[3], depth: g0[3], occluder }
    };
    let mut out = Vec::with_capacity(depth_tex.texels.len());
    for py in 0..depth_tex.height {
        for px in 0..depth_tex.width {
            let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
            let current = neighbour(fx, fy);
            let mut aux = current.direction;
            let (mut outline_depth, mut outline_level) = (1.0f32, -1.0f32);
            let mut ao = 0.0f32;
            let num_sum = ((2 * k + 1) * (2 * k + 1) - 1) as f32;
            // A background pixel looks at the outline's radius alone.
            let reach = if current.depth >= 1.0 { p.outline_size.min(k) } else { k };
            for i in -reach..=reach {
                for j in -reach..=reach {
                    let n = neighbour(fx + i as f32, fy + j as f32);
                    if (!fused || n.level == current.level) && (current.depth - n.depth).abs() < p.depth_threshold {
                        let d = n.direction;
                        let flip =
                            p.align_directions == 1 && d[0] * current.direction[0] + d[1] * current.direction[1] < 0.0;
                        let sign = if flip { -1.0 } else { 1.0 };
                        aux[0] += sign * d[0];
                        aux[1] += sign * d[1];
                    }
                    let jump = current.depth - n.depth;
                    let other_level = fused && p.level_outlines == 1 && n.level != current.level && jump > 0.0;
                    if ((i * i + j * j) as f32).sqrt() <= p.outline_size as f32
                        && n.level != slice_level
                        && (jump > p.outline_depth_threshold || other_level)
                        && n.window_depth < outline_depth
                    {
                        (outline_depth, outline_level) = (n.window_depth, n.level);
                    }
                    if i != 0 || j != 0 {
                        let mut diff = (current.depth - n.occluder).max(0.0) - p.ssao_depth_threshold;
                        if diff >= 0.0 {
                            if diff <= p.ssao_min_depth_distance {
                                ao += (p.ssao_min_depth_distance - diff) / p.ssao_min_depth_distance;
                            } else {
                                diff -= p.ssao_min_depth_distance;
                                ao += 1.0
                                    - (p.ssao_max_depth_distance - diff.min(p.ssao_max_depth_distance))
                                        / p.ssao_max_depth_distance;
                            }
                        } else {
                            ao += 1.0;
                        }
                    }
                }
            }
            let [dx, dy] = normalize_or_zero(aux[0], aux[1]);
            let ao = (ao / num_sum).powf(3.0);
            out.push(match (outline_depth < 1.0, fused) {
                (true, true) => [outline_level, 0.0, -outline_depth, ao],
                (true, false) => [dx, dy, -outline_depth, ao],
                (false, _) => [dx, dy, current.window_depth, ao],
            });
        }
    }
    out
}

/// The 8 neighbours of `(px, py)`, clamped to the edge as texelFetch's
/// clamp() in sweep_pencil.glsl (so an edge pixel meets itself).
pub fn neighbours<'a>(t: &'a Texels, (px, py): (usize, usize)) -> impl Iterator<Item = (usize, usize)> + 'a {
    (-1i64..=1)
        .flat_map(|j| (-1i64..=1).map(move |i| (i, j)))
        .map(move |(i, j)| {
            let qx = (px as i64 + i).clamp(0, t.width as i64 - 1) as usize;
            let qy = (py as i64 + j).clamp(0, t.height as i64 - 1) as usize;
            (qx, qy)
        })
        .filter(move |&q| q != (px, py))
}

/// sweep_pencil.glsl's drawnAs in thesis mode (one level a G-buffer): the
/// pixel a lone pixel is drawn as.
pub fn drawn_as(color_tex: &Texels, (px, py): (usize, usize), depth_threshold: f32) -> (usize, usize) {
    let at = |x: usize, y: usize| color_tex.texels[y * color_tex.width + x];
    let texel = at(px, py);
    if texel[3] >= 1.0 {
        return (px, py);
    }
    let (mut front, mut front_depth) = ((px, py), 1.0);
    for (qx, qy) in neighbours(color_tex, (px, py)) {
        let t = at(qx, qy);
        if (t[3] - texel[3]).abs() < depth_threshold {
            return (px, py);
        }
        if t[3] < front_depth {
            (front, front_depth) = ((qx, qy), t[3]);
        }
    }
    front
}

/// sweep_pencil.glsl's outlineDrawnAs in thesis mode: the pixel an outline
/// pixel with no outline neighbour that is drawn as itself is drawn as (a
/// neighbour on its surface).
pub fn outline_drawn_as(
    color_tex: &Texels,
    direction_tex: &Texels,
    (px, py): (usize, usize),
    depth_threshold: f32,
    lone_pixels: bool,
) -> (usize, usize) {
    let at = |t: &Texels, x: usize, y: usize| t.texels[y * t.width + x];
    let texel = at(color_tex, px, py);
    if at(direction_tex, px, py)[2] >= 0.0 || texel[3] >= 1.0 {
        return (px, py);
    }
    let mut surface = (px, py);
    for (qx, qy) in neighbours(color_tex, (px, py)) {
        if at(direction_tex, qx, qy)[2] < 0.0
            && (!lone_pixels || drawn_as(color_tex, (qx, qy), depth_threshold) == (qx, qy))
        {
            return (px, py);
        }
        if surface == (px, py) && (at(color_tex, qx, qy)[3] - texel[3]).abs() < depth_threshold {
            surface = (qx, qy);
        }
    }
    surface
}

/// What sweepCrossed's rules did at a pixel: where either holds, the walk
/// was taken again over the pixels with a fiber run whose dot is drawn
/// beside this pixel too.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Crossed {
    /// The darkest dot in reach lies on another pixel off a fiber run.
    pub off_run: bool,
    /// The darkest dot in reach lies on a pixel with a run, beyond the
    /// 8-neighbours, and no neighbour drags it (dot_shared).
    pub alone: bool,
}

/// sweep_pencil.glsl's sweepCrossed in thesis mode: walk_crossed's grey
/// where the pixel its dot lies on has a fiber run and the dot is drawn
/// beside the pixel too (dot_shared); else the walk again over the pixels
/// where both hold.
fn sweep_crossed(
    color_tex: &Texels,
    direction_tex: &Texels,
    at: (f32, f32),
    dir: [f32; 4],
    p: &SweepCommon,
) -> (f32, Crossed) {
    let pixel = (at.0 as usize, at.1 as usize);
    let mut rules = Crossed::default();
    let (grey, from) = walk_crossed(color_tex, direction_tex, at, dir, p, false);
    if p.rules & rule::SHARED_DOTS == 0 || from == pixel {
        return (grey, rules);
    }
    rules.off_run = !has_run(color_tex, direction_tex, from, p);
    rules.alone = !rules.off_run && !dot_shared(color_tex, direction_tex, pixel, from, p);
    if !rules.off_run && !rules.alone {
        return (grey, rules);
    }
    (walk_crossed(color_tex, direction_tex, at, dir, p, true).0, rules)
}

/// sweep_pencil.glsl's dotShared in thesis mode: whether the dot at `from`
/// is on an 8-neighbour of `pixel`, or a neighbour q on the surface, in
/// view and with a fiber run, has a line along its own direction that
/// crosses `from` within its reach, the dot on q's surface too.
fn dot_shared(
    color_tex: &Texels,
    direction_tex: &Texels,
    pixel: (usize, usize),
    from: (usize, usize),
    p: &SweepCommon,
) -> bool {
    if from.0.abs_diff(pixel.0).max(from.1.abs_diff(pixel.1)) <= 1 {
        return true;
    }
    let depth = |(x, y): (usize, usize)| color_tex.texels[y * color_tex.width + x][3];
    neighbours(color_tex, pixel).any(|q| {
        let d = direction_tex.texels[q.1 * direction_tex.width + q.0];
        let (ux, uy) = (d[0] * p.sweep_step, d[1] * p.sweep_step);
        if d[2] < 0.0 || ux * ux + uy * uy == 0.0 || (depth(q) - depth(pixel)).abs() >= p.depth_threshold {
            return false;
        }
        let reach = p.kernel_size as f32 * (ux * ux + uy * uy).sqrt();
        let [ux, uy] = normalize_or_zero(ux, uy);
        let (ex, ey) = (from.0 as f32 - q.0 as f32, from.1 as f32 - q.1 as f32);
        (ex * uy - ey * ux).abs() <= 0.5 * (ux.abs() + uy.abs())
            && (ex * ux + ey * uy).abs() <= reach
            && (depth(from) - depth(q)).abs() < p.depth_threshold
            && has_run(color_tex, direction_tex, q, p)
    })
}

/// Which of sweepCrossed's rules applied at the pixel `(x, y)`, a pixel on
/// a fiber run and not outline.
pub fn crossed_rules(color_tex: &Texels, direction_tex: &Texels, (x, y): (usize, usize), p: &SweepCommon) -> Crossed {
    let dir = direction_tex.texels[y * direction_tex.width + x];
    sweep_crossed(color_tex, direction_tex, (x as f32 + 0.5, y as f32 + 0.5), dir, p).1
}

/// The fiber runs pass's output in thesis mode (sweep_pencil.glsl's
/// pixelRun): whether the pixel `(x, y)` is in view, not outline and has a
/// fiber run along its own direction, and SSAO's factor averaged along it
/// with RUN_SSAO (else, and off view or outline, its own).
pub fn pixel_run(color_tex: &Texels, direction_tex: &Texels, (x, y): (usize, usize), p: &SweepCommon) -> (bool, f32) {
    let dir = direction_tex.texels[y * direction_tex.width + x];
    if dir[2] < 0.0 || color_tex.texels[y * color_tex.width + x][3] >= 1.0 {
        return (false, dir[3]);
    }
    let (run, ao) = fiber_run(color_tex, direction_tex, (x as f32 + 0.5, y as f32 + 0.5), p);
    (run, if p.rules & rule::RUN_SSAO != 0 { ao } else { dir[3] })
}

/// sweep_pencil.glsl's surfaceAo in thesis mode: the mean and the least of
/// the SSAO factors the 8 neighbours of `pixel` on its surface and not
/// outline are drawn with (pixel_run's); None where there is none.
pub fn surface_ao(
    color_tex: &Texels,
    direction_tex: &Texels,
    pixel: (usize, usize),
    p: &SweepCommon,
) -> Option<(f32, f32)> {
    let depth = |(x, y): (usize, usize)| color_tex.texels[y * color_tex.width + x][3];
    let (mut sum, mut count, mut least) = (0.0, 0.0, 1.0f32);
    for q in neighbours(color_tex, pixel) {
        let d = direction_tex.texels[q.1 * direction_tex.width + q.0];
        if d[2] >= 0.0 && (depth(q) - depth(pixel)).abs() < p.depth_threshold {
            let ao = pixel_run(color_tex, direction_tex, q, p).1;
            sum += ao;
            count += 1.0;
            least = least.min(ao);
        }
    }
    (count > 0.0).then(|| (sum / count, least))
}

/// sweep_pencil.glsl's hasRun in thesis mode: pixel_run's first half.
fn has_run(color_tex: &Texels, direction_tex: &Texels, q: (usize, usize), p: &SweepCommon) -> bool {
    pixel_run(color_tex, direction_tex, q, p).0
}

/// sweep_pencil.glsl's walkCrossed in thesis mode: the darkest grey,
/// tapered by its distance, of the pixels on the surface of the pixel at
/// `(fx, fy)` that the sweep's line crosses within its reach, each once
/// (`again`: of those with a fiber run whose dot is drawn beside the pixel
/// too, dot_shared), and the pixel it lies on.
fn walk_crossed(
    color_tex: &Texels,
    direction_tex: &Texels,
    (fx, fy): (f32, f32),
    dir: [f32; 4],
    p: &SweepCommon,
    again: bool,
) -> (f32, (usize, usize)) {
    let (w, h) = (color_tex.width as i64, color_tex.height as i64);
    let texel = color_tex.texels[fy as usize * color_tex.width + fx as usize];
    let mut grey = texel[0];
    let mut from = (fx as usize, fy as usize);
    let v = [dir[0] * p.sweep_step, dir[1] * p.sweep_step];
    let step_length = (v[0] * v[0] + v[1] * v[1]).sqrt();
    if step_length == 0.0 {
        return (grey, from);
    }
    let reach = p.kernel_size as f32 * step_length;
    let taper_per_pixel = p.taper_step / step_length;
    let most = (2.0 * reach).ceil() as i32 + 2;
    for side in [-1.0f32, 1.0] {
        let d = [side * v[0] / step_length, side * v[1] / step_length];
        let mut cell = [fx.floor() as i64, fy.floor() as i64];
        let delta = d.map(|c| if c != 0.0 { 1.0 / c.abs() } else { 1e30 });
        let leave = |c: f32, f: f32, at: i64| if c > 0.0 { at as f32 + 1.0 - f } else { f - at as f32 };
        let mut next = [leave(d[0], fx, cell[0]) * delta[0], leave(d[1], fy, cell[1]) * delta[1]];
        for _ in 0..most {
            let axis = if next[0] < next[1] { 0 } else { 1 };
            let t = next[axis];
            next[axis] += delta[axis];
            cell[axis] += d[axis].signum() as i64 * (d[axis] != 0.0) as i64;
            if t > reach || cell[0] < 0 || cell[1] < 0 || cell[0] >= w || cell[1] >= h {
                break;
            }
            let here = (cell[0] as usize, cell[1] as usize);
            let aux = color_tex.texels[here.1 * color_tex.width + here.0];
            let g = aux[0] + (1.0 - aux[0]) * taper_per_pixel * t;
            if (texel[3] - aux[3]).abs() < p.depth_threshold
                && g < grey
                && (!again
                    || has_run(color_tex, direction_tex, here, p)
                        && dot_shared(color_tex, direction_tex, (fx as usize, fy as usize), here, p))
            {
                (grey, from) = (g, here);
            }
        }
    }
    (grey, from)
}

/// sweep_pencil.glsl's fiberRun in thesis mode: whether the surface of the
/// pixel at `(fx, fy)` goes on, not outline, for a pixel along its fiber on
/// either side, and SSAO's factor averaged over it and the pixels of its
/// surface 1 and 2 pixels along the fiber either way.
pub fn fiber_run(color_tex: &Texels, direction_tex: &Texels, (fx, fy): (f32, f32), p: &SweepCommon) -> (bool, f32) {
    let at = |t: &Texels, x: f32, y: f32| {
        let x = (x.floor() as i64).clamp(0, t.width as i64 - 1) as usize;
        let y = (y.floor() as i64).clamp(0, t.height as i64 - 1) as usize;
        t.texels[y * t.width + x]
    };
    let (texel, dir) = (at(color_tex, fx, fy), at(direction_tex, fx, fy));
    let [sx, sy] = normalize_or_zero(dir[0] * p.sweep_step, dir[1] * p.sweep_step);
    let (mut run, mut ao, mut count) = (false, dir[3], 1.0);
    for s in [-2i32, -1, 1, 2] {
        let (qx, qy) = (fx + s as f32 * sx, fy + s as f32 * sy);
        let q = at(direction_tex, qx, qy);
        if q[2] >= 0.0 && (at(color_tex, qx, qy)[3] - texel[3]).abs() < p.depth_threshold {
            run |= s.abs() == 1;
            ao += q[3];
            count += 1.0;
        }
    }
    (run, ao / count)
}

/// Pass 3 for every pixel: the colour and depth written, or None where
/// the shader discards.
pub fn sweep(color_tex: &Texels, direction_tex: &Texels, params: &SweepParams) -> Vec<Option<([f32; 4], f32)>> {
    let p = &params.common;
    let (w, h) = (p.screen_width, p.screen_height);
    let mut out = Vec::with_capacity(color_tex.texels.len());
    for py in 0..color_tex.height {
        for px in 0..color_tex.width {
            let on = |bit: i32| p.rules & bit != 0;
            let mut from = (px, py);
            if on(rule::LONE_PIXELS) {
                from = drawn_as(color_tex, from, p.depth_threshold);
            }
            if on(rule::LONE_OUTLINES) {
                from = outline_drawn_as(color_tex, direction_tex, from, p.depth_threshold, on(rule::LONE_PIXELS));
            }
            let (px, py) = from;
            let (fx, fy) = (px as f32 + 0.5, py as f32 + 0.5);
            let current_texel = color_tex.texture(fx / w, fy / h);
            let current_dir = direction_tex.texture(fx / w, fy / h);
            if current_dir[2] >= 0.0 && current_texel[3] >= 1.0 {
                out.push(None);
                continue;
            }
            let outline = current_dir[2] < 0.0;
            let (run, ao) = if on(rule::READ_RUNS) && !outline {
                let (run, ao) = pixel_run(color_tex, direction_tex, (px, py), p);
                let ao = match surface_ao(color_tex, direction_tex, (px, py), p) {
                    Some((mean, _)) if !run && on(rule::OFF_RUN_SSAO) => mean,
                    Some((_, least)) if run && on(rule::SSAO_CAP) => ao.max(least),
                    _ => ao,
                };
                (run || !on(rule::RUNS), ao)
            } else {
                (true, current_dir[3])
            };
            let mut grey = if run { current_texel[0] } else { 1.0 };
            let mut color = if run { [current_texel[0], current_texel[1], current_texel[2], 1.0] } else { [1.0; 4] };
            let crossed = if run && on(rule::CROSSED_PIXELS) && !outline {
                sweep_crossed(color_tex, direction_tex, (fx, fy), current_dir, p).0
            } else {
                1.0
            };
            if crossed < color[0] {
                (grey, color) = (crossed, [crossed, crossed, crossed, 1.0]);
            }
            for i in (-p.kernel_size..=p.kernel_size).filter(|_| run && !on(rule::CROSSED_PIXELS)) {
                let t = i as f32;
                let step = t * p.sweep_step;
                let aux = color_tex.texture((fx + current_dir[0] * step) / w, (fy + current_dir[1] * step) / h);
                let dragged = aux[0] + (1.0 - aux[0]) * p.taper_step * i.abs() as f32;
                if (current_texel[3] - aux[3]).abs() < p.depth_threshold && dragged < grey {
                    grey = dragged;
                    color = [dragged, dragged, dragged, 1.0];
                }
            }
            let c = params.uncertain_color;
            if color[0] < 1.0 {
                color = [0, 1, 2, 3].map(|k| color[k] * 0.5 + 0.5 * if k < 3 { c[k] } else { 1.0 });
            } else {
                color = [0, 1, 2, 3].map(|k| color[k] + p.wash * (if k < 3 { c[k] } else { 1.0 } - color[k]));
            }
            out.push(Some(if outline {
                ([c[0], c[1], c[2], 1.0], -current_dir[2])
            } else if p.ssao_enabled == 1 {
                let o = 1.0 + p.ssao_strength * (ao - 1.0);
                ([color[0] * o, color[1] * o, color[2] * o, 1.0], current_dir[2])
            } else {
                (color, current_dir[2])
            }));
        }
    }
    out
}
