//! Slices of a volume drawn with the fibers (src/slices.rs, the slice
//! pass): where nibabel says the template's voxels are, with their values;
//! fibers in front of a slice hide it, fibers behind it are hidden; and the
//! command line's sentences for bad volumes and slices.

mod common;

use std::path::PathBuf;

use fiberpencil::camera::Camera;
use fiberpencil::frame::Renderer;
use fiberpencil::settings::Settings;
use fiberpencil::slices::{Anatomy, Axis, Colormap, SliceAt, SliceStyle};
use glam::{Mat4, Vec3};

fn template() -> PathBuf {
    common::data("MNI152_2009_template.nii.gz")
}

fn fixture() -> serde_json::Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/slices/template.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The pixel (column, row from the top) where `p` projects in a `w` x `h` view of `camera`.
fn project(camera: &Camera, w: u32, h: u32, p: Vec3) -> (usize, usize) {
    let mvp = Mat4::from_cols_array_2d(&camera.uniform(w as f32 / h as f32).model_view_projection);
    let c = mvp * p.extend(1.0);
    let (x, y) = (c.x / c.w, c.y / c.w);
    (((x + 1.0) * 0.5 * w as f32) as usize, ((y + 1.0) * 0.5 * h as f32) as usize)
}

/// The camera that looks at `axis`'s plane from its positive side.
fn facing(axis: Axis, aabb: (Vec3, Vec3)) -> Camera {
    let (azimuth, elevation) = match axis {
        Axis::Sagittal => (0.0, 0.0),
        Axis::Coronal => (90.0, 0.0),
        Axis::Axial => (0.0, 89.0),
    };
    Camera::framing(aabb.0, aabb.1, azimuth, elevation, 1.0)
}

fn pixel(rgba: &[u8], w: u32, (x, y): (usize, usize)) -> [u8; 3] {
    let i = (y * w as usize + x) * 4;
    [rgba[i], rgba[i + 1], rgba[i + 2]]
}

/// On a plane of each orientation, the pixel where a voxel's centre (as
/// nibabel places it) projects shows its value through the default window
/// (numpy's 2nd and 98th percentiles of the voxels that hold data, within
/// one unit) in grey: within 2 of 255, plus a tenth of how much the 3x3x3
/// voxels around it vary (at 8 pixels a millimetre, the pixel's centre is
/// within a sixteenth of a voxel of the voxel's), SSAO and the pencil
/// style on. Two fibers at the corners frame the view, off the points.
#[test]
fn slices_show_the_template_where_nibabel_puts_its_voxels() {
    let anatomy = Anatomy::load(&template()).unwrap();
    let fixture = fixture();
    let window = &fixture["window"];
    let (lo, hi) = (window[0].as_f64().unwrap() as f32, window[1].as_f64().unwrap() as f32);
    assert!((anatomy.default_window.0 - lo).abs() <= 1.0 && (anatomy.default_window.1 - hi).abs() <= 1.0);
    let gpu = common::gpu();
    let (w, h) = (400u32, 400u32);
    for axis in Axis::ALL {
        let plane = &fixture["planes"][axis.name()];
        let mm = plane["mm"].as_f64().unwrap() as f32;
        let points: Vec<(Vec3, f32, f32)> = plane["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let w: Vec<f32> = p["world"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
                (Vec3::new(w[0], w[1], w[2]), p["value"].as_f64().unwrap() as f32, p["spread"].as_f64().unwrap() as f32)
            })
            .collect();
        assert!(points.iter().all(|p| p.0[axis.index()] == mm));
        // Two short fibers 5 mm in front of the plane, beyond the points' corners.
        let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &points {
            min = min.min(p.0);
            max = max.max(p.0);
        }
        let mut toward = Vec3::ZERO;
        toward[axis.index()] = 5.0;
        let out = Vec3::splat(6.0) - toward.abs() * 6.0 / 5.0;
        let a = min - out + toward;
        let b = max + out + toward;
        let fibers = common::polylines(&[vec![a, a + (b - a) * 0.05], vec![b, b - (b - a) * 0.05]]);
        let scene = common::thick_scene(fibers, 1);
        let slice = anatomy.slice(SliceAt { axis, mm }, &SliceStyle::default()).unwrap();
        let mut r = common::renderer(&gpu, &scene, w, h, 1);
        r.set_slices(std::slice::from_ref(&slice)).unwrap();
        let camera = facing(axis, scene.aabb);
        let (rgba, _) = common::draw(&mut r, &scene, &camera, &Settings::pencil());
        let view = camera.holding(&slice.corners());
        let mm_per_pixel = view.centre_pixel_mm(w, h);
        assert!(mm_per_pixel < 0.14, "{}: {mm_per_pixel} mm a pixel", axis.name());
        for (p, value, spread) in points {
            let expected = ((value - lo) / (hi - lo)).clamp(0.0, 1.0) * 255.0;
            let tolerance = 2.0 + 0.1 * 255.0 * spread / (hi - lo);
            let got = pixel(&rgba, w, project(&view, w, h, p));
            assert!(got[0] == got[1] && got[1] == got[2], "{} at {p}: {got:?} is not grey", axis.name());
            assert!(
                (got[0] as f32 - expected).abs() <= tolerance,
                "{} at {p}: grey {} for value {value}, expected {expected:.1} +- {tolerance:.1}",
                axis.name(),
                got[0]
            );
        }
    }
    common::assert_no_validation_messages(&gpu);
}

