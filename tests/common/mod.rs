//! Shared by the integration tests: a validated GPU, rendering helpers and
//! small VTK writers.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fiberpencil::camera::Camera;
use fiberpencil::fibers::{self, Fibers};
use fiberpencil::frame::{FrameReport, Renderer};
use fiberpencil::gpu::{Gpu, GpuOptions};
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::{GBuffer, Settings};

pub mod process;
pub mod reference;

/// A folder of its own under the temporary folder, removed when dropped.
pub struct Scratch(PathBuf);

impl Scratch {
    /// The folder of `test` (a name), made empty.
    pub fn new(test: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("fiberpencil-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// `bytes` written to `name` (a path within the folder).
    pub fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let path = self.path(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, bytes).unwrap();
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `name` in a folder of this test binary's (`file`), kept for the
/// process; what was there is removed.
pub fn scratch(file: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fiberpencil-{file}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir_all(&path);
    path
}

/// A path as the binary's argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(name)
}

/// An RGBA8 PNG's size and pixels (what fiberpencil writes); None where
/// it is missing, unreadable or another format.
pub fn read_png(path: &Path) -> Option<(u32, u32, Vec<u8>)> {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).ok()?));
    let mut reader = decoder.read_info().ok()?;
    let mut buf = vec![0; reader.output_buffer_size()?];
    let info = reader.next_frame(&mut buf).ok()?;
    if (info.color_type, info.bit_depth) != (png::ColorType::Rgba, png::BitDepth::Eight) {
        return None;
    }
    buf.truncate(info.buffer_size());
    Some((info.width, info.height, buf))
}

/// `read_png` of a picture that must be there.
pub fn png(path: &Path) -> (u32, u32, Vec<u8>) {
    read_png(path).unwrap_or_else(|| panic!("{} is not a readable RGBA8 PNG", path.display()))
}

/// Fibers made of these polylines, in world millimetres.
pub fn polylines(lines: &[Vec<glam::Vec3>]) -> Fibers {
    let mut f = Fibers { offsets: vec![0], ..Default::default() };
    for line in lines {
        f.points.extend_from_slice(line);
        f.offsets.push(f.points.len());
    }
    f
}

pub fn ukf() -> Fibers {
    fibers::load(&data("ukf_seeds_tc.vtk")).unwrap()
}

/// The binary, with the validation layer on (FIBERPENCIL_VALIDATION=1):
/// a message from it makes the run exit non-zero.
pub fn fiberpencil() -> std::process::Command {
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_fiberpencil"));
    command.env("FIBERPENCIL_VALIDATION", "1");
    command
}

/// A GPU with the validation layer on; `assert_no_validation_messages`
/// asserts it stayed silent.
pub fn gpu() -> Arc<Gpu> {
    Gpu::new(&GpuOptions { validation: true, ..Default::default() }).expect("a Vulkan device with the validation layer")
}

pub fn assert_no_validation_messages(gpu: &Gpu) {
    let messages = gpu.validation_messages();
    assert!(messages.is_empty(), "validation layer messages:\n{}", messages.join("\n"));
}

pub fn scene(fibers: Fibers, levels: usize) -> Scene {
    Scene::new(fibers, &SceneOptions { levels: Some(levels), ..Default::default() }).unwrap()
}

/// Thicker tubes, for small test images where the default's are under a pixel.
pub fn thick_scene(fibers: Fibers, levels: usize) -> Scene {
    Scene::new(fibers, &SceneOptions { levels: Some(levels), radius: Some(1.2), ..Default::default() }).unwrap()
}

/// A renderer holding `scene` at `w` x `h`.
pub fn renderer(gpu: &Arc<Gpu>, scene: &Scene, w: u32, h: u32, seed: u64) -> Renderer {
    renderer_with(gpu, scene, w, h, seed, GBuffer::Rgba32f)
}

pub fn renderer_with(gpu: &Arc<Gpu>, scene: &Scene, w: u32, h: u32, seed: u64, gbuffer: GBuffer) -> Renderer {
    let mut r = Renderer::with_gbuffer(gpu, gbuffer).unwrap();
    r.set_scene(scene, seed).unwrap();
    r.resize(w, h).unwrap();
    r
}

pub fn camera(scene: &Scene) -> Camera {
    Camera::framing(scene.aabb.0, scene.aabb.1, 30.0, 20.0, 1.0)
}

