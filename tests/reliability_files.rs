//! Fiber files and volumes whose numbers a careless reader would wrap,
//! saturate or flatten: each is made here, small, in a folder removed
//! afterwards, and `fiberpencil info` must refuse it with one sentence
//! that names the field or array and says what is wrong.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::process::{fiberpencil, Run};
use common::Scratch;

fn info(path: &Path) -> Run {
    fiberpencil(&["info", path.to_str().unwrap()])
}

/// Refused with one sentence that says `want`.
fn refused(path: &Path, want: &str) {
    let run = info(path);
    run.failed_with(want);
    assert!(run.stderr.starts_with("fiberpencil: "), "{}", run.stderr);
}

fn bytes<T: Copy, const N: usize>(values: &[T], le: fn(T) -> [u8; N]) -> Vec<u8> {
    values.iter().flat_map(|&v| le(v)).collect()
}

fn f32s(v: &[f32]) -> Vec<u8> {
    bytes(v, f32::to_le_bytes)
}

/// Two fibers of two points each, in the 4 points of a square.
const SQUARE: [f32; 12] = [0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 5.0, 0.0, 10.0, 5.0, 0.0];

/// A TRX folder `name` of the header.json `header` and the arrays `arrays`.
fn trx_folder(scratch: &Scratch, name: &str, header: &str, arrays: &[(&str, Vec<u8>)]) -> PathBuf {
    scratch.write(&format!("{name}/header.json"), header);
    for (file, data) in arrays {
        scratch.write(&format!("{name}/{file}"), data);
    }
    scratch.path(name)
}

