//! Volumes behind the fibers that used to be drawn wrong or refused for
//! the wrong reason, and the memory that loading a large one takes: each
//! NIfTI file is made here, small (but for the 40 MB one), in a folder
//! removed afterwards.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::process::fiberpencil;
use common::{s, Scratch};
use fiberpencil::slices::{Anatomy, Axis, SliceAt, SliceStyle};

/// A small fiber file to draw the volumes with.
fn fibers() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats/fibers.trk")
}

/// The 1 mm voxel-to-world rows placing voxel (0, 0, 0) at `origin`.
fn shifted(origin: [f32; 3]) -> [[f32; 4]; 3] {
    [[1.0, 0.0, 0.0, origin[0]], [0.0, 1.0, 0.0, origin[1]], [0.0, 0.0, 1.0, origin[2]]]
}

/// A NIfTI-1 header for `dims` voxels of `datatype` (2: uint8, 16:
/// float32) of `bits` bits each, placed by the sform `rows`, the voxels
/// from byte 352.
fn header(dims: [i16; 3], datatype: i16, bits: i16, rows: [[f32; 4]; 3]) -> Vec<u8> {
    common::nifti_header(&dims, datatype, bits, 1.0, rows)
}

/// A NIfTI-1 volume of `dims` uint8 voxels, every one `value`.
fn constant_uint8(dims: [i16; 3], value: u8, rows: [[f32; 4]; 3]) -> Vec<u8> {
    let mut b = header(dims, 2, 8, rows);
    b.resize(b.len() + dims.iter().map(|&d| d as usize).product::<usize>(), value);
    b
}

/// A NIfTI-1 volume of `dims` float32 voxels, every one `value`.
fn constant_float32(dims: [i16; 3], value: f32, rows: [[f32; 4]; 3]) -> Vec<u8> {
    let mut b = header(dims, 16, 32, rows);
    for _ in 0..dims.iter().map(|&d| d as usize).product::<usize>() {
        b.extend(value.to_le_bytes());
    }
    b
}

/// Voxel centres at z = -10 to 19 mm (extent -10.5 to 19.5), every voxel
/// 100: a slice on either edge of the extent shows every voxel there, in
/// the middle of a 0 to 200 window; one past it misses the volume, which
/// the sentence spans.
#[test]
fn a_slice_on_the_volumes_edge_shows_its_voxels() {
    let scratch = Scratch::new("reliability-volumes-edge");
    let path = scratch.write("edge.nii", constant_uint8([20, 20, 30], 100, shifted([-10.0, -10.0, -10.0])));
    let anatomy = Anatomy::load(&path).unwrap();
    let style = SliceStyle { window: Some((0.0, 200.0)), ..Default::default() };
    for (axis, mm) in [
        (Axis::Axial, -10.5),
        (Axis::Axial, 19.5),
        (Axis::Coronal, -10.5),
        (Axis::Coronal, 9.5),
        (Axis::Sagittal, -10.5),
        (Axis::Sagittal, 9.5),
    ] {
        let slice = anatomy.slice(SliceAt { axis, mm }, &style).unwrap_or_else(|e| panic!("{e}"));
        let shown = slice.texels.iter().filter(|t| **t == [128, 128, 128, 255]).count();
        let side = if axis == Axis::Axial { 20 * 20 } else { 20 * 30 };
        assert_eq!(shown, side, "{} at {mm}: {shown} voxels of {side} shown", axis.name());
    }
    let past = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 19.6 }, &style).unwrap_err();
    assert!(past.contains("misses the volume, which spans z = -10.5 to 19.5 mm"), "{past}");

    let out = scratch.path("edge.png");
    for z in ["-10.5", "19.5"] {
        let slices = format!("axial:{z}");
        fiberpencil(&["render", s(&fibers()), "--volume", s(&path), "--slices", &slices, "--overwrite", "-o", s(&out)])
            .succeeded();
    }
    let past = scratch.path("past.png");
    fiberpencil(&["render", s(&fibers()), "--volume", s(&path), "--slices", "axial:19.6", "-o", s(&past)])
        .failed_with("the axial slice at z = 19.6 mm misses the volume, which spans z = -10.5 to 19.5 mm");
    assert!(!past.exists());
}

