//! Round tubes (`--tubes round`, shaders-glsl/round_tube.*): at every
//! pixel, pass 1's G-buffers hold what a CPU ray-capsule intersection of
//! the same fibers gives (coverage, linear and window depth, screen
//! direction, the texture's grey), for straight, bent and end segments, a
//! tight zigzag and a segment seen end-on, in perspective and parallel.

mod common;

use fiberpencil::camera::Camera;
use fiberpencil::fibers::Scalar;
use fiberpencil::frame::targets::Target;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::{Settings, Tubes};
use fiberpencil::texture::{random_texture, TEXTURE_SIZE};
use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

/// The first hit of the ray `o + t d` (unit d) with the capsule of radius
/// r about a to b, in f64: (t, how far along a to b), or None. Also how
/// near the ray passes to the surface, in radii (0: grazing), so that the
/// test can leave out pixels a rounding would flip.
fn capsule(o: DVec3, d: DVec3, a: DVec3, b: DVec3, r: f64) -> (Option<(f64, f64)>, f64) {
    let ba = b - a;
    // The closest points of the ray's line and the segment.
    let (w, baba, bad) = (o - a, ba.length_squared(), ba.dot(d));
    let denominator = baba - bad * bad;
    let s = if denominator > 1e-12 { ((ba.dot(w)) - bad * d.dot(w)) / denominator } else { 0.0 };
    // The nearest approach of the line to the segment (sampled finely: the
    // distance is convex along the segment).
    let distance = |s: f64| {
        let p = a + ba * s.clamp(0.0, 1.0);
        (p - o - d * (p - o).dot(d)).length()
    };
    let mut nearest = distance(s);
    for k in 0..=64 {
        nearest = nearest.min(distance(k as f64 / 64.0));
    }
    let margin = (nearest - r).abs() / r;
    // The side: |ba x (o + t d - a)| = r |ba|, between the ends.
    let mut best: Option<(f64, f64)> = None;
    let (bd, bo) = (ba.cross(d), ba.cross(w));
    let bdbd = bd.length_squared();
    if bdbd > 1e-12 * baba {
        let disc = bdbd * r * r * baba - bd.cross(bo).length_squared();
        if disc >= 0.0 {
            let t = (-bd.dot(bo) - disc.sqrt()) / bdbd;
            let y = ba.dot(w + d * t);
            if (0.0..=baba).contains(&y) {
                best = Some((t, y / baba));
            }
        }
    }
    for (end, c) in [(0.0, a), (1.0, b)] {
        let oc = o - c;
        let along = -d.dot(oc);
        let inside = r * r - (oc + d * along).length_squared();
        if inside >= 0.0 {
            let t = along - inside.sqrt();
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, end));
            }
        }
    }
    (best, margin)
}

