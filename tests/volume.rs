//! NIfTI volumes against nibabel: tests/data/nifti/ holds volumes written
//! by nibabel 5.5.0 (RAS, LPS-stored and scaled, oblique sform, qform only
//! with qfac -1, no affine code, big-endian, NIfTI-2, 4-D) and three of
//! nibabel's own test volumes, with what nibabel makes of each in
//! expected.json (scripts/nifti-fixtures.py). Affines within 1e-5, voxel
//! values within 1e-5 relative.

mod common;

use std::path::{Path, PathBuf};

use fiberpencil::volume::{self, AffineSource};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nifti")
}

#[test]
fn volumes_read_as_nibabel_reads_them() {
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir().join("expected.json")).unwrap()).unwrap();
    let cases = expected.as_object().unwrap();
    assert_eq!(cases.len(), 11);
    for (name, want) in cases {
        let v = volume::load(&dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(volume::sniff(&dir().join(name)), "{name} is recognised as NIfTI");
        let shape: Vec<usize> =
            want["shape"].as_array().unwrap().iter().map(|d| d.as_u64().unwrap() as usize).collect();
        assert_eq!(v.dims, shape, "{name}");
        assert_eq!(v.datatype, want["datatype"].as_str().unwrap(), "{name}");
        let source = match (want["sform_code"].as_i64().unwrap(), want["qform_code"].as_i64().unwrap()) {
            (s, _) if s != 0 => AffineSource::Sform(s as i32),
            (_, q) if q != 0 => AffineSource::Qform(q as i32),
            _ => AffineSource::Base,
        };
        assert_eq!(v.affine_source, source, "{name}");
        let rows = want["affine"].as_array().unwrap();
        for (r, row) in rows.iter().enumerate() {
            for (c, x) in row.as_array().unwrap().iter().enumerate() {
                let got = v.affine.col(c)[r];
                let x = x.as_f64().unwrap();
                assert!((got - x).abs() < 1e-5, "{name}: affine[{r}][{c}] is {got}, nibabel says {x}");
            }
        }
        for pick in want["voxels"].as_array().unwrap() {
            let ijk: Vec<usize> = pick[0].as_array().unwrap().iter().map(|d| d.as_u64().unwrap() as usize).collect();
            let x = pick[1].as_f64().unwrap();
            let got = v.at(ijk[0], ijk[1], ijk[2]) as f64;
            assert!((got - x).abs() <= 1e-5 * x.abs().max(1.0), "{name}: voxel {ijk:?} is {got}, nibabel says {x}");
        }
    }
}

/// The same one-sentence errors as fiber files: truncated data, a header
/// that is cut short, impossible dimensions, a NaN affine, an unknown data
/// type; and not NIfTI at all.
#[test]
fn broken_volumes_are_one_sentence() {
    let good = std::fs::read(dir().join("ras.nii")).unwrap();
    let scratch = std::env::temp_dir().join(format!("fiberpencil-volume-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let path = scratch.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    };
    let with = |at: usize, value: &[u8]| {
        let mut b = good.clone();
        b[at..at + value.len()].copy_from_slice(value);
        b
    };
    let cases: Vec<(PathBuf, &str)> = vec![
        (write("truncated.nii", &good[..good.len() - 10]), "it is truncated"),
        (write("short.nii", &good[..200]), "shorter than a NIfTI header"),
        (write("dims.nii", &with(40, &9i16.to_le_bytes())), "1 to 7 dimensions"),
        (write("negative.nii", &with(42, &(-5i16).to_le_bytes())), "not all positive"),
        (write("nan-affine.nii", &with(280, &f32::NAN.to_le_bytes())), "not finite"),
        (write("datatype.nii", &with(70, &128i16.to_le_bytes())), "data type 128"),
        (write("huge.nii", &with(42, &i16::MAX.to_le_bytes())), "truncated"),
    ];
    for (path, want) in cases {
        let err = volume::load(&path).unwrap_err().to_string();
        assert!(err.contains(want), "{}: {err:?} does not say {want:?}", path.display());
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert!(!volume::sniff(&Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ukf_seeds_tc.vtk")));
    std::fs::remove_dir_all(&scratch).unwrap();
}

/// `info` on a volume: its size, voxel size, affine and value range.
#[test]
fn info_describes_a_volume() {
    let out = common::fiberpencil().args(["info", dir().join("lps-scaled.nii.gz").to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for want in
        ["NIfTI-1 volume, int16", "voxels: 5 x 6 x 7", "voxel size: 1.0000 x 1.0000 x 1.5000 mm", "Sform(2)", "-1.0000"]
    {
        assert!(text.contains(want), "{text} lacks {want:?}");
    }
}