/// The same entries as a zip (deflated) file `name`.
fn trx_zip(scratch: &Scratch, name: &str, header: &str, arrays: &[(&str, Vec<u8>)]) -> PathBuf {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut zip = zip::ZipWriter::new(&mut out);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("header.json", options).unwrap();
    zip.write_all(header.as_bytes()).unwrap();
    for (file, data) in arrays {
        zip.start_file(*file, options).unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap();
    scratch.write(name, out.into_inner())
}

const SQUARE_HEADER: &str = r#"{"NB_STREAMLINES": 2, "NB_VERTICES": 4}"#;

/// The square's TRX arrays, with `extra` added or replacing one of the same name.
fn square_arrays(extra: Vec<(&'static str, Vec<u8>)>) -> Vec<(&'static str, Vec<u8>)> {
    let mut arrays =
        vec![("positions.3.float32", f32s(&SQUARE)), ("offsets.uint32", bytes(&[0u32, 2], u32::to_le_bytes))];
    arrays.retain(|(name, _)| extra.iter().all(|(e, _)| e.split('.').next() != name.split('.').next()));
    arrays.extend(extra);
    arrays
}

/// 1. A count near 2^64 is refused by name, not wrapped into an index.
#[test]
fn trx_counts_that_would_wrap_are_refused() {
    let scratch = Scratch::new("reliability-files-counts");
    trx_folder(&scratch, "square_trx", SQUARE_HEADER, &square_arrays(vec![]));
    info(&scratch.path("square_trx")).succeeded();

    let header = r#"{"NB_STREAMLINES": 18446744073709551615, "NB_VERTICES": 4}"#;
    let arrays = square_arrays(vec![("offsets.uint32", Vec::new())]);
    let want = "header.json's NB_STREAMLINES is 18446744073709551615 but offsets.uint32 has 0 entries";
    refused(&trx_folder(&scratch, "huge_trx", header, &arrays), want);
    refused(&trx_zip(&scratch, "huge.trx", header, &arrays), want);

    let header = r#"{"NB_STREAMLINES": 2, "NB_VERTICES": 18446744073709551615}"#;
    refused(
        &trx_folder(&scratch, "points_trx", header, &square_arrays(vec![])),
        "header.json declares 18446744073709551615 points but positions.3.float32 holds fewer",
    );
}

/// 2. Offsets and group members are whole numbers of 0 or more, never saturated or truncated.
#[test]
fn trx_negative_and_fractional_indices_are_refused() {
    let scratch = Scratch::new("reliability-files-indices");
    let group = |name: &str, file: &'static str, data: Vec<u8>| {
        trx_folder(&scratch, name, SQUARE_HEADER, &square_arrays(vec![(file, data)]))
    };
    info(&group("good_trx", "groups/left.float32", f32s(&[1.0]))).succeeded();
    refused(
        &group("minus_trx", "groups/left.int32", bytes(&[1i32, -1], i32::to_le_bytes)),
        "groups/left.int32: streamline index -1 is negative",
    );
    refused(
        &group("nan_trx", "groups/left.float32", f32s(&[f32::NAN])),
        "groups/left.float32: streamline index NaN is not a whole number",
    );
    refused(
        &group("half_trx", "groups/left.float32", f32s(&[0.0, 2.5])),
        "groups/left.float32: streamline index 2.5 is not a whole number",
    );
    refused(
        &group("offsets_trx", "offsets.int64", bytes(&[-5i64, 2], i64::to_le_bytes)),
        "offsets.int64: offset -5 is negative",
    );
}

/// A TrackVis header (version 2, little-endian, voxels of 1 mm) with this
/// vox_to_ras (row by row) and n_count, then `fibers`.
fn trk(vox_to_ras: [f32; 16], n_count: i32, fibers: &[&[[f32; 3]]]) -> Vec<u8> {
    let mut b = vec![0u8; 1000];
    b[..6].copy_from_slice(b"TRACK\0");
    for k in 0..3 {
        b[6 + 2 * k..8 + 2 * k].copy_from_slice(&10i16.to_le_bytes());
        b[12 + 4 * k..16 + 4 * k].copy_from_slice(&1f32.to_le_bytes());
    }
    b[440..504].copy_from_slice(&f32s(&vox_to_ras));
    b[988..992].copy_from_slice(&n_count.to_le_bytes());
    b[992..996].copy_from_slice(&2i32.to_le_bytes());
    b[996..1000].copy_from_slice(&1000i32.to_le_bytes());
    for fiber in fibers {
        b.extend((fiber.len() as i32).to_le_bytes());
        for p in *fiber {
            b.extend(f32s(p));
        }
    }
    b
}

/// 3. A vox_to_ras of rank 2 would flatten every fiber into a plane.
#[test]
fn a_trk_with_a_singular_vox_to_ras_is_refused() {
    let scratch = Scratch::new("reliability-files-trk");
    let identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let fiber: &[[f32; 3]] = &[[1.0, 1.0, 1.0], [5.0, 2.0, 3.0]];
    info(&scratch.write("good.trk", trk(identity, 1, &[fiber]))).succeeded();

    let mut flat = identity;
    flat[10] = 0.0; // the z row is all zeros
    refused(
        &scratch.write("flat.trk", trk(flat, 1, &[fiber])),
        "its vox_to_ras transform is singular: the voxels have no extent in some direction",
    );
    // A negative n_count is no count, rather than "unknown".
    refused(
        &scratch.write("negative.trk", trk(identity, -3, &[fiber])),
        "its header's n_count is -3, not a count of 0 or more",
    );
}

/// 4. Float64 positions (TRX, VTK) and scalars that float32 cannot
///    hold are named as such.
#[test]
fn float64_values_past_float32_are_refused() {
    let scratch = Scratch::new("reliability-files-float64");
    let mut square: Vec<f64> = SQUARE.iter().map(|&v| v as f64).collect();
    let arrays = |square: &[f64]| square_arrays(vec![("positions.3.float64", bytes(square, f64::to_le_bytes))]);
    info(&trx_folder(&scratch, "good_trx", SQUARE_HEADER, &arrays(&square))).succeeded();
    square[4] = 1e301;
    refused(
        &trx_folder(&scratch, "far_trx", SQUARE_HEADER, &arrays(&square)),
        "positions.3.float64 holds 1e301, which does not fit in 32-bit floats",
    );
    // VTK double POINTS and a double scalar array, ASCII and binary (through vtkio).
    let vtk = |points: &str, scalar: &str| {
        format!("# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 double\n0 0 0 {points} 2 2 2\nLINES 1 4\n3 0 1 2\nCELL_DATA 1\nSCALARS u double 1\nLOOKUP_TABLE default\n{scalar}\n")
    };
    info(&scratch.write("good.vtk", vtk("1 1 1", "0.5"))).succeeded();
    refused(
        &scratch.write("far.vtk", vtk("1 1e301 1", "0.5")),
        "its POINTS hold 1e301, which does not fit in 32-bit floats",
    );
    refused(
        &scratch.write("far_scalar.vtk", vtk("1 1 1", "-1e300")),
        "its array \"u\"'s values hold -1e300, which does not fit in 32-bit floats",
    );
    let mut binary = b"# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\nPOINTS 3 double\n".to_vec();
    for v in [0.0f64, 0.0, 0.0, 1.0, 1.0, 1e301, 2.0, 2.0, 2.0] {
        binary.extend(v.to_be_bytes());
    }
    binary.extend(b"\nLINES 1 4\n");
    for v in [3i32, 0, 1, 2] {
        binary.extend(v.to_be_bytes());
    }
    binary.push(b'\n');
    refused(&scratch.write("far_binary.vtk", binary), "its POINTS hold 1e301, which does not fit in 32-bit floats");
}

/// A NIfTI-1 volume of 2x2x2 int16 voxels of 100 (sform: 1 mm voxels),
/// with this vox_offset and scl_slope.
fn nifti(vox_offset: f32, scl_slope: f32) -> Vec<u8> {
    let mut b = vec![0u8; 352];
    b[..4].copy_from_slice(&348i32.to_le_bytes());
    for (k, d) in [3i16, 2, 2, 2, 1, 1, 1, 1].into_iter().enumerate() {
        b[40 + 2 * k..42 + 2 * k].copy_from_slice(&d.to_le_bytes());
    }
    b[70..72].copy_from_slice(&4i16.to_le_bytes());
    b[72..74].copy_from_slice(&16i16.to_le_bytes());
    b[76..108].copy_from_slice(&f32s(&[1.0; 8]));
    b[108..112].copy_from_slice(&vox_offset.to_le_bytes());
    b[112..116].copy_from_slice(&scl_slope.to_le_bytes());
    b[254..256].copy_from_slice(&1i16.to_le_bytes());
    b[280..328].copy_from_slice(&f32s(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]));
    b[344..348].copy_from_slice(b"n+1\0");
    b.extend(bytes(&[100i16; 8], i16::to_le_bytes));
    b
}

