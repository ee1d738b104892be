//! Loading real files, the same fibers in several VTK encodings, and
//! malformed input.

mod common;

use std::path::Path;

use fiberpencil::fibers::{self, uncertainty, Fibers};
use fiberpencil::Error;

fn parse(bytes: &[u8]) -> fiberpencil::Result<Fibers> {
    fibers::load_bytes(Path::new("test.vtk"), bytes)
}

#[test]
fn real_files_have_their_known_counts() {
    let stroke = fibers::load(&common::data("stroke.trk.gz")).unwrap();
    assert_eq!((stroke.len(), stroke.points.len()), (36_763, 237_468));
    assert_eq!(stroke, fibers::load_default_scene().unwrap(), "embedded scene differs from data/");
    // nibabel's RAS+ bounding box of this file.
    let (lo, hi) = stroke.bounds();
    for (got, want) in lo.to_array().iter().chain(&hi.to_array()).zip([-65.6, -105.5, -77.1, 64.7, 71.8, 75.1]) {
        assert!((got - want).abs() < 0.06, "bounds {lo} {hi}");
    }
    let ukf = common::ukf();
    assert_eq!((ukf.len(), ukf.points.len()), (98, 30_662));
    let names: Vec<&str> = ukf.point_scalars.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["NormalizedSignalEstimationError", "EstimatedUncertainty"]);
    let (values, source) = uncertainty::uncertainty(&ukf, None).unwrap();
    assert_eq!(source, uncertainty::Source::PointScalarMean("EstimatedUncertainty".into()));
    let first = &ukf.point_scalars[1].values[ukf.offsets[0]..ukf.offsets[1]];
    let mean = first.iter().map(|&v| v as f64).sum::<f64>() / first.len() as f64;
    assert!((values[0] as f64 - mean).abs() < 1e-3 * mean.abs().max(1.0));
}

#[test]
fn ascii_and_binary_vtk_of_the_same_fibers_read_alike() {
    let binary = common::ukf();
    let legacy = parse(common::write_vtk_ascii_legacy(&binary).as_bytes()).unwrap();
    let v51 = parse(common::write_vtk_ascii_51(&binary).as_bytes()).unwrap();
    let b51 = parse(&common::write_vtk_binary_51(&binary)).unwrap();
    for (name, other) in [("ascii 3.0", &legacy), ("ascii 5.1", &v51), ("binary 5.1", &b51)] {
        assert_eq!(other.offsets, binary.offsets, "{name}");
        let worst = other.points.iter().zip(&binary.points).map(|(a, b)| a.distance(*b)).fold(0.0, f32::max);
        assert!(worst < 1e-4, "{name}: points differ by {worst}");
    }
    assert_eq!(legacy.point_scalars.len(), 2);
    for (a, b) in legacy.point_scalars.iter().zip(&binary.point_scalars) {
        assert_eq!(a.name, b.name);
        assert!(a.values.iter().zip(&b.values).all(|(x, y)| (x - y).abs() <= 1e-6 * y.abs().max(1.0)));
    }
}

#[test]
fn cell_scalars_and_a_named_scalar() {
    let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 1 0 0 0 1 0 0 2 0\n\
                LINES 2 6\n2 0 1\n2 2 3\nCELL_DATA 2\nSCALARS conf float 1\nLOOKUP_TABLE default\n0.25 0.75\n";
    let f = parse(text.as_bytes()).unwrap();
    assert_eq!(f.fiber_scalars[0].values, [0.25, 0.75]);
    let (values, _) = uncertainty::uncertainty(&f, Some("conf")).unwrap();
    assert_eq!(values, [0.25, 0.75]);
    match uncertainty::uncertainty(&f, Some("FA")) {
        Err(e @ Error::UnknownScalar { .. }) => assert!(e.to_string().contains("conf"), "{e}"),
        other => panic!("{other:?}"),
    }
}

fn expect_format_error(bytes: &[u8], what: &str) {
    match parse(bytes) {
        Err(Error::Format { .. }) | Err(Error::NoFibers { .. }) => {}
        other => panic!("{what}: expected a format error, got {other:?}"),
    }
}

