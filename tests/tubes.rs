//! The tubes the GPU builds from the points (shaders-glsl/tube.glsl) are
//! the CPU's (src/fibers/tubes.rs), closed at every joint, and drawn from
//! their front faces.

mod common;

use fiberpencil::fibers::{cut, tubes};
use fiberpencil::frame::targets::Target;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::Settings;
use glam::{Vec3, Vec4};

/// A zig-zag with 112-degree joints, and a helix.
fn zigzag_and_helix() -> Vec<Vec<Vec3>> {
    let zigzag = (0..13).map(|i| Vec3::new(i as f32 * 4.0, if i % 2 == 1 { 3.0 } else { -3.0 }, 0.0)).collect();
    let helix = (0..20)
        .map(|t| {
            let a = t as f32 * 0.5;
            Vec3::new(10.0 * a.cos(), 10.0 * a.sin() + 20.0, t as f32 * 1.5)
        })
        .collect();
    vec![zigzag, helix]
}

fn one_level(lines: &[Vec<Vec3>], radius: f32) -> Scene {
    let options = SceneOptions { levels: Some(1), radius: Some(radius), ..Default::default() };
    Scene::new(common::polylines(lines), &options).unwrap()
}

#[test]
fn the_gpu_builds_the_cpu_tubes() {
    let gpu = common::gpu();
    let mut fibers = common::ukf();
    // Its uncertainty from the bundles: the scalars would not cover the fibers added.
    (fibers.point_scalars, fibers.fiber_scalars) = (Vec::new(), Vec::new());
    for line in zigzag_and_helix() {
        fibers.points.extend_from_slice(&line);
        fibers.offsets.push(fibers.points.len());
    }
    // A fiber with a repeated point and one without a tube.
    fibers.points.extend_from_slice(&[Vec3::ZERO, Vec3::X, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::ONE]);
    fibers.offsets.extend([fibers.points.len() - 1, fibers.points.len()]);
    let mut scene =
        Scene::new(fibers, &SceneOptions { levels: Some(2), radius: Some(0.5), ..Default::default() }).unwrap();
    let with_tubes = scene.tubes.iter().filter(|t| t.points > 0).count();
    assert_eq!(with_tubes, scene.fibers.len() - 1, "only the one-point fiber has no tube");
    let r = common::renderer(&gpu, &scene, 8, 8, 1);
    assert_eq!(probe_against_cpu(&r, &scene), with_tubes);
    // Cut by a slab and a clip: a tube a piece, each the CPU's.
    let slab = cut::parse_slab("axial:30:4").unwrap();
    scene.set_cut(cut::Cut::new(Some(slab), vec![cut::parse_clip("sagittal:0:+").unwrap()]).unwrap());
    let pieces: u32 = scene.tubes.iter().map(|t| t.pieces).sum();
    assert!(pieces > with_tubes as u32 / 3, "{pieces} pieces");
    let mut r = r;
    r.set_scene(&scene, 1).unwrap();
    assert_eq!(probe_against_cpu(&r, &scene), pieces as usize);
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// Compares every tube piece the GPU makes with the CPU's; the pieces.
fn probe_against_cpu(r: &fiberpencil::frame::Renderer, scene: &Scene) -> usize {
    let probed = r.probe_tubes(scene).unwrap();
    let (mut worst, mut triangles) = (0.0f32, 0);
    let (mut points, mut lengths) = (Vec::new(), Vec::new());
    for (fiber, vertices) in &probed {
        points.clear();
        let lines = (&mut Vec::new(), &mut Vec::new());
        tubes::push_points(scene.fibers.fiber(*fiber as usize), 0.0, &scene.cut, lines, &mut lengths, &mut points);
        // The fiber's piece of as many points whose vertices are nearest.
        let n = (vertices.len() as u32 - 4) / 4;
        let starts = lengths.iter().scan(0, |at, &l| {
            *at += l as usize;
            Some((*at - l as usize, l))
        });
        let mut best = (f32::INFINITY, 0);
        for (start, _) in starts.filter(|&(_, l)| l == n) {
            let piece = &points[start..start + n as usize];
            let mut far = 0.0f32;
            for (k, v) in vertices.iter().enumerate() {
                let index =
                    if k < 4 * n as usize { k as u32 } else { tubes::TUBE_END_CAP + (k - 4 * n as usize) as u32 };
                let (position, direction) = tubes::vertex(piece, index, scene.radius);
                far = far.max(Vec4::from(v.position).truncate().distance(position));
                far = far.max(Vec4::from(v.direction).truncate().distance(direction) * scene.radius);
            }
            if far < best.0 {
                best = (far, start);
            }
        }
        assert!(best.0.is_finite(), "fiber {fiber}: no piece of {n} points on the CPU");
        worst = worst.max(best.0);
        triangles += tubes::triangles(n);
        let piece = &points[best.1..best.1 + n as usize];
        assert_eq!(tubes::triangles_of(piece, scene.radius).len(), tubes::triangles(n));
    }
    eprintln!("largest GPU-CPU distance: {worst:e} mm ({:e} of the radius)", worst / scene.radius);
    assert!(worst < 1e-4 * scene.radius, "{worst} mm apart");
    // The thesis's count: a quad per side per segment, a quad per cap.
    assert_eq!(triangles, scene.triangles());
    probed.len()
}

#[test]
fn back_faces_are_culled_and_the_near_side_is_drawn() {
    let gpu = common::gpu();
    let scene = one_level(&[vec![Vec3::new(-10.0, 0.0, 0.0), Vec3::new(10.0, 0.0, 0.0)]], 1.0);
    let (w, h) = (64u32, 64u32);
    let mut r = common::renderer(&gpu, &scene, w, h, 1);
    let camera = common::camera(&scene);
    r.render(&scene, &camera, &Settings::default()).unwrap();
    let g0 = r.read_f32(Target::GBuffer0).unwrap();
    // The view ray through the centre meets the axis at the origin.
    let u = camera.uniform(w as f32 / h as f32);
    let z = glam::Mat4::from_cols_array_2d(&u.model_view).transform_point3(Vec3::ZERO).z;
    let axis = (-z - u.z_near) / (u.z_far - u.z_near);
    let radius = 1.0 / (u.z_far - u.z_near);
    let centre = g0[(h / 2 * w + w / 2) as usize][3];
    assert!(centre < axis && centre > axis - 1.5 * radius, "depth {centre}, the axis at {axis}, the radius {radius}");
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// With unshared rings, the back of the tube showed through the joints and
/// SSAO made single dark pixels of it (66 in a 500x500 ukf image at zoom
/// 3). The tube is closed (src/fibers/tubes.rs tests that) and the GPU's is
/// the CPU's (above): a zig-zag with SSAO on has no such pixel.
#[test]
fn a_zigzag_with_ssao_has_no_isolated_dark_pixel() {
    let gpu = common::gpu();
    let (w, h) = (320usize, 320usize);
    let scene = one_level(&zigzag_and_helix(), 1.0);
    let mut r = common::renderer(&gpu, &scene, w as u32, h as u32, 1);
    let mut camera = common::camera(&scene);
    camera.zoom = 1.5;
    let settings = Settings::default();
    assert!(settings.ssao);
    let (rgba, _) = common::draw(&mut r, &scene, &camera, &settings);
    let g0 = r.read_f32(Target::GBuffer0).unwrap();
    assert!(g0.iter().filter(|t| t[3] < 1.0).count() > w * h / 20, "the tubes cover the picture");
    assert_eq!(fiberpencil::stats::isolated_dark(&rgba, &g0, w, h), 0);
    drop(r);
    common::assert_no_validation_messages(&gpu);
}
