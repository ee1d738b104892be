//! The library's session: what it keeps uploaded never shows in a picture
//! (a scene drawn after another, a volume after another, sizes and
//! G-buffer formats in turn, each picture as a fresh session draws it),
//! its pictures are `render`'s, and two sessions on two threads draw what
//! they draw alone. The validation layer is on, and a message fails the
//! picture that caused it.

mod common;

use std::sync::Arc;

use fiberpencil::gpu::GpuOptions;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::session::{Look, Session, Source, View};
use fiberpencil::settings::{GBuffer, Settings};
use fiberpencil::slices::Anatomy;

fn session() -> Session {
    Session::new(&GpuOptions { validation: true, ..GpuOptions::from_env() }).expect("a device with validation")
}

fn bundle() -> Scene {
    Scene::load(Source::File { path: common::data("ukf_seeds_tc.vtk"), tsf: None }, &SceneOptions::pencil())
        .expect("the bundle loads")
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    assert_eq!(a.len(), b.len());
    a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| p != q).count()
}

/// What a fresh session draws of `scene` in `view` and `look`.
fn fresh(scene: &Scene, view: &View, look: &Look) -> Vec<u8> {
    session().render(scene, view, look).expect("a picture").rgba
}

#[test]
fn what_a_session_keeps_never_shows_in_a_picture() {
    let (a, b) = (bundle(), Scene::load(Source::Embedded, &SceneOptions::pencil()).expect("the embedded scene"));
    let thesis = Look { settings: Settings::default(), gbuffer: GBuffer::Rgba16f, ..Look::default() };
    let cases = [
        (&a, View { size: (96, 64), ..View::default() }, Look::default()),
        (&b, View { size: (96, 64), azimuth: 90.0, ..View::default() }, Look::default()),
        (&a, View { size: (80, 80), elevation: 30.0, ..View::default() }, thesis.clone()),
        (&b, View { size: (96, 64), roll: 20.0, ..View::default() }, thesis),
        (&a, View { size: (96, 64), ..View::default() }, Look::default()),
    ];
    let mut session = session();
    let mut pictures = Vec::new();
    for (scene, view, look) in &cases {
        let picture = session.render(scene, view, look).expect("a picture");
        assert_eq!(differing(&picture.rgba, &fresh(scene, view, look)), 0, "{view:?}");
        pictures.push(picture.rgba);
    }
    // The same picture again after three others, and the looks do differ.
    assert_eq!(pictures[0], pictures[4]);
    assert!(differing(&pictures[1], &pictures[3]) > 0);
}

#[test]
fn a_volume_after_another_is_drawn_as_its_own() {
    let template = Anatomy::load(&common::data("MNI152_2009_template.nii.gz")).expect("the template loads");
    let view = View { size: (120, 90), azimuth: 200.0, elevation: 60.0, ..View::default() };
    let look = Look::default();
    let mut session = session();
    let mut pictures = Vec::new();
    for shift in [0.0, 20.0] {
        // A scene and a volume of their own each time, the last ones gone,
        // as a script that loads subject after subject does.
        let mut volume = template.volume.clone();
        volume.affine.w_axis.y += shift;
        let mut scene = Scene::load(Source::Embedded, &SceneOptions::pencil()).expect("the embedded scene");
        scene.volume = Some(Arc::new(Anatomy::new(volume).expect("a volume")));
        let picture = session.render(&scene, &view, &look).expect("a picture");
        assert_eq!(differing(&picture.rgba, &fresh(&scene, &view, &look)), 0);
        pictures.push(picture.rgba);
    }
    assert!(differing(&pictures[0], &pictures[1]) > 0, "the second volume was drawn as the first");
}

#[test]
fn two_sessions_on_two_threads_draw_what_they_draw_alone() {
    let scene = Arc::new(bundle());
    let draw = |scene: Arc<Scene>, azimuth: f32| {
        let mut session = session();
        (0..3)
            .map(|i| {
                let view = View { size: (96, 64), azimuth: azimuth + 15.0 * i as f32, ..View::default() };
                session.render(&scene, &view, &Look::default()).expect("a picture").rgba
            })
            .collect::<Vec<_>>()
    };
    let alone = [draw(scene.clone(), 0.0), draw(scene.clone(), 60.0)];
    let together: Vec<Vec<Vec<u8>>> = std::thread::scope(|s| {
        let threads: Vec<_> = [0.0, 60.0]
            .map(|azimuth| {
                let scene = scene.clone();
                s.spawn(move || draw(scene, azimuth))
            })
            .into_iter()
            .collect();
        threads.into_iter().map(|t| t.join().expect("the thread draws")).collect()
    });
    assert_eq!(together, alone);
    assert!(differing(&alone[0][0], &alone[1][0]) > 0);
}

#[test]
fn a_sessions_picture_is_renders() {
    let dir = std::env::temp_dir().join(format!("fiberpencil-session-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let out = dir.join("bundle.png");
    let file = common::data("ukf_seeds_tc.vtk");
    let run = common::fiberpencil()
        .arg("render")
        .arg(&file)
        .args(["--size", "120x90", "--azimuth", "40", "--kernel", "5", "-o"])
        .arg(&out)
        .output()
        .expect("render runs");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let (w, h, expected) = common::png(&out);
    let mut look = Look::default();
    look.settings.kernel_size = 2;
    let view = View { size: (w, h), azimuth: 40.0, ..View::default() };
    let picture = session().render(&bundle(), &view, &look).expect("a picture");
    assert_eq!(differing(&picture.rgba, &expected), 0);
    let _ = std::fs::remove_dir_all(&dir);
}