/// Renders one frame and returns its RGBA8 pixels and report.
pub fn draw(r: &mut Renderer, scene: &Scene, camera: &Camera, settings: &Settings) -> (Vec<u8>, FrameReport) {
    let report = r.render(scene, camera, settings).unwrap();
    (r.read_color().unwrap(), report)
}

/// Shows the levels where `shown` is true and hides the others.
pub fn show(scene: &mut Scene, shown: &[bool]) {
    for (level, &s) in scene.levels.iter_mut().zip(shown) {
        level.shown = s;
    }
}

/// The levels' colours.
pub fn colors(scene: &Scene) -> Vec<[f32; 3]> {
    scene.levels.iter().map(|l| l.color).collect()
}

pub fn mean_luminance(rgba: &[u8]) -> f64 {
    let sum: u64 = rgba.chunks_exact(4).map(|p| p[0] as u64 + p[1] as u64 + p[2] as u64).sum();
    sum as f64 / (rgba.len() / 4 * 3) as f64 / 255.0
}

pub fn to_u8(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (v * 255.0).round() as u8)
}

/// Pixels within `tol` (of 255) of `color` in every channel.
pub fn count_color(rgba: &[u8], color: [f32; 3], tol: u8) -> usize {
    let c = to_u8(color);
    rgba.chunks_exact(4).filter(|p| (0..3).all(|k| p[k].abs_diff(c[k]) <= tol)).count()
}

