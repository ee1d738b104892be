//! The computed uncertainty's bundles are dipy's: QuickBundles on the
//! streamlines of tests/data/quickbundles (made by
//! scripts/quickbundles-fixtures.py with dipy 1.12.1) finds the clusters
//! dipy found, fiber for fiber, at three thresholds, and each fiber's
//! distance to its cluster's centroid is dipy's. Needs no GPU.

use fiberpencil::fibers::{self, uncertainty};

/// A fixture's values, a line each after its comment.
fn dipy_values<T: std::str::FromStr<Err: std::fmt::Debug>>(name: &str) -> Vec<T> {
    let path = format!("{}/tests/data/quickbundles/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().filter(|l| !l.starts_with('#')).map(|l| l.parse().unwrap()).collect()
}

fn dipy_labels(threshold: u32) -> Vec<u32> {
    dipy_values(&format!("labels-{threshold}mm.txt"))
}

fn fixture() -> fibers::Fibers {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/quickbundles/streamlines.vtk.gz");
    fibers::load(&path).unwrap()
}

#[test]
fn quickbundles_finds_the_bundles_dipy_finds() {
    let fibers = fixture();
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

/// The uncertainty each fiber gets, its distance to its bundle's centroid,
/// is dipy's MDF distance (12 points) to the centroid of its QuickBundles
/// cluster at 10 mm, within 1e-5 mm (the fixture has 6 decimals; measured
/// 1.4e-6).
#[test]
fn each_fibers_uncertainty_is_dipys_distance_to_its_bundle() {
    let fibers = fixture();
    let want: Vec<f64> = dipy_values("distances-10mm.txt");
    let (values, bundles) = uncertainty::bundle_distance(&fibers);
    assert_eq!(uncertainty::BUNDLE_THRESHOLD_MM, 10.0);
    assert_eq!(bundles as u32, dipy_labels(10).iter().max().unwrap() + 1);
    assert_eq!(values.len(), want.len());
    for (i, (&v, w)) in values.iter().zip(&want).enumerate() {
        assert!((v as f64 - w).abs() <= 1e-5, "fiber {i}: {v} mm, dipy {w} mm");
    }
}