/// A sagittal slice at x = 6 seen from the right: a fiber at x = +20 is
/// drawn over it, one at x = -20 is hidden (its pixels show the slice),
/// and without the slice both are drawn. In both modes and both kinds of
/// post passes.
#[test]
fn fibers_in_front_hide_a_slice_and_fibers_behind_are_hidden() {
    let anatomy = Anatomy::load(&template()).unwrap();
    let slice = anatomy.slice(SliceAt { axis: Axis::Sagittal, mm: 6.0 }, &SliceStyle::default()).unwrap();
    let line = |x: f32, z: f32| (0..=20).map(|i| Vec3::new(x, -50.0 + 4.0 * i as f32, z)).collect::<Vec<_>>();
    let (front, behind) = (line(20.0, 30.0), line(-20.0, 0.0));
    let fibers = common::polylines(&[front.clone(), behind.clone()]);
    let scene = common::thick_scene(fibers, 1);
    let gpu = common::gpu();
    let (w, h) = (320u32, 240u32);
    let camera = Camera::framing(Vec3::new(-20.0, -60.0, -10.0), Vec3::new(20.0, 40.0, 40.0), 0.0, 0.0, 1.0);
    let colourful = |c: [u8; 3]| c.iter().max().unwrap() - c.iter().min().unwrap() > 40;
    use fiberpencil::settings::{Mode, Post};
    for (mode, post) in [
        (Mode::Thesis, Post::Fragment),
        (Mode::Fused, Post::Fragment),
        (Mode::Thesis, Post::Compute),
        (Mode::Fused, Post::Compute),
    ] {
        let settings = Settings { mode, post, ..Settings::pencil() };
        let mut r: Renderer = common::renderer(&gpu, &scene, w, h, 1);
        let (without, _) = common::draw(&mut r, &scene, &camera, &settings);
        r.set_slices(std::slice::from_ref(&slice)).unwrap();
        let (with, _) = common::draw(&mut r, &scene, &camera, &settings);
        let view = camera.holding(&slice.corners());
        // The middle points of each line, where nothing else is near.
        for (points, hidden) in [(&front, false), (&behind, true)] {
            for p in &points[6..15] {
                let at = project(&view, w, h, *p);
                let (a, b) = (pixel(&without, w, at), pixel(&with, w, at));
                assert!(colourful(a), "{mode:?} {post:?}: the fiber at {p} is not drawn without the slice: {a:?}");
                if hidden {
                    assert!(
                        b[0] == b[1] && b[1] == b[2] && b[0] > 0,
                        "{mode:?} {post:?}: the fiber at {p} behind the slice shows: {b:?}"
                    );
                } else {
                    assert_eq!(a, b, "{mode:?} {post:?}: the fiber at {p} in front of the slice changed");
                }
            }
        }
        // Where the behind fiber was, the slice's own colour (its grey through the window),
        // within 12 of 255: measured 7.6, the pixel's centre up to half a pixel from the
        // point, where the template's grey changes.
        let p = behind[10];
        let value = anatomy.sample(Vec3::new(6.0, p.y, p.z).as_dvec3()).unwrap();
        let (lo, hi) = anatomy.default_window;
        let expected = ((value - lo) / (hi - lo)).clamp(0.0, 1.0) * 255.0;
        let got = pixel(&with, w, project(&view, w, h, p))[0] as f32;
        assert!(
            (got - expected).abs() <= 12.0,
            "{mode:?} {post:?}: slice grey {got} where the volume gives {expected}"
        );
    }
    common::assert_no_validation_messages(&gpu);
}