/// Voxels a kilometre wide, and voxel axes all but in one plane, are
/// refused for what they are, not as slices without data; voxels a
/// nanometre thin, 100 mm from the origin, are sliced across and along.
#[test]
fn huge_and_nearly_singular_affines_are_refused_for_what_they_are() {
    let scratch = Scratch::new("reliability-volumes-affines");
    let out = scratch.path("affine.png");
    let huge = [[1e6, 0.0, 0.0, 0.0], [0.0, 1e6, 0.0, 0.0], [0.0, 0.0, 1e6, 0.0]];
    let path = scratch.write("huge.nii", constant_uint8([20, 20, 30], 100, huge));
    fiberpencil(&["render", s(&fibers()), "--volume", s(&path), "--slices", "axial:0", "-o", s(&out)]).failed_with(
        "its affine puts voxels at 2.95e7 mm, beyond 1e6 mm from the origin: its units or affine are wrong",
    );
    let sheared = [[1.0, 1.0, 0.0, 0.0], [0.0, 1e-8, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
    let path = scratch.write("sheared.nii", constant_uint8([20, 20, 30], 100, sheared));
    fiberpencil(&["render", s(&fibers()), "--volume", s(&path), "--slices", "axial:0", "-o", s(&out)]).failed_with(
        "its affine is nearly singular: its voxel axes lie almost in one plane, so the voxels have almost no extent in some direction",
    );
    assert!(!out.exists());

    let thin = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1e-9, 100.0]];
    let anatomy = Anatomy::load(&scratch.write("thin.nii", constant_uint8([20, 20, 30], 100, thin))).unwrap();
    for (axis, mm) in [(Axis::Axial, 100.0), (Axis::Coronal, 0.0), (Axis::Sagittal, 19.5)] {
        let slice = anatomy.slice(SliceAt { axis, mm }, &SliceStyle::default());
        let slice = slice.unwrap_or_else(|e| panic!("{} at {mm}: {e}", axis.name()));
        assert!(slice.texels.iter().any(|t| t[3] == 255), "{} at {mm} shows nothing", axis.name());
    }
}

/// A constant volume of 1e8: its default window is one around 1e8 (in
/// f32, 1e8 - 0.5 is 1e8), and its slice is the colour map's middle grey,
/// as a constant volume of 100 is, not black.
#[test]
fn a_constant_volume_of_1e8_is_drawn_middle_grey() {
    let scratch = Scratch::new("reliability-volumes-constant");
    let rows = shifted([-31.5, -31.5, -1.0]);
    let large = scratch.write("large.nii", constant_float32([64, 64, 3], 1e8, rows));
    let anatomy = Anatomy::load(&large).unwrap();
    let (lo, hi) = anatomy.default_window;
    assert!(lo < 1e8 && 1e8 < hi, "window {lo} to {hi}");
    let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 0.0 }, &SliceStyle::default()).unwrap();
    assert!(slice.texels.iter().all(|t| t[3] == 0 || *t == [128, 128, 128, 255]), "a texel is not middle grey");

    let small = scratch.write("small.nii", constant_float32([64, 64, 3], 100.0, rows));
    let fibers = fibers();
    let draw = |volume: &Path, name: &str| {
        let out = scratch.path(name);
        let view = ["--slices", "axial:0", "--elevation", "89", "--size", "96x96"];
        fiberpencil(&[&["render", s(&fibers), "--volume", s(volume)][..], &view, &["-o", s(&out)]].concat())
            .succeeded();
        common::png(&out)
    };
    let (w, h, large) = draw(&large, "large.png");
    let grey = large.chunks_exact(4).filter(|p| p[0] == p[1] && p[1] == p[2] && p[0].abs_diff(128) <= 8).count();
    assert!(grey > 300, "{grey} of {} pixels show the slice's middle grey", w * h);
    assert!(draw(&small, "small.png").2 == large, "the volume of 1e8 is drawn otherwise than the volume of 100");
}

/// A 40 MB uint8 volume (400 x 400 x 250), uncompressed: `info` peaks
/// under its voxel bytes (kept as the file's bytes) plus 50 MiB, and
/// `render` under the same render without the volume plus as much.
/// Measured: 52 MiB, and 187 MiB where the render without it takes
/// 148. They were 318 and 482 MiB (the latter with the
/// embedded scene; 167 and 301 with the voxels as f32): the file's bytes
/// held with the floats, and for the percentiles a filtered copy of the
/// floats, a clone of the volume and another filtered copy, sorted.
#[test]
fn info_and_render_of_a_40_mb_uint8_volume_take_its_bytes() {
    let scratch = Scratch::new("reliability-volumes-memory");
    let path = scratch.path("large.nii");
    let (nx, ny, nz) = (400usize, 400usize, 250usize);
    let voxel_mib = (nx * ny * nz) as f64 / (1 << 20) as f64;
    {
        // Written a slab at a time, so that this process stays small: a
        // child forked from it starts with its memory.
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let origin = [-199.5, -199.5, -124.5];
        file.write_all(&header([nx as i16, ny as i16, nz as i16], 2, 8, shifted(origin))).unwrap();
        let slab: Vec<u8> = (0..nx * ny).map(|i| (i % 251 + 1) as u8).collect();
        for _ in 0..nz {
            file.write_all(&slab).unwrap();
        }
    }
    let info = fiberpencil(&["info", s(&path)]);
    info.succeeded().under_mib(voxel_mib + 50.0);
    assert!(info.stdout.contains("2nd and 98th percentiles 6 and 246"), "{}", info.stdout);

    let (fibers, out) = (fibers(), scratch.path("large.png"));
    let render = |volume: &[&str]| common::process::render_64(&fibers, &out, volume);
    let without = render(&[]);
    let with = render(&["--volume", s(&path)]);
    with.under_mib(without.peak_mib + voxel_mib + 50.0);
}
