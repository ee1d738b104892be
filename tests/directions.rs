//! `--color-by direction`: each fiber pixel takes the absolute value of its
//! fiber's unit tangent (RAS+) as its colour. Checked against the tangent of
//! the CPU's fiber under each pixel, found from the pixel's window depth
//! taken back through the camera; against three straight fibers along x, y
//! and z; fragment and compute passes, thesis and fused mode alike.

mod common;

use fiberpencil::frame::targets::Target;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::{ColorBy, Mode, Post, Settings};
use fiberpencil::shaders::interface::GRAPHITE;
use glam::{Mat4, Vec3, Vec4};

fn direction_settings(mode: Mode, post: Post) -> Settings {
    Settings { color_by: ColorBy::Direction, mode, post, ..Settings::pencil() }
}

/// Whether an RGBA8 pixel is an outline's graphite.
fn graphite(p: &[u8]) -> bool {
    let g = (GRAPHITE * 255.0).round();
    p[..3].iter().all(|&c| (c as f32 - g).abs() <= 1.0)
}

/// Fibers along x, y and z, each alone, seen obliquely: every fiber pixel
/// that is not outline is dominated by the fiber's axis's channel (red,
/// green, blue) in every mode and post.
#[test]
fn fibers_along_the_axes_are_red_green_and_blue() {
    let gpu = common::gpu();
    let (w, h) = (96, 96);
    for (axis, along) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
        let line: Vec<Vec3> = (0..21).map(|i| along * (i as f32 - 10.0) * 2.0).collect();
        // A short fiber across keeps the bounding box from being flat.
        let across = vec![Vec3::splat(-8.0), Vec3::splat(-7.9)];
        let options = SceneOptions { levels: Some(1), radius: Some(2.0), ..Default::default() };
        let scene = Scene::new(common::polylines(&[line, across]), &options).unwrap();
        let mut r = common::renderer(&gpu, &scene, w, h, 1);
        let camera = fiberpencil::camera::Camera::framing(scene.aabb.0, scene.aabb.1, 35.0, 25.0, 1.0);
        for (mode, post) in
            [(Mode::Fused, Post::Fragment), (Mode::Fused, Post::Compute), (Mode::Thesis, Post::Fragment)]
        {
            let (rgba, _) = common::draw(&mut r, &scene, &camera, &direction_settings(mode, post));
            let g0 = r.read_f32(Target::GBuffer0).unwrap();
            let fiber: Vec<&[u8]> = (0..g0.len())
                .filter(|&i| g0[i][3] < 1.0 && !graphite(&rgba[i * 4..]))
                .map(|i| &rgba[i * 4..i * 4 + 4])
                .collect();
            assert!(fiber.len() > 100, "axis {axis} {mode:?} {post:?}: {} pixels", fiber.len());
            let dominated =
                fiber.iter().filter(|p| (0..3).all(|k| k == axis || p[axis] as i32 >= p[k] as i32 + 20)).count();
            assert!(
                dominated as f32 >= 0.95 * fiber.len() as f32,
                "axis {axis} {mode:?} {post:?}: {dominated} of {} pixels dominated by its channel",
                fiber.len()
            );
        }
        drop(r);
    }
    common::assert_no_validation_messages(&gpu);
}

/// On the dense bundle, each fiber pixel's colour is the tangent of the
/// fiber under it: the CPU's nearest segment to the pixel's world position
/// (from G-buffer 1's window depth). G-buffer 0's direction within 10
/// degrees of it for 95 % of the pixels (tubes meet at mitred joints, where
/// the direction is the mean of two segments'), and the final colour's
/// chroma (a stroke is half grey, half the direction's colour; the rest of
/// the tube washed with it) along the tangent's for 90 % of the coloured
/// pixels.
#[test]
fn each_pixel_takes_the_tangent_of_the_fiber_under_it() {
    let gpu = common::gpu();
    let (w, h) = (200, 200);
    let options = SceneOptions { levels: Some(1), radius: Some(1.0), ..Default::default() };
    let scene = Scene::new(common::ukf(), &options).unwrap();
    let mut r = common::renderer(&gpu, &scene, w, h, 1);
    let camera = common::camera(&scene);
    let mvp = Mat4::from_cols_array_2d(&camera.uniform(w as f32 / h as f32).model_view_projection);
    let (rgba, _) = common::draw(&mut r, &scene, &camera, &direction_settings(Mode::Fused, Post::Fragment));
    let (g0, g1) = (r.read_f32(Target::GBuffer0).unwrap(), r.read_f32(Target::GBuffer1).unwrap());
    let segments: Vec<(Vec3, Vec3)> = (0..scene.fibers.len())
        .flat_map(|f| scene.fibers.fiber(f).windows(2).map(|s| (s[0], s[1])).collect::<Vec<_>>())
        .filter(|(a, b)| a.distance(*b) > 1e-4)
        .collect();
    let tangent_at = |p: Vec3| {
        let mut best = (f32::INFINITY, Vec3::ZERO);
        for &(a, b) in &segments {
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            let d = (a + ab * t).distance_squared(p);
            if d < best.0 {
                best = (d, ab.normalize().abs());
            }
        }
        best.1
    };
    let back = mvp.inverse();
    let (mut within, mut along, mut coloured, mut pixels) = (0, 0, 0, 0);
    for i in (0..g0.len()).filter(|&i| g0[i][3] < 1.0).step_by(3) {
        let (x, y) = ((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
        let p = back * Vec4::new(x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0, g1[i][2], 1.0);
        let tangent = tangent_at(p.truncate() / p.w);
        let stored = Vec3::from(fiberpencil::stats::direction_color(g0[i]));
        pixels += 1;
        within += (stored.angle_between(tangent).to_degrees() <= 10.0) as usize;
        let c = Vec3::new(rgba[i * 4] as f32, rgba[i * 4 + 1] as f32, rgba[i * 4 + 2] as f32) / 255.0;
        let chroma = |v: Vec3| v - Vec3::splat((v.x + v.y + v.z) / 3.0);
        if graphite(&rgba[i * 4..]) || chroma(tangent).length() < 0.25 || chroma(c).length() < 0.03 {
            continue;
        }
        coloured += 1;
        along += (chroma(c).normalize().dot(chroma(tangent).normalize()) > 0.9) as usize;
    }
    eprintln!(
        "{within} of {pixels} stored directions within 10 degrees; {along} of {coloured} colours along the tangent"
    );
    assert!(pixels > 1000 && coloured > pixels / 4, "{pixels} pixels, {coloured} coloured");
    assert!(within as f32 >= 0.95 * pixels as f32, "{within} of {pixels} within 10 degrees");
    assert!(along as f32 >= 0.9 * coloured as f32, "{along} of {coloured} along the tangent");
    drop(r);
    common::assert_no_validation_messages(&gpu);
}