#[test]
fn a_round_tube_is_its_capsule_at_every_pixel() {
    let gpu = common::gpu();
    let (w, h) = (160u32, 120u32);
    let v = Vec3::new;
    let lines: Vec<Vec<Vec3>> = vec![
        // Straight: one segment, two ends.
        vec![v(0.0, -40.0, -30.0), v(0.0, 40.0, -25.0)],
        // Bent at right angles, and at 45 degrees.
        vec![v(0.0, -35.0, 5.0), v(0.0, -10.0, 5.0), v(0.0, -10.0, 25.0), v(5.0, 10.0, 40.0)],
        // A tight zigzag: joints of 150 degrees' turn.
        (0..9).map(|i| v(0.0, 5.0 + 4.0 * i as f32, if i % 2 == 0 { -5.0 } else { 10.0 })).collect(),
        // Along x: end-on from the camera at azimuth 0.
        vec![v(-20.0, 30.0, 25.0), v(-5.0, 30.0, 25.0), v(10.0, 30.0, 25.0)],
    ];
    let mut f = common::polylines(&lines);
    f.fiber_scalars.push(Scalar { name: "u".into(), values: vec![0.0; lines.len()] });
    let radius = 2.0;
    let scene = Scene::new(f, &SceneOptions { levels: Some(1), radius: Some(radius), ..Default::default() }).unwrap();
    let seed = 5;
    let mut r = common::renderer(&gpu, &scene, w, h, seed);
    let texels = random_texture(&scene.levels[0].texture, seed);
    let n = TEXTURE_SIZE as f64;
    let settings = Settings { tubes: Tubes::Round, ..Settings::default() };
    // The joints' directions, as tube.glsl's jointDirection.
    let joints: Vec<Vec<DVec3>> = lines
        .iter()
        .map(|l| {
            (0..l.len())
                .map(|i| {
                    let p = |k: usize| l[k].as_dvec3();
                    let arriving = if i > 0 { (p(i) - p(i - 1)).normalize() } else { (p(1) - p(0)).normalize() };
                    let leaving = if i + 1 < l.len() { (p(i + 1) - p(i)).normalize() } else { arriving };
                    (arriving + leaving).try_normalize().unwrap_or(leaving)
                })
                .collect()
        })
        .collect();
    let mut checked = 0;
    // Close up (zoom 4), perspective makes a segment's ends far apart in size.
    for (azimuth, elevation, parallel, zoom) in [
        (0.0, 0.0, false, 1.0),
        (30.0, 20.0, false, 1.0),
        (10.0, 5.0, false, 4.0),
        (0.0, 0.0, true, 1.0),
        (-40.0, 35.0, true, 1.0),
    ] {
        let mut camera = Camera::framing(scene.aabb.0, scene.aabb.1, azimuth, elevation, zoom);
        camera.parallel = parallel;
        common::draw(&mut r, &scene, &camera, &settings);
        let (g0, g1) = (r.read_f32(Target::GBuffer0).unwrap(), r.read_f32(Target::GBuffer1).unwrap());
        let u = camera.uniform(w as f32 / h as f32);
        let mv = Mat4::from_cols_array_2d(&u.model_view).as_dmat4();
        let mvp: DMat4 = Mat4::from_cols_array_2d(&u.model_view_projection).as_dmat4();
        let inverse = mvp.inverse();
        let unproject = |x: f64, y: f64, z: f64| {
            let p = inverse * DVec4::new(x, y, z, 1.0);
            p.truncate() / p.w
        };
        let ndc = |p: DVec3| {
            let c = mvp * p.extend(1.0);
            c.truncate() / c.w
        };
        let (lo, hi) = (camera.aabb_min.as_dvec3(), camera.aabb_max.as_dvec3());
        let (near, far) = (u.z_near as f64, u.z_far as f64);
        let (mut covered, mut coverage_off, mut depth_off, mut window_off, mut direction_off) = (0, 0, 0, 0, 0);
        let (mut grey_off, mut edge, mut grazing) = (0, 0, 0);
        for py in 0..h as usize {
            for px in 0..w as usize {
                let i = py * w as usize + px;
                let (x, y) = ((px as f64 + 0.5) / w as f64 * 2.0 - 1.0, (py as f64 + 0.5) / h as f64 * 2.0 - 1.0);
                let (a, b) = (unproject(x, y, 0.0), unproject(x, y, 1.0));
                let (o, d) = (a, (b - a).normalize());
                // Every segment's capsule: the nearest hit, and those as near.
                let mut hits: Vec<(f64, usize, usize, f64)> = Vec::new();
                let mut least_margin = f64::MAX;
                for (fi, l) in lines.iter().enumerate() {
                    for s in 0..l.len() - 1 {
                        let (hit, margin) = capsule(o, d, l[s].as_dvec3(), l[s + 1].as_dvec3(), radius as f64);
                        least_margin = least_margin.min(margin);
                        if let Some((t, along)) = hit {
                            hits.push((t, fi, s, along));
                        }
                    }
                }
                let gpu_hit = g0[i][3] < 1.0;
                if least_margin < 0.01 {
                    grazing += 1;
                    continue;
                }
                if gpu_hit == hits.is_empty() {
                    coverage_off += 1;
                    continue;
                }
                let Some(&(t, ..)) = hits.iter().min_by(|p, q| p.0.total_cmp(&q.0)) else { continue };
                covered += 1;
                let p = o + d * t;
                let linear = (-(mv * p.extend(1.0)).z - near) / (far - near);
                depth_off += ((linear - g0[i][3] as f64).abs() > 1e-4) as usize;
                window_off += ((ndc(p).z - g1[i][2] as f64).abs() > 1e-4) as usize;
                // The screen direction: the ends' mixed along the segment, as
                // any of the capsules as near draws it (they meet at joints).
                // Seen end-on, a segment has no screen direction: zero, not NaN.
                let got = glam::DVec2::new(g1[i][0] as f64, g1[i][1] as f64);
                let within = hits.iter().filter(|q| q.0 - t < 1e-3).any(|&(_, fi, s, along)| {
                    let screen = |k: usize| {
                        let (q, dir) = (lines[fi][k].as_dvec3(), joints[fi][k]);
                        let s = (ndc(q + dir) - ndc(q)).truncate();
                        s.try_normalize().unwrap_or_default()
                    };
                    let want = screen(s).lerp(screen(s + 1), along);
                    match want.try_normalize() {
                        Some(want) => got.normalize().angle_to(want).abs().to_degrees() <= 1.0,
                        None => got.length() < 1e-3,
                    }
                });
                direction_off += !within as usize;
                // The texture's grey at the surface point (thesis 5.4); where a
                // texel's or a dot's edge lies within a rounding of it, the grey
                // on either side.
                let grey = |tc: DVec3| {
                    let (tx, tz) = (tc.x * n, tc.z * n);
                    let texel = texels[(tz.floor().rem_euclid(n) as usize) * TEXTURE_SIZE as usize
                        + tx.floor().rem_euclid(n) as usize]
                        .map(f64::from);
                    // As GLSL's x - floor(x): the caps reach below the box (tc.y < 0).
                    let rest = tc.y / texel[2] - (tc.y / texel[2]).floor();
                    if texel[0] < 0.999 && rest < texel[1] / texel[2] {
                        texel[0]
                    } else {
                        1.0
                    }
                };
                let tc = (p - lo) / (hi - lo) * settings.texture_scale as f64;
                let got = g0[i][0] as f64;
                if (grey(tc) - got).abs() > 1e-6 {
                    // As pass 1's test: 0.02 of a texel, 0.02 of the widest dot spacing.
                    let (dx, dy) = (0.02 / n, 0.02 * 0.04);
                    let near = (0..27).any(|k| {
                        let step = DVec3::new((k % 3) as f64 - 1.0, (k / 3 % 3) as f64 - 1.0, (k / 9) as f64 - 1.0);
                        (grey(tc + step * DVec3::new(dx, dy, dx)) - got).abs() <= 1e-6
                    });
                    if near {
                        edge += 1;
                    } else {
                        grey_off += 1;
                    }
                }
            }
        }
        eprintln!(
            "azimuth {azimuth}, elevation {elevation}, parallel {parallel}, zoom {zoom}: {covered} covered, {grazing} grazing; off: coverage {coverage_off}, depth {depth_off}, window depth {window_off}, direction {direction_off}, grey {grey_off} (+{edge} at an edge)"
        );
        assert!(covered > (w * h) as usize / 15, "too few fiber pixels to judge: {covered}");
        assert_eq!(coverage_off, 0, "pixels covered otherwise than the capsules");
        assert_eq!(depth_off, 0, "linear depth off at {depth_off} of {covered} pixels");
        assert_eq!(window_off, 0, "window depth off at {window_off} of {covered} pixels");
        assert_eq!(direction_off, 0, "direction off at {direction_off} of {covered} pixels");
        assert!(edge * 20 <= covered, "grey: {edge} at an edge of {covered}");
        assert_eq!(grey_off, 0, "grey away from an edge");
        checked += covered;
    }
    assert!(checked > 0);
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// round_tube.vert's corners, in f64 (view space, the eye at the origin
/// looking down -z): corner `c` of the quad of segment a to b.
fn corner(a: DVec3, b: DVec3, r: f64, parallel: bool, z_near: f64, c: u32) -> DVec3 {
    let at_end = c & 1 == 1;
    let centre = if at_end { b } else { a };
    let axis = b - a;
    let ray = if parallel { DVec3::NEG_Z } else { centre.normalize() };
    let nearest = (a + axis * (-a.dot(axis) / axis.length_squared().max(1e-30)).clamp(0.0, 1.0)).length();
    let reach = 1.01 * r * if parallel { 1.0 } else { 1.0 / (nearest * nearest - r * r).max(0.01 * r * r).sqrt() };
    let mut along = axis - ray * axis.dot(ray);
    if along.length_squared() <= 1e-8 * axis.length_squared() {
        along = if ray.x.abs() < 0.9 { ray.cross(DVec3::X) } else { ray.cross(DVec3::Y) };
    }
    let along = along.normalize();
    let across = ray.cross(along);
    let side = if c & 2 == 0 { -1.0 } else { 1.0 };
    let offset = along * if at_end { 1.0 } else { -1.0 } + across * side;
    if parallel {
        let mut q = centre + offset * (1.01 * r);
        q.z = a.z.max(b.z) + 1.01 * r;
        q
    } else {
        let on_screen = (centre + offset * (centre.length() * reach)).normalize();
        on_screen * (nearest - 1.01 * r).max(z_near / (-on_screen.z).max(1e-6))
    }
}

/// The quad lies in front of its capsule, as depth_greater promises (a GPU
/// that honours it tests depth early on the quad's), and covers it, for
/// segments at every tilt and distance, in perspective and parallel: every
/// ray through the quad that meets the capsule meets it behind the quad,
/// and every ray that meets the capsule crosses the quad. The GPU test
/// above sees the coverage; lavapipe tests depth late, so this is where the
/// promise is checked.
#[test]
fn the_quad_lies_in_front_of_its_capsule_and_covers_it() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let r = 1.0;
    let (mut behind, mut uncovered, mut hits) = (0, 0, 0);
    for case in 0..400 {
        let parallel = case % 2 == 1;
        let d = [8.0, 20.0, 150.0][case % 3];
        let a = DVec3::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0), -d);
        let dir = DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let b = a + dir.normalize_or(DVec3::X) * rng.random_range(0.5..6.0);
        if a.z.max(b.z) > -2.0 * r {
            continue;
        }
        let q: Vec<DVec3> = (0..4).map(|c| corner(a, b, r, parallel, 0.1, c)).collect();
        // A ray of the view through a point: from the eye, or along -z.
        let ray_through = |p: DVec3| {
            if parallel {
                (DVec3::new(p.x, p.y, 0.0), DVec3::NEG_Z)
            } else {
                (DVec3::ZERO, p.normalize())
            }
        };
        // Where a ray crosses a triangle of the quad, if it does.
        let crosses = |(o, d): (DVec3, DVec3), t: [DVec3; 3]| {
            let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
            let p = d.cross(e2);
            let det = e1.dot(p);
            if det.abs() < 1e-12 {
                return None;
            }
            let s = o - t[0];
            let (u, v) = (s.dot(p) / det, d.dot(s.cross(e1)) / det);
            (u >= -1e-9 && v >= -1e-9 && u + v <= 1.0 + 1e-9).then(|| e2.dot(s.cross(e1)) / det)
        };
        let triangles = [[q[0], q[1], q[2]], [q[2], q[1], q[3]]];
        for _ in 0..200 {
            // Through the quad: in front of any hit.
            let t = triangles[rng.random_range(0..2)];
            let (u, v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            let (u, v) = if u + v > 1.0 { (1.0 - u, 1.0 - v) } else { (u, v) };
            let p = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
            let ray = ray_through(p);
            if let (Some((hit, _)), _) = capsule(ray.0, ray.1, a, b, r) {
                hits += 1;
                let quad_at = (p - ray.0).length();
                behind += (hit < quad_at - 1e-9) as usize;
            }
            // A point on the capsule: its ray crosses the quad.
            let on = a.lerp(b, rng.random_range(0.0..1.0))
                + DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
                    .normalize_or(DVec3::X)
                    * r;
            let ray = ray_through(on);
            if capsule(ray.0, ray.1, a, b, r).0.is_some() {
                uncovered += triangles.iter().all(|&t| crosses(ray, t).is_none()) as usize;
            }
        }
    }
    assert!(hits > 10_000, "{hits} rays through quads met their capsule");
    assert_eq!(behind, 0, "rays through the quad meeting the capsule in front of it");
    assert_eq!(uncovered, 0, "rays meeting the capsule that miss its quad");
}
