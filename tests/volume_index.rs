//! 4-D (and 5-D) volumes behind the fibers: `--volume-index N` shows 3-D
//! volume N, the picture `render` draws of a 3-D file holding only that
//! volume, byte for byte; without it volume 0 is shown with one note; an
//! index past the last is one sentence; `info` gives the whole shape; and
//! a series of 8 volumes of 10 MiB costs one volume of memory. Every NIfTI
//! file is written here, in a folder removed afterwards.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use common::process::fiberpencil;
use common::{s, Scratch};

/// A small fiber file to draw the volumes with.
fn fibers() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats/fibers.trk")
}

/// A NIfTI-1 header for `dims` (1 to 7 of them) voxels of `datatype` (2:
/// uint8, 16: float32) of `bits` bits, 4 mm voxels about the origin (by
/// the sform), the voxels from byte 352.
fn header(dims: &[i16], datatype: i16, bits: i16) -> Vec<u8> {
    let origin = [0, 1, 2].map(|k| -2.0 * (dims[k] as f32 - 1.0));
    let rows = [[4.0, 0.0, 0.0, origin[0]], [0.0, 4.0, 0.0, origin[1]], [0.0, 0.0, 4.0, origin[2]]];
    common::nifti_header(dims, datatype, bits, 4.0, rows)
}

/// The voxels of a 24 x 20 x 16 volume.
const SHAPE: [usize; 3] = [24, 20, 16];

/// Volume `volume` of a series: a ball about the centre voxel (0
/// outside), its centre, radius and values' slope different for each.
fn ball(volume: usize) -> Vec<f32> {
    let [nx, ny, nz] = SHAPE;
    let v = volume as f32;
    let centre = [10.0 + v, 8.0 + 0.5 * v, 7.5];
    let radius = 6.0 + v;
    let mut voxels = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let d = [i, j, k].iter().zip(centre).map(|(&x, c)| (x as f32 - c).powi(2)).sum::<f32>().sqrt();
                let slope = if volume.is_multiple_of(2) { i } else { k };
                voxels.push(if d <= radius { 100.0 + 40.0 * v + 10.0 * slope as f32 } else { 0.0 });
            }
        }
    }
    voxels
}

/// A float32 NIfTI-1 file of `dims` holding `volumes` one after another.
fn nifti(dims: &[i16], volumes: &[Vec<f32>]) -> Vec<u8> {
    let mut b = header(dims, 16, 32);
    b.extend(volumes.iter().flatten().flat_map(|v| v.to_le_bytes()));
    b
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut z = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(bytes).unwrap();
    z.finish().unwrap()
}

/// `render` of the fibers with `volume` (its flags) framed on the volume;
/// the run and the picture's pixels.
fn draw(scratch: &Scratch, name: &str, volume: &[&str]) -> (common::process::Run, Vec<u8>) {
    let out = scratch.path(name);
    let view =
        ["--frame", "volume", "--azimuth", "30", "--elevation", "30", "--size", "96x96", "--overwrite", "-o", s(&out)];
    let run = fiberpencil(&[&["render", s(&fibers())][..], volume, &view].concat());
    run.succeeded();
    let pixels = common::png(&out).2;
    (run, pixels)
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| p != q).count()
}

