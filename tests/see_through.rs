//! See-through slices (src/passes/slices.rs): below opacity 1 a slice
//! shows the fibers behind it, its colour mixed over them by its opacity,
//! and the fibers keep their look; at 1 it hides them. Every mode and post
//! pass, through the library's session, the validation layer on.

mod common;

use fiberpencil::fibers::{Fibers, Scalar};
use fiberpencil::gpu::GpuOptions;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::session::{Look, Session, View};
use fiberpencil::settings::{Mode, Post, Settings};
use fiberpencil::slices::{Anatomy, Axis, SliceAt, SliceStyle};
use glam::Vec3;

const SIZE: (u32, u32) = (120, 120);

/// A fiber over an axial slice at z = 0 and one under it, seen from
/// above: the one under in level 2, so that hiding it keeps the camera.
/// The volume: 40 mm a side of 2 mm voxels, one value inside (one colour).
fn scene(scratch: &common::Scratch) -> Scene {
    let over: Vec<Vec3> = (0..21).map(|i| Vec3::new(i as f32 * 3.0 - 30.0, 8.0, 10.0)).collect();
    let under: Vec<Vec3> = (0..21).map(|i| Vec3::new(-8.0, i as f32 * 3.0 - 30.0, -10.0)).collect();
    let mut fibers: Fibers = common::polylines(&[over, under]);
    fibers.fiber_scalars = vec![Scalar { name: "uncertainty".into(), values: vec![0.0, 1.0] }];
    let options = SceneOptions { levels: Some(2), radius: Some(2.0), ..SceneOptions::pencil() };
    let mut scene = Scene::new(fibers, &options).unwrap();
    let srow = [[2.0, 0.0, 0.0, -40.0], [0.0, 2.0, 0.0, -40.0], [0.0, 0.0, 2.0, -40.0]];
    let nifti = common::nifti_u8([40, 40, 40, 1], srow, |i, j, _| if (i + j) % 2 == 0 { 100 } else { 200 });
    let path = scratch.write("volume.nii", nifti);
    scene.volume = Some(std::sync::Arc::new(Anatomy::load(&path).unwrap()));
    scene
}

fn look(mode: Mode, post: Post, opacity: f32) -> Look {
    Look {
        settings: Settings { mode, post, ..Settings::pencil() },
        slices: Some(vec![SliceAt { axis: Axis::Axial, mm: 0.0 }]),
        slice_style: SliceStyle { opacity, ..SliceStyle::default() },
        ..Look::default()
    }
}

fn differing(a: &[u8], b: &[u8]) -> Vec<usize> {
    (0..a.len() / 4).filter(|&i| a[i * 4..i * 4 + 3] != b[i * 4..i * 4 + 3]).collect()
}

#[test]
fn a_slice_below_opacity_1_shows_the_fibers_behind_it() {
    let scratch = common::Scratch::new("see-through");
    let mut scene = scene(&scratch);
    let mut session = Session::new(&GpuOptions { validation: true, ..GpuOptions::from_env() }).unwrap();
    let view = View { size: SIZE, elevation: 90.0, ..View::default() };
    let mut draw = |scene: &Scene, look: &Look| session.render(scene, &view, look).unwrap().rgba;
    for (mode, post) in [
        (Mode::Fused, Post::Fragment),
        (Mode::Fused, Post::Compute),
        (Mode::Thesis, Post::Fragment),
        (Mode::Thesis, Post::Compute),
    ] {
        let what = format!("{mode:?} {post:?}");
        // Where the fiber under the slice lies: its pixels (and their outline) with the slice unseen.
        scene.levels[0].shown = false;
        let under_alone = draw(&scene, &look(mode, post, 0.0));
        scene.levels[0].shown = true;
        let background = [255u8, 255, 255];
        let under: Vec<bool> = under_alone.chunks_exact(4).map(|p| p[..3] != background).collect();
        assert!(under.iter().filter(|&&u| u).count() > 200, "{what}: the fiber under is drawn");

        let (clear, half, opaque) = (
            draw(&scene, &look(mode, post, 0.0)),
            draw(&scene, &look(mode, post, 0.5)),
            draw(&scene, &look(mode, post, 1.0)),
        );
        scene.levels[1].shown = false;
        let (half_without, opaque_without) =
            (draw(&scene, &look(mode, post, 0.5)), draw(&scene, &look(mode, post, 1.0)));
        scene.levels[1].shown = true;

        // Opaque, the slice hides the fiber under it: nothing changes without it.
        assert!(differing(&opaque, &opaque_without).is_empty(), "{what}: an opaque slice shows what is under it");
        // Half seen through, the fiber under changes the picture where it lies, and only there.
        let changed = differing(&half, &half_without);
        assert!(changed.len() > 100, "{what}: only {} pixels show the fiber under the slice", changed.len());
        assert!(changed.iter().all(|&i| under[i]), "{what}: a pixel away from the fiber under changed");
        // And it keeps its look: each of its pixels is half what is drawn with the slice unseen
        // and half the slice (which the picture without it shows half over white).
        let mut worst = 0.0f32;
        for &i in &changed {
            for k in 0..3 {
                let slice = 2.0 * half_without[i * 4 + k] as f32 - 255.0;
                let want = (clear[i * 4 + k] as f32 + slice) / 2.0;
                worst = worst.max((half[i * 4 + k] as f32 - want).abs());
            }
        }
        eprintln!("{what}: {} pixels show the fiber under the slice, at most {worst}/255 off the mix", changed.len());
        assert!(worst <= 1.5, "{what}: a pixel under the slice is {worst}/255 off half the slice, half the fiber");
        // The fiber over the slice is drawn alike at every opacity.
        scene.levels[1].shown = false;
        let over_alone = draw(&scene, &look(mode, post, 0.0));
        scene.levels[1].shown = true;
        let over: Vec<bool> = over_alone.chunks_exact(4).map(|p| p[..3] != background).collect();
        let moved = differing(&clear, &half).into_iter().filter(|&i| over[i] && !under[i]).count();
        assert_eq!(moved, 0, "{what}: {moved} pixels of the fiber over the slice change with its opacity");
    }
}
