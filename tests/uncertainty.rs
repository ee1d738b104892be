//! The computed uncertainty's bundles are dipy's: QuickBundles on the
//! streamlines of tests/data/quickbundles (made by
//! scripts/quickbundles-fixtures.py with dipy 1.12.1) finds the clusters
//! dipy found, fiber for fiber, at three thresholds. Needs no GPU.

use fiberpencil::fibers::{self, uncertainty};

fn dipy_labels(threshold: u32) -> Vec<u32> {
    let path = format!("{}/tests/data/quickbundles/labels-{threshold}mm.txt", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().filter(|l| !l.starts_with('#')).map(|l| l.parse().unwrap()).collect()
}

#[test]
fn quickbundles_finds_the_bundles_dipy_finds() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/quickbundles/streamlines.vtk.gz");
    let fibers = fibers::load(&path).unwrap();
    assert_eq!(fibers.len(), 5596);
    for threshold in [5, 10, 20] {
        let want = dipy_labels(threshold);
        let mut seen = 0;
        let bundles = uncertainty::quickbundles(&fibers, threshold as f64, &mut |n| seen = n);
        assert_eq!(seen, fibers.len(), "progress reached the end");
        let differ = bundles.member.iter().zip(&want).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "{differ} of {} fibers in another cluster than dipy's at {threshold} mm", want.len());
        assert_eq!(bundles.centroids.len() as u32, want.iter().max().unwrap() + 1);
    }
}

#[test]
fn the_embedded_scene_gets_one_distance_per_fiber() {
    let fibers = fibers::load_default_scene().unwrap();
    let (values, bundles) = uncertainty::bundle_distance(&fibers);
    assert_eq!(values.len(), fibers.len());
    assert!(values.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(bundles > 100 && bundles < fibers.len() / 4, "{bundles} bundles");
}