/// Of a 4-D file of 4 volumes and a gzipped 5-D one (2 x 2) of the same
/// voxels, `--volume-index N` draws, byte for byte, the picture of a 3-D
/// file of volume N alone, and the four pictures differ; without it, the
/// picture of volume 0 and one note.
#[test]
fn a_volume_index_draws_that_3d_volume() {
    let scratch = Scratch::new("volume-index-pictures");
    let volumes: Vec<Vec<f32>> = (0..4).map(ball).collect();
    let [nx, ny, nz] = SHAPE.map(|d| d as i16);
    let four = scratch.write("four.nii", nifti(&[nx, ny, nz, 4], &volumes));
    let five = scratch.write("five.nii.gz", gzip(&nifti(&[nx, ny, nz, 2, 2], &volumes)));
    let mut pictures = Vec::new();
    for (n, volume) in volumes.iter().enumerate() {
        let alone = scratch.write(&format!("alone-{n}.nii"), nifti(&[nx, ny, nz], std::slice::from_ref(volume)));
        let (_, want) = draw(&scratch, &format!("alone-{n}.png"), &["--volume", s(&alone)]);
        let index = n.to_string();
        for file in [&four, &five] {
            let (run, got) =
                draw(&scratch, &format!("index-{n}.png"), &["--volume", s(file), "--volume-index", &index]);
            assert!(!run.stderr.contains("note"), "{}", run.stderr);
            assert!(got == want, "volume {n} of {}: {} pixels differ", file.display(), differing(&got, &want));
        }
        pictures.push(want);
    }
    for a in 0..4 {
        for b in a + 1..4 {
            let d = differing(&pictures[a], &pictures[b]);
            assert!(d > 300, "volumes {a} and {b} are drawn alike ({d} pixels differ)");
        }
    }
    let (run, got) = draw(&scratch, "default.png", &["--volume", s(&four)]);
    assert!(got == pictures[0], "without --volume-index, not volume 0");
    let note = format!(
        "fiberpencil: note: {} holds 4 volumes (4-D, 24x20x16x4): showing volume 0; --volume-index N picks another",
        four.display()
    );
    assert_eq!(run.stderr.trim_end(), note);
    let (run, _) = draw(&scratch, "default-5d.png", &["--volume", s(&five)]);
    assert!(run.stderr.contains("holds 4 volumes (5-D, 24x20x16x2x2): showing volume 0"), "{}", run.stderr);
}

/// An index past the last volume, and --volume-index without --volume,
/// are one sentence each and no picture; `info` gives the whole shape,
/// the count and volume 0's values.
#[test]
fn a_volume_index_past_the_last_is_one_sentence() {
    let scratch = Scratch::new("volume-index-refusals");
    let [nx, ny, nz] = SHAPE.map(|d| d as i16);
    let volumes: Vec<Vec<f32>> = (0..5).map(ball).collect();
    let five = scratch.write("series.nii", nifti(&[nx, ny, nz, 5], &volumes));
    let three = scratch.write("three.nii", nifti(&[nx, ny, nz], &volumes[..1]));
    let out = scratch.path("out.png");
    let render = |extra: &[&str]| fiberpencil(&[&["render", s(&fibers())][..], extra, &["-o", s(&out)]].concat());
    render(&["--volume", s(&five), "--volume-index", "7"])
        .failed_with(&format!("--volume-index 7: {} holds 5 volumes, 0 to 4", five.display()));
    render(&["--volume", s(&three), "--volume-index", "1"])
        .failed_with(&format!("--volume-index 1: {} holds 1 volume (0)", three.display()));
    render(&["--volume-index", "1"])
        .failed_with("--volume-index picks a volume of --volume: give it with --volume FILE");
    assert!(!out.exists());

    let info = fiberpencil(&["info", s(&five)]);
    info.succeeded();
    for line in ["voxels: 24 x 20 x 16 x 5", "holds 5 volumes, 0 to 4", "values of volume 0: 0 to "] {
        assert!(info.stdout.contains(line), "{line:?} not in {}", info.stdout);
    }
    let info = fiberpencil(&["info", s(&three)]);
    assert!(info.succeeded().stdout.contains("  values: 0 to "), "{}", info.stdout);
}

