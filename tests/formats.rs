//! Every format: the same fibers written by the formats' own tools
//! (scripts/make-test-fibers.py) load alike; real files load with their
//! counts; malformed files give errors, never panics.

mod common;

use std::path::{Path, PathBuf};

use fiberpencil::fibers::{self, tck, uncertainty, Fibers};
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::Error;

fn formats(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats").join(name)
}

struct Truth {
    points: Vec<[f32; 3]>,
    counts: Vec<usize>,
    fa: Vec<f32>,
    confidence: Vec<f32>,
}

fn truth() -> Truth {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(formats("truth.json")).unwrap()).unwrap();
    let floats = |a: &serde_json::Value| a.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect();
    Truth {
        points: v["points"].as_array().unwrap().iter().map(&floats).map(|p: Vec<f32>| [p[0], p[1], p[2]]).collect(),
        counts: v["counts"].as_array().unwrap().iter().map(|c| c.as_u64().unwrap() as usize).collect(),
        fa: floats(&v["fa"]),
        confidence: floats(&v["confidence"]),
    }
}

fn scalar<'a>(list: &'a [fiberpencil::fibers::Scalar], name: &str) -> &'a [f32] {
    &list.iter().find(|s| s.name == name).unwrap_or_else(|| panic!("no scalar {name}")).values
}

/// `f` holds the truth's fibers within `tol` mm, and its scalars where `scalars`.
fn assert_same(name: &str, f: &Fibers, t: &Truth, tol: f32, scalars: bool) {
    let counts: Vec<usize> = f.offsets.windows(2).map(|w| w[1] - w[0]).collect();
    assert_eq!(counts, t.counts, "{name}: fiber lengths");
    let worst = f.points.iter().zip(&t.points).map(|(a, b)| a.distance((*b).into())).fold(0.0, f32::max);
    assert!(worst <= tol, "{name}: points off by {worst} mm");
    if scalars {
        let close = |a: &[f32], b: &[f32]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
        assert!(close(scalar(&f.point_scalars, "fa"), &t.fa), "{name}: fa");
        assert!(close(scalar(&f.fiber_scalars, "confidence"), &t.confidence), "{name}: confidence");
    }
}