/// Legacy VTK ASCII, version 3.0 style (LINES n size), with per-point
/// scalars.
pub fn write_vtk_ascii_legacy(f: &Fibers) -> String {
    let mut s = String::from("# vtk DataFile Version 3.0\ntest\nASCII\nDATASET POLYDATA\n");
    s += &format!("POINTS {} float\n", f.points.len());
    for p in &f.points {
        s += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    s += &format!("LINES {} {}\n", f.len(), f.len() + f.points.len());
    for i in 0..f.len() {
        s += &format!("{}", f.offsets[i + 1] - f.offsets[i]);
        for k in f.offsets[i]..f.offsets[i + 1] {
            s += &format!(" {k}");
        }
        s += "\n";
    }
    s += &point_data_ascii(f);
    s
}

/// Legacy VTK ASCII, version 5.1 style (OFFSETS and CONNECTIVITY).
pub fn write_vtk_ascii_51(f: &Fibers) -> String {
    let mut s = String::from("# vtk DataFile Version 5.1\ntest\nASCII\nDATASET POLYDATA\n");
    s += &format!("POINTS {} float\n", f.points.len());
    for p in &f.points {
        s += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    s += &format!("LINES {} {}\nOFFSETS vtktypeint64\n", f.len() + 1, f.points.len());
    s += &f.offsets.iter().map(|o| o.to_string()).collect::<Vec<_>>().join(" ");
    s += "\nCONNECTIVITY vtktypeint64\n";
    s += &(0..f.points.len()).map(|k| k.to_string()).collect::<Vec<_>>().join(" ");
    s += "\n";
    s += &point_data_ascii(f);
    s
}

fn point_data_ascii(f: &Fibers) -> String {
    let mut s = String::new();
    if !f.point_scalars.is_empty() {
        s += &format!("POINT_DATA {}\n", f.points.len());
        for sc in &f.point_scalars {
            s += &format!("SCALARS {} float 1\nLOOKUP_TABLE default\n", sc.name);
            s += &sc.values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ");
            s += "\n";
        }
    }
    s
}

/// Legacy VTK BINARY, version 5.1 (big-endian, 64-bit offsets).
pub fn write_vtk_binary_51(f: &Fibers) -> Vec<u8> {
    let mut b = b"# vtk DataFile Version 5.1\ntest\nBINARY\nDATASET POLYDATA\n".to_vec();
    b.extend(format!("POINTS {} float\n", f.points.len()).bytes());
    for p in &f.points {
        for c in p.to_array() {
            b.extend(c.to_be_bytes());
        }
    }
    b.extend(format!("\nLINES {} {}\nOFFSETS vtktypeint64\n", f.len() + 1, f.points.len()).bytes());
    for &o in &f.offsets {
        b.extend((o as i64).to_be_bytes());
    }
    b.extend(b"\nCONNECTIVITY vtktypeint64\n");
    for k in 0..f.points.len() {
        b.extend((k as i64).to_be_bytes());
    }
    b.push(b'\n');
    b
}

/// Three arms from the origin, shifted by `shift` mm along x: along +x
/// (60 mm), +y (45 mm) and +z (30 mm), of uncertainty 0, 1 and 2, as a
/// legacy VTK file.
pub fn arms_vtk(shift: f32) -> String {
    let mut points = Vec::new();
    let mut lines = String::new();
    for end in [[60.0, 0.0, 0.0], [0.0, 45.0, 0.0], [0.0, 0.0, 30.0]] {
        let first = points.len();
        for t in 0..=10 {
            let f = t as f32 / 10.0;
            points.push([end[0] * f + shift, end[1] * f, end[2] * f]);
        }
        lines += &format!("11 {}\n", (first..first + 11).map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
    }
    let coords: Vec<String> = points.iter().map(|p| format!("{} {} {}", p[0], p[1], p[2])).collect();
    format!(
        "# vtk DataFile Version 3.0\narms\nASCII\nDATASET POLYDATA\nPOINTS {} float\n{}\nLINES 3 36\n{lines}CELL_DATA 3\nSCALARS uncertainty float 1\nLOOKUP_TABLE default\n0 1 2\n",
        points.len(),
        coords.join("\n")
    )
}

/// A NIfTI-1 uint8 volume of `dims` whose voxels are `value(i, j, k)`,
/// placed by the sform rows `srow` (3 x 4, voxels to RAS+ mm).
pub fn nifti_u8(dims: [usize; 4], srow: [[f32; 4]; 3], value: impl Fn(usize, usize, usize) -> u8) -> Vec<u8> {
    let shape = [dims[0], dims[1], dims[2], dims[3]].map(|d| d as i16);
    let mut b = nifti_header(if dims[3] > 1 { &shape[..] } else { &shape[..3] }, 2, 8, 1.0, srow);
    for _ in 0..dims[3] {
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                b.extend((0..dims[0]).map(|i| value(i, j, k)));
            }
        }
    }
    b
}

/// Runs `fiberpencil view ARGS --script SCRIPT` on a fresh Xvfb display
/// with openbox, the validation layer on.
pub fn view_script(dir: &Path, script: &str, args: &[&str]) -> std::process::Output {
    let script_path = dir.join("session.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut command = vec![env!("CARGO_BIN_EXE_fiberpencil").to_string(), "view".into()];
    command.extend(args.iter().map(|a| a.to_string()));
    command.extend(["--validation".into(), "--script".into(), script_path.display().to_string()]);
    let quoted: Vec<String> = command.iter().map(|a| format!("'{a}'")).collect();
    let session = format!("openbox >/dev/null 2>&1 & sleep 1; {}", quoted.join(" "));
    std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1600x1000x24", "sh", "-c", &session])
        .env("XDG_CACHE_HOME", dir.join("cache"))
        .output()
        .expect("xvfb-run runs (scripts/setup-debian.sh installs xvfb, xauth and openbox)")
}

/// A NIfTI-1 header (352 bytes, the voxels from byte 352) for `dims` (1
/// to 7 of them) voxels of `datatype` (2: uint8, 16: float32) of `bits`
/// bits, voxels of `size` mm placed by the sform `rows` (3 x 4, voxels to
/// RAS+ mm).
pub fn nifti_header(dims: &[i16], datatype: i16, bits: i16, size: f32, rows: [[f32; 4]; 3]) -> Vec<u8> {
    let mut b = vec![0u8; 352];
    b[..4].copy_from_slice(&348i32.to_le_bytes());
    let mut dim = [1i16; 8];
    dim[0] = dims.len() as i16;
    dim[1..=dims.len()].copy_from_slice(dims);
    for (k, d) in dim.into_iter().enumerate() {
        b[40 + 2 * k..42 + 2 * k].copy_from_slice(&d.to_le_bytes());
    }
    b[70..72].copy_from_slice(&datatype.to_le_bytes());
    b[72..74].copy_from_slice(&bits.to_le_bytes());
    for k in 0..8 {
        b[76 + 4 * k..80 + 4 * k].copy_from_slice(&size.to_le_bytes());
    }
    b[108..112].copy_from_slice(&352f32.to_le_bytes());
    b[254..256].copy_from_slice(&1i16.to_le_bytes());
    for (i, v) in rows.iter().flatten().enumerate() {
        b[280 + 4 * i..284 + 4 * i].copy_from_slice(&v.to_le_bytes());
    }
    b[344..348].copy_from_slice(b"n+1\0");
    b
}