/// A uint8 series of 8 volumes of 10 MiB (256 x 256 x 160 each), 80 MiB
/// uncompressed: `render --volume-index 3` peaks under the same render
/// without the volume plus one volume's bytes plus 50 MiB, and `info`
/// under one volume plus 50 MiB.
#[test]
fn a_4d_series_costs_one_volume_of_memory() {
    let scratch = Scratch::new("volume-index-memory");
    let path = scratch.path("series.nii");
    let (nx, ny, nz, nt) = (256usize, 256usize, 160usize, 8usize);
    let volume_mib = (nx * ny * nz) as f64 / (1 << 20) as f64;
    {
        // Written a slab at a time, so that this process stays small: a
        // child forked from it starts with its memory.
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        file.write_all(&header(&[nx as i16, ny as i16, nz as i16, nt as i16], 2, 8)).unwrap();
        for t in 0..nt {
            let slab: Vec<u8> = (0..nx * ny).map(|i| ((i + 7 * t) % 251 + 1) as u8).collect();
            for _ in 0..nz {
                file.write_all(&slab).unwrap();
            }
        }
    }
    let (fibers, out) = (fibers(), scratch.path("series.png"));
    let render = |volume: &[&str]| common::process::render_64(&fibers, &out, volume);
    let without = render(&[]);
    let with = render(&["--volume", s(&path), "--volume-index", "3"]);
    eprintln!("render without the volume: peak RSS {:.0} MiB", without.peak_mib);
    with.under_mib(without.peak_mib + volume_mib + 50.0);
    let info = fiberpencil(&["info", s(&path)]);
    info.succeeded().under_mib(volume_mib + 50.0);
    assert!(info.stdout.contains("holds 8 volumes, 0 to 7"), "{}", info.stdout);
}

/// The viewer's `volume-index N` shows volume N of the loaded 4-D volume,
/// in the window set before (one within both volumes' values), as loading
/// a 3-D file of it alone does, and its report says which; an index past
/// the last is an error on the panel, the volume shown stays.
#[test]
fn the_viewer_shows_the_volume_its_index_picks() {
    let scratch = Scratch::new("volume-index-viewer");
    let volumes: Vec<Vec<f32>> = (0..4).map(ball).collect();
    let [nx, ny, nz] = SHAPE.map(|d| d as i16);
    let four = scratch.write("four.nii", nifti(&[nx, ny, nz, 4], &volumes));
    let alone = scratch.write("alone.nii", nifti(&[nx, ny, nz], &volumes[2..3]));
    let d = scratch.path("").display().to_string();
    let script = format!(
        "wait 1\nvolume {}\nslice-window 232 248\nwait 1\nreport {d}/first.json\nscreenshot {d}/first.png\n\
         volume-index 2\nwait 1\nreport {d}/second.json\nscreenshot {d}/second.png\n\
         volume-index 9\nwait 1\nreport {d}/past.json\n\
         volume {}\nslice-window 232 248\nwait 1\nscreenshot {d}/alone.png\nquit\n",
        four.display(),
        alone.display()
    );
    let out = common::view_script(&scratch.path(""), &script, &[s(&fibers()), "--size", "600x400"]);
    assert!(out.status.success(), "{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let report = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(scratch.path(name)).unwrap()).unwrap()
    };
    let (first, second, past) = (report("first.json"), report("second.json"), report("past.json"));
    assert_eq!((&first["volume_index"], &first["volume_count"]), (&0.into(), &4.into()), "{first}");
    assert_eq!(first["note"], "loaded four.nii: volume 0 of 4 volumes, 0 to 3");
    assert_eq!(second["volume_index"], 2, "{second}");
    assert_eq!((&second["slices"], &second["slice_window"]), (&first["slices"], &serde_json::json!([232.0, 248.0])));
    assert!(past["error"].as_str().unwrap().contains("so it has no volume 9"), "{past}");
    assert_eq!(past["volume_index"], 2, "{past}");
    for r in [&first, &second, &past] {
        assert_eq!(r["validation_messages"], serde_json::json!([]), "{r}");
    }
    let shot = |name: &str| common::png(&scratch.path(name)).2;
    let (first, second, alone) = (shot("first.png"), shot("second.png"), shot("alone.png"));
    assert!(differing(&first, &second) > 1000, "volumes 0 and 2 are shown alike");
    assert!(
        second == alone,
        "volume 2 is shown otherwise than a file of it alone ({} pixels differ)",
        differing(&second, &alone)
    );
}