/// What the colour map does to a slice's texels, and that opacity does not
/// (the GPU mixes the slice over what is behind it).
#[test]
fn colour_maps_and_opacity_colour_the_slices() {
    let anatomy = Anatomy::load(&template()).unwrap();
    let at = SliceAt { axis: Axis::Axial, mm: 10.0 };
    let grey = anatomy.slice(at, &SliceStyle::default()).unwrap();
    let hot = anatomy.slice(at, &SliceStyle { colormap: Colormap::Hot, ..Default::default() }).unwrap();
    let faded = anatomy.slice(at, &SliceStyle { opacity: 0.25, ..Default::default() }).unwrap();
    assert_eq!((grey.opacity, faded.opacity), (1.0, 0.25));
    let opaque = grey.texels.iter().filter(|t| t[3] == 255).count();
    assert!(opaque > 10_000, "{opaque} texels hold data");
    for ((g, h), f) in grey.texels.iter().zip(&hot.texels).zip(&faded.texels) {
        assert_eq!(g[3], h[3]);
        if g[3] == 255 {
            // Hot's red leads: never below the grey.
            assert!(h[0] >= g[0].saturating_sub(1), "{g:?} {h:?}");
            // Opacity is the GPU's: the same colours.
            assert_eq!(f, g);
        }
    }
    // A window that puts every value above its top: white wherever there is data.
    let white = anatomy.slice(at, &SliceStyle { window: Some((-2.0, -1.0)), ..Default::default() }).unwrap();
    assert!(white.texels.iter().all(|t| t[3] == 0 || t[..3] == [255, 255, 255]));
}

/// Bad volumes and slices: one sentence, a non-zero exit, no picture.
#[test]
fn bad_volumes_and_slices_get_one_sentence() {
    let scratch = std::env::temp_dir().join(format!("fiberpencil-slices-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let four_d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/nifti/four-d.nii.gz");
    let truncated = scratch.join("truncated.nii.gz");
    let bytes = std::fs::read(template()).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let template = template();
    let t = template.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--volume", four_d.to_str().unwrap(), "--volume-index", "2"], "holds 2 volumes, 0 to 1"),
        (vec!["--volume", truncated.to_str().unwrap()], "gzip stream is broken"),
        (vec!["--volume", scratch.to_str().unwrap()], "it is a folder"),
        (vec!["--volume", t, "--slices", "axial:300"], "misses the volume, which spans z = -78.5 to 114.5 mm"),
        (vec!["--volume", t, "--slices", "axial:1,axial:2"], "the axial slice is given twice"),
        (vec!["--volume", t, "--slices", "oblique:1"], "not a plane"),
        (vec!["--volume", t, "--slice-window", "9:1"], "LOW below HIGH"),
        (vec!["--slices", "axial:1"], "--volume"),
    ];
    for (args, want) in cases {
        let out_png = scratch.join("out.png");
        let out = common::fiberpencil()
            .arg("render")
            .args(&args)
            .args(["--size", "64x48", "-o", out_png.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err:?} does not say {want:?}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!out_png.exists(), "{args:?} wrote a picture");
    }
    std::fs::remove_dir_all(&scratch).unwrap();
}