/// 5. A volume's scaling and data offset are refused for what they are.
#[test]
fn nifti_scaling_and_offsets_past_float32_or_the_file_are_refused() {
    let scratch = Scratch::new("reliability-files-nifti");
    let good = info(&scratch.write("good.nii", nifti(352.0, 2.0)));
    good.succeeded();
    assert!(good.stdout.contains("values: 200 to 200"), "{}", good.stdout);
    refused(
        &scratch.write("slope.nii", nifti(352.0, 1e38)),
        "voxel 0's value 100 times scl_slope 1e38 plus scl_inter 0 does not fit in 32-bit floats",
    );
    refused(
        &scratch.write("offset.nii", nifti(1e30, 1.0)),
        "its vox_offset 1e30 is past the end of the file, which has 368 bytes",
    );
}

/// 6. Four groups and fibers in none are four groups, and a fifth level.
#[test]
fn trx_groups_are_counted_without_the_fibers_in_none() {
    let scratch = Scratch::new("reliability-files-groups");
    let header = r#"{"NB_STREAMLINES": 6, "NB_VERTICES": 12}"#;
    let points: Vec<f32> = (0..12).flat_map(|i| [(i % 2) as f32 * 10.0, (i / 2) as f32, 0.0]).collect();
    let mut arrays = vec![
        ("positions.3.float32", f32s(&points)),
        ("offsets.uint32", bytes(&[0u32, 2, 4, 6, 8, 10], u32::to_le_bytes)),
    ];
    for (g, name) in
        ["groups/a.uint32", "groups/b.uint32", "groups/c.uint32", "groups/d.uint32"].into_iter().enumerate()
    {
        arrays.push((name, bytes(&[g as u32], u32::to_le_bytes)));
    }
    let trx = trx_folder(&scratch, "groups_trx", header, &arrays);
    let out = scratch.path("groups.png");
    let run = fiberpencil(&["render", trx.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    run.failed_with("the file has 4 groups and 2 fibers in none");
}

/// 7. A nan among ASCII POINTS is placed on its line.
#[test]
fn a_vtk_nan_point_is_refused_with_its_line() {
    let scratch = Scratch::new("reliability-files-vtk");
    let vtk = |middle: &str| {
        format!("# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0\n{middle}\n2 2 2\nLINES 1 4\n3 0 1 2\n")
    };
    info(&scratch.write("good.vtk", vtk("1 1 1"))).succeeded();
    refused(&scratch.write("nan.vtk", vtk("1 nan 1")), "line 7: \"nan\" is not a finite number (value 4 of POINTS)");
}

/// 8. A per-fiber scalar from -3.4e38 to 3.4e38 has finite histogram bins.
#[test]
fn a_scalar_spanning_float32_has_finite_histogram_bins() {
    let scratch = Scratch::new("reliability-files-histogram");
    let vtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 9 0 0 0 1 0 9 1 0\nLINES 2 6\n2 0 1\n2 2 3\nCELL_DATA 2\nSCALARS u float 1\nLOOKUP_TABLE default\n-3.4e38 3.4e38\n";
    let run = info(&scratch.write("wide.vtk", vtk));
    run.succeeded();
    let bins: Vec<&str> = run.stdout.lines().filter(|l| l.contains(" .. ")).collect();
    assert_eq!(bins.len(), 12, "{}", run.stdout);
    for bin in bins {
        assert!(!bin.contains("NaN") && !bin.contains("inf"), "{}", run.stdout);
    }
    assert!(run.stdout.contains("-339999995214436424907732413799364296704.0000 .. "), "{}", run.stdout);
}