#[test]
fn the_same_fibers_load_alike_from_every_format() {
    let t = truth();
    for (file, tol, scalars) in [
        ("fibers.trk", 1e-3, true),
        ("fibers_be.trk", 1e-3, true),
        ("fibers.trx", 1e-4, true),
        ("fibers_f16.trx", 0.07, true),
        ("fibers_trx", 1e-4, true),
        ("fibers_ascii42.vtk", 1e-3, true),
        ("fibers_binary42.vtk", 1e-4, true),
        ("fibers_ascii51.vtk", 1e-3, true),
        ("fibers_binary51.vtk", 1e-4, true),
        ("fibers_ascii.vtp", 1e-4, true),
        ("fibers_binary.vtp", 1e-4, true),
        ("fibers_binary_zlib.vtp", 1e-4, true),
        ("fibers_appended.vtp", 1e-4, true),
        ("fibers_appended_base64.vtp", 1e-4, true),
        ("fibers_appended_zlib.vtp", 1e-4, true),
        ("fibers.tck", 1e-4, false),
    ] {
        let f = fibers::load(&formats(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_same(file, &f, &t, tol, scalars);
    }
    let mut tck = fibers::load(&formats("fibers.tck")).unwrap();
    tck::add_tsf(&mut tck, &formats("fa.tsf")).unwrap();
    assert_eq!(scalar(&tck.point_scalars, "fa"), &t.fa[..]);
    // A .tsf for other tracks does not fit.
    let mut other = fibers::load(&common::data("stroke.trk.gz")).unwrap();
    assert!(matches!(tck::add_tsf(&mut other, &formats("fa.tsf")), Err(Error::Format { .. })));
}

#[test]
fn trackvis_version_1_and_trx_float64_positions() {
    let t = truth();
    // Version 1 has no vox_to_ras: points stay in the file's voxel millimetres.
    let mut v1 = std::fs::read(formats("fibers.trk")).unwrap();
    v1[992..996].copy_from_slice(&1i32.to_le_bytes());
    v1[440..504].fill(0);
    let f = fibers::load_bytes(Path::new("v1.trk"), &v1).unwrap();
    assert!(f.notes[0].starts_with("no vox_to_ras"), "{:?}", f.notes);
    let v2 = fibers::load(&formats("fibers.trk")).unwrap();
    assert_eq!(f.offsets, v2.offsets);
    // x is flipped by the LAS grid: voxel mm x = 2 * (90 - x) / 2 + 1 for a 2 mm voxel.
    let (a, b) = (f.points[0], v2.points[0]);
    assert!((a.y - (b.y + 126.0 + 1.0)).abs() < 1e-3 && (a.x - (90.0 - b.x + 1.0)).abs() < 1e-3, "{a} {b}");
    let f64s = rezip(&std::fs::read(formats("fibers.trx")).unwrap(), |name, data| {
        if name.starts_with("positions") {
            data.chunks_exact(4)
                .flat_map(|c| (f32::from_le_bytes(c.try_into().unwrap()) as f64).to_le_bytes())
                .collect()
        } else {
            data.to_vec()
        }
    });
    let renamed = rezip_as(&f64s, |name| name.replace("positions.3.float32", "positions.3.float64"), |_, d| d.to_vec());
    assert_same("float64 trx", &fibers::load_bytes(Path::new("f64.trx"), &renamed).unwrap(), &t, 1e-4, true);
}

#[test]
fn transforms_and_skipped_cells_are_reported() {
    let trk = fibers::load(&formats("fibers.trk")).unwrap();
    assert!(trk.notes[0].starts_with("applied vox_to_ras [-2.0, 0.0, 0.0, 90.0]"), "{:?}", trk.notes);
    let verts = fibers::load(&formats("fibers_with_vertices.vtk")).unwrap();
    assert_eq!(verts.len(), 7);
    assert!(verts.notes.iter().any(|n| n == "skipped 3 VERTICES cells: only LINES are fibers"), "{:?}", verts.notes);
}

#[test]
fn real_trx_with_groups_as_levels() {
    let f = fibers::load(&common::data("afq_arcuate.trx")).unwrap();
    assert_eq!((f.len(), f.points.len()), (508, 141_447));
    let groups: Vec<(&str, usize)> = f.groups.iter().map(|(n, m)| (n.as_str(), m.len())).collect();
    assert_eq!(groups, [("ARC_L", 486), ("ARC_R", 22)]);
    let scene = Scene::new(f, &SceneOptions::default()).unwrap();
    assert_eq!(scene.source, uncertainty::Source::Groups(vec!["ARC_L".into(), "ARC_R".into()]));
    assert_eq!(scene.thresholds.sizes(&scene.uncertainty), [486, 22]);
}

/// Each malformed variant of `good` gives an error: truncations at many
/// offsets, and the variants given. Every truncation's error must say where
/// (contain one of `places`).
fn assert_all_rejected(name: &str, good: &[u8], variants: &[(&str, Vec<u8>)]) {
    let places: &[&str] = match name.rsplit('.').next() {
        Some("vtk") => &["line ", "byte "],
        Some("vtp") => &["byte "],
        Some("trk") => &["byte"],
        Some("tck") => &["byte ", "header"],
        _ => &["zip", "header.json", "positions", "offsets", "groups/"],
    };
    let path = Path::new(name);
    assert!(fibers::load_bytes(path, good).is_ok(), "{name}: the good file fails");
    let step = (good.len() / 150).max(1);
    for cut in (0..good.len() - 1).step_by(step) {
        // A cut in the line that starts a data section leaves a shorter valid file.
        let line = good[..cut].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let line_end = line + good[line..].iter().position(|&b| b == b'\n').unwrap_or(0);
        let at_section = cut <= line_end
            && [&b"CELL_DATA"[..], b"POINT_DATA", b"METADATA"].iter().any(|k| good[line..].starts_with(k));
        match (fibers::load_bytes(path, &good[..cut]), at_section) {
            (Ok(f), false) => panic!("{name} truncated at {cut} of {} bytes read {} fibers", good.len(), f.len()),
            (Err(e), _) => {
                let e = e.to_string();
                let said = places.iter().chain(&["first bytes"]).any(|p| e.contains(p));
                assert!(cut == 0 || said, "{name} truncated at {cut}: {e:?} does not say where");
            }
            _ => {}
        }
    }
    for (what, bytes) in variants {
        match fibers::load_bytes(path, bytes) {
            Err(Error::Format { .. }) | Err(Error::NoFibers { .. }) => {}
            other => panic!("{name}, {what}: {other:?}"),
        }
    }
}

fn patched(good: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
    let mut b = good.to_vec();
    b[at..at + bytes.len()].copy_from_slice(bytes);
    b
}

fn replaced(good: &[u8], from: &str, to: &str) -> Vec<u8> {
    let text = String::from_utf8_lossy(good).into_owned();
    assert!(text.contains(from), "{from:?} not found");
    let at = good.windows(from.len()).position(|w| w == from.as_bytes()).unwrap();
    [&good[..at], to.as_bytes(), &good[at + from.len()..]].concat()
}

#[test]
fn malformed_files_of_every_format_are_rejected() {
    let read = |n: &str| std::fs::read(formats(n)).unwrap();
    let empty = ("empty", Vec::new());
    let magic = |good: &[u8]| ("wrong magic", patched(good, 0, b"XYZZY"));

    let tck = read("fibers.tck");
    let data = tck.windows(4).position(|w| w == b"END\n").unwrap() + 4;
    let start = String::from_utf8_lossy(&tck[..data])
        .split("file: . ")
        .nth(1)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .parse::<usize>()
        .unwrap();
    assert_all_rejected(
        "fibers.tck",
        &tck,
        &[
            empty.clone(),
            magic(&tck),
            ("NaN in one coordinate", patched(&tck, start, &f32::NAN.to_le_bytes())),
            ("huge data offset", replaced(&tck, &format!("file: . {start}"), "file: . 999999999")),
            ("unknown datatype", replaced(&tck, "Float32LE", "Int8abcde")),
        ],
    );

    let trk = read("fibers.trk");
    assert_all_rejected(
        "fibers.trk",
        &trk,
        &[
            empty.clone(),
            magic(&trk),
            ("huge point count", patched(&trk, 1000, &i32::MAX.to_le_bytes())),
            ("negative point count", patched(&trk, 1000, &(-5i32).to_le_bytes())),
            ("NaN coordinate", patched(&trk, 1004, &f32::NAN.to_le_bytes())),
            ("infinite coordinate", patched(&trk, 1004, &f32::INFINITY.to_le_bytes())),
            ("unknown version", patched(&trk, 992, &3i32.to_le_bytes())),
            ("more fibers declared", patched(&trk, 988, &9i32.to_le_bytes())),
            ("bad header size", patched(&trk, 996, &999i32.to_le_bytes())),
        ],
    );

    let trx = read("fibers.trx");
    let mut variants = vec![empty.clone(), magic(&trx)];
    for (what, from, to) in [
        ("huge vertex count", "\"NB_VERTICES\": 106", "\"NB_VERTICES\": 999999999999"),
        ("more fibers declared", "\"NB_STREAMLINES\": 7", "\"NB_STREAMLINES\": 9"),
    ] {
        variants.push((
            what,
            rezip(&trx, |name, data| if name == "header.json" { replaced(data, from, to) } else { data.to_vec() }),
        ));
    }
    variants.push((
        "NaN position",
        rezip(&trx, |name, data| {
            if name.starts_with("positions") {
                patched(data, 0, &f32::NAN.to_le_bytes())
            } else {
                data.to_vec()
            }
        }),
    ));
    variants.push((
        "offsets out of order",
        rezip(
            &trx,
            |name, data| {
                if name.starts_with("offsets") {
                    patched(data, 4, &1000u32.to_le_bytes())
                } else {
                    data.to_vec()
                }
            },
        ),
    ));
    variants.push((
        "group names a missing fiber",
        rezip(&trx, |name, data| {
            if name.starts_with("groups/left") {
                patched(data, 0, &70u32.to_le_bytes())
            } else {
                data.to_vec()
            }
        }),
    ));
    variants.push((
        "no header",
        rezip(&trx, |name, data| if name == "header.json" { b"{}".to_vec() } else { data.to_vec() }),
    ));
    let variants: Vec<(&str, Vec<u8>)> = variants;
    assert_all_rejected("fibers.trx", &trx, &variants);

    let vtp = read("fibers_appended_zlib.vtp");
    assert_all_rejected(
        "fibers_appended_zlib.vtp",
        &vtp,
        &[empty.clone(), ("wrong compressor", replaced(&vtp, "vtkZLibDataCompressor", "vtkLZ4DataCompressor"))],
    );
    let vtp = read("fibers_binary_zlib.vtp");
    assert_all_rejected("fibers_binary_zlib.vtp", &vtp, std::slice::from_ref(&empty));
    let vtp = read("fibers_ascii.vtp");
    assert_all_rejected("fibers_ascii.vtp", &vtp, std::slice::from_ref(&empty));

    for vtk in ["fibers_binary51.vtk", "fibers_ascii42.vtk"] {
        let good = read(vtk);
        assert_all_rejected(
            vtk,
            &good,
            &[empty.clone(), magic(&good), ("huge point count", replaced(&good, "POINTS 106", "POINTS 999999999999"))],
        );
    }
}

/// The TRX archive with each entry passed through `f`.
fn rezip(good: &[u8], f: impl Fn(&str, &[u8]) -> Vec<u8>) -> Vec<u8> {
    rezip_as(good, str::to_string, f)
}

/// The TRX archive with each entry renamed by `rename` and passed through `f`.
fn rezip_as(good: &[u8], rename: impl Fn(&str) -> String, f: impl Fn(&str, &[u8]) -> Vec<u8>) -> Vec<u8> {
    use std::io::{Read, Write};
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(good)).unwrap();
    let mut out = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).unwrap();
        let name = entry.name().to_string();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        out.start_file(
            rename(&name),
            zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored),
        )
        .unwrap();
        out.write_all(&f(&name, &data)).unwrap();
    }
    out.finish().unwrap().into_inner()
}

#[test]
fn files_the_fuzzers_found_are_rejected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/malformed");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            continue;
        }
        assert!(fibers::load(&path).is_err(), "{} loaded", path.display());
        seen += 1;
    }
    assert!(seen > 0);
}