#[test]
fn malformed_vtk_gives_errors_not_panics() {
    let good = std::fs::read(common::data("ukf_seeds_tc.vtk")).unwrap();
    // Truncated anywhere: inside the header, the points, the lines, the scalars.
    for cut in (0..good.len()).step_by(good.len() / 97).chain([20, 60, 80, good.len() - 6]) {
        match parse(&good[..cut]) {
            Err(_) => {}
            Ok(f) => panic!("truncated at {cut} of {} bytes, yet read {} fibers", good.len(), f.len()),
        }
    }
    let header = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n";
    expect_format_error(format!("{header}POINTS 1000000000000 float\n0 0 0\n").as_bytes(), "huge point count");
    expect_format_error(
        format!("{header}POINTS 3 float\n0 0 0 1 1 1 2 2 2\nLINES 1 9\n8 0 1 2\n").as_bytes(),
        "cell larger than data",
    );
    expect_format_error(
        format!("{header}POINTS 2 float\n0 0 0 1 1 1\nLINES 1 3\n2 0 7\n").as_bytes(),
        "index out of range",
    );
    expect_format_error(
        format!("{header}POINTS 5 float\n0 0 0 1 1 1\nLINES 1 3\n2 0 1\n").as_bytes(),
        "fewer points than declared",
    );
    expect_format_error(format!("{header}POINTS 2 float\n0 0 0 1 1 1\n").as_bytes(), "no lines");
    expect_format_error(format!("{header}POINTS 0 float\nLINES 0 0\n").as_bytes(), "no fibers");
    expect_format_error(b"not a fiber file at all", "wrong magic");
    expect_format_error(b"", "empty");
    // NaN coordinates, written in binary where the parser cannot refuse them.
    let mut nan = common::write_vtk_binary_51(&common::ukf());
    let at = nan.windows(6).position(|w| w == b"float\n").unwrap() + 6;
    nan[at..at + 4].copy_from_slice(&f32::NAN.to_be_bytes());
    match parse(&nan) {
        Err(e @ Error::Format { .. }) => assert!(e.to_string().contains("point 0"), "{e}"),
        other => panic!("NaN coordinate: {other:?}"),
    }
}

#[test]
fn malformed_trk_gives_errors_not_panics() {
    let mut gz = Vec::new();
    use std::io::Read;
    flate2::read::GzDecoder::new(fibers::DEFAULT_SCENE).read_to_end(&mut gz).unwrap();
    let path = Path::new("test.trk");
    for cut in [0, 5, 999, 1000 + 3, 1000 + 4 + 12 * 5, gz.len() / 2, gz.len() - 1] {
        if cut == 1000 {
            continue;
        }
        assert!(fibers::load_bytes(path, &gz[..cut]).is_err(), "truncated at {cut}");
    }
    let mut huge = gz.clone();
    huge[1000..1004].copy_from_slice(&i32::MAX.to_le_bytes());
    assert!(matches!(fibers::load_bytes(path, &huge), Err(Error::Format { .. })));
    let mut version = gz.clone();
    version[992..996].copy_from_slice(&7i32.to_le_bytes());
    assert!(fibers::load_bytes(path, &version).unwrap_err().to_string().contains("version 7"));
    let mut nan = gz[..1000 + 4 + 12 * 5].to_vec();
    nan[1000..1004].copy_from_slice(&5i32.to_le_bytes());
    nan[1004..1008].copy_from_slice(&f32::NAN.to_le_bytes());
    nan[988..992].copy_from_slice(&0i32.to_le_bytes());
    assert!(fibers::load_bytes(path, &nan).unwrap_err().to_string().contains("finite"));
    let broken_gzip = &fibers::DEFAULT_SCENE[..fibers::DEFAULT_SCENE.len() / 2];
    let file = std::env::temp_dir().join(format!("fiberpencil-broken-{}.trk.gz", std::process::id()));
    std::fs::write(&file, broken_gzip).unwrap();
    let err = fibers::load(&file).unwrap_err().to_string();
    std::fs::remove_file(&file).unwrap();
    assert!(err.contains("gzip") || err.contains("ends"), "{err}");
}

#[test]
fn bundle_distance_is_small_inside_a_tight_bundle() {
    // Two parallel bundles 50 mm apart: each fiber's distance to its bundle's mean is its own offset.
    let mut f = Fibers { offsets: vec![0], ..Default::default() };
    for (bundle, x) in [(0.0f32, 0.0f32), (50.0, 0.0)] {
        for k in 0..5 {
            let dx = x + k as f32 * 0.5;
            for t in 0..10 {
                f.points.push(glam::Vec3::new(bundle + dx, t as f32 * 3.0, 0.0));
            }
            f.offsets.push(f.points.len());
        }
    }
    let (values, bundles) = uncertainty::bundle_distance(&f);
    assert_eq!(bundles, 2);
    for (i, v) in values.iter().enumerate() {
        let want = ((i % 5) as f32 * 0.5 - 1.0).abs();
        assert!((v - want).abs() < 1e-4, "fiber {i}: {v} vs {want}");
    }
}

/// TRX float32 positions are read in place from the mapped file: a folder's
/// positions file, and a zip's entry where it is stored uncompressed and
/// 4-byte aligned (data/afq_arcuate.trx is); the points are the same as
/// when decoded.
#[test]
fn trx_positions_are_memory_mapped() {
    let formats = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats");
    let folder = fibers::load(&formats.join("fibers_trx")).unwrap();
    assert!(folder.points.is_mapped());
    let zip = fibers::load(&formats.join("fibers.trx")).unwrap();
    assert_eq!(*zip.points, *folder.points);
    let afq = fibers::load(&common::data("afq_arcuate.trx")).unwrap();
    assert!(afq.points.is_mapped());
    // The same zip from memory (no mapping) decodes the same points.
    let bytes = std::fs::read(common::data("afq_arcuate.trx")).unwrap();
    let decoded = fibers::load_bytes(&common::data("afq_arcuate.trx"), &bytes).unwrap();
    assert!(!decoded.points.is_mapped());
    assert_eq!(decoded, afq);
}
