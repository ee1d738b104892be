//! Nothing a user types or opens crashes, hangs, exhausts memory or loses a
//! finished result: each case of docs/RELIABILITY.md, made here (nothing
//! large is committed), with its exit status, its sentence and, where
//! memory is the risk, the peak RSS of the process (wait4).

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::process::{fiberpencil, run_with};
use common::s;

fn scratch(name: &str) -> PathBuf {
    common::scratch("reliability", name)
}

fn formats(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/formats").join(name)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.path().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(s(path)).unwrap();
    // SAFETY: a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
}

/// 1. Folders and special files are recognised before anything is read.
#[test]
fn folders_links_and_special_files_give_one_sentence_without_reading_them() {
    fiberpencil(&["info", "/usr"])
        .failed_with("is a folder without a header.json, so not a TRX folder")
        .under_mib(100.0);

    let fifo = scratch("fibers.fifo");
    mkfifo(&fifo);
    fiberpencil(&["info", s(&fifo)]).failed_with("it is a FIFO, not a fiber file or a TRX folder");
    fiberpencil(&["info", "/dev/zero"]).failed_with("it is a device");

    let looped = scratch("loop.trk");
    std::os::unix::fs::symlink(&looped, &looped).unwrap();
    fiberpencil(&["info", s(&looped)]).failed_with("Too many levels of symbolic links");

    // A TRX folder whose array is a FIFO, or a link out of the folder.
    let trx = scratch("fibers_trx");
    copy_dir(&formats("fibers_trx"), &trx);
    let fa = trx.join("dpv/fa.float32");
    std::fs::remove_file(&fa).unwrap();
    mkfifo(&fa);
    fiberpencil(&["info", s(&trx)]).failed_with("dpv/fa.float32 is not a regular file");
    std::fs::remove_file(&fa).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &fa).unwrap();
    fiberpencil(&["info", s(&trx)]).failed_with("dpv/fa.float32 links outside the folder, to /dev/zero");
    // A link inside the folder is fine, and files TRX does not name are not read.
    std::fs::remove_file(&fa).unwrap();
    std::fs::copy(formats("fibers_trx/dpv/fa.float32"), trx.join("fa.bin")).unwrap();
    std::os::unix::fs::symlink(trx.join("fa.bin"), &fa).unwrap();
    mkfifo(&trx.join("notes.fifo"));
    let run = fiberpencil(&["info", s(&trx)]);
    run.succeeded();
    assert!(run.stdout.contains("fibers: 7") && run.stdout.contains("\"fa\""), "{}", run.stdout);
}

/// 2. What used to panic: counts, frames, closed pipes.
#[test]
fn counts_frames_and_closed_pipes_do_not_panic() {
    for frames in ["1e12", "1000000000000", "0"] {
        let run = fiberpencil(&["bench", "--frames", frames]);
        run.failed_with("a frame count is a whole number from 1 to 1000000");
        assert_eq!(run.code, Some(2));
    }
    // info | head -1, with the reader gone at once: quiet, successful.
    let ukf = common::data("ukf_seeds_tc.vtk");
    let closed = run_with(env!("CARGO_BIN_EXE_fiberpencil"), &["info", s(&ukf)], &[], true, Duration::from_secs(60));
    closed.succeeded();
    assert_eq!(closed.stderr, "");
    // bench | true: the reports are written all the same.
    let json = scratch("closed.json");
    let args = [
        "bench",
        s(&ukf),
        "--levels",
        "1",
        "--kernels",
        "5",
        "--sizes",
        "32x32",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--json",
        s(&json),
    ];
    let closed = run_with(env!("CARGO_BIN_EXE_fiberpencil"), &args, &[], true, Duration::from_secs(60));
    closed.succeeded();
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["cells"].as_array().unwrap().len(), 1);
}

/// Writes `zeros` zero bytes to `w` a megabyte at a time, so that this
/// process stays small: a child forked from it starts with its memory,
/// which wait4's peak would count.
fn write_zeros(w: &mut impl Write, zeros: usize) {
    let block = vec![0u8; 1 << 20];
    for _ in 0..zeros >> 20 {
        w.write_all(&block).unwrap();
    }
}

/// A deflated zip of `entries` (name, bytes, then that many zeros more).
fn zip_of(entries: &[(&str, Vec<u8>, usize)]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut zip = zip::ZipWriter::new(&mut out);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, data, zeros) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(data).unwrap();
        write_zeros(&mut zip, *zeros);
    }
    zip.finish().unwrap();
    out.into_inner()
}

/// Patches the uncompressed size every header of the zip gives `name` to `size`.
fn declare_size(zip: &mut [u8], name: &str, size: u32) {
    let mut at = 0;
    while at + 46 < zip.len() {
        let sig = u32::from_le_bytes(zip[at..at + 4].try_into().unwrap());
        let (size_at, name_len_at, name_at) = match sig {
            0x04034b50 => (at + 22, at + 26, at + 30),
            0x02014b50 => (at + 24, at + 28, at + 46),
            _ => {
                at += 1;
                continue;
            }
        };
        let n = u16::from_le_bytes(zip[name_len_at..name_len_at + 2].try_into().unwrap()) as usize;
        if zip.get(name_at..name_at + n) == Some(name.as_bytes()) {
            zip[size_at..size_at + 4].copy_from_slice(&size.to_le_bytes());
        }
        at += 4;
    }
}

/// 3. Decompression within one budget: bombs stop early and say so.
#[test]
fn decompression_bombs_stop_at_the_declared_size_and_the_budget() {
    let trx_entry = |name: &str| std::fs::read(formats("fibers_trx").join(name)).unwrap();
    let honest = |extra: Vec<(&'static str, usize)>| {
        let mut entries = vec![
            ("header.json", trx_entry("header.json"), 0),
            ("positions.3.float32", trx_entry("positions.3.float32"), 0),
            ("offsets.uint32", trx_entry("offsets.uint32"), 0),
        ];
        entries.extend(extra.into_iter().map(|(name, zeros)| (name, Vec::new(), zeros)));
        entries
    };
    // An entry that declares 1,000 bytes and inflates to 200 MB.
    let mut liar = zip_of(&honest(vec![("dps/bomb.float32", 200 << 20)]));
    declare_size(&mut liar, "dps/bomb.float32", 1000);
    let path = scratch("liar.trx");
    std::fs::write(&path, &liar).unwrap();
    fiberpencil(&["info", s(&path)])
        .failed_with("zip entry dps/bomb.float32 holds more than the 1000 bytes it declares")
        .under_mib(150.0);

    // Twelve honest entries of 30 MB each: 360 MB from a few hundred KB.
    let names: Vec<&'static str> = (0..12).map(|i| &*format!("dps/a{i}.float32").leak()).collect();
    let many = zip_of(&honest(names.iter().map(|&n| (n, 30 << 20)).collect()));
    let path = scratch("many.trx");
    std::fs::write(&path, &many).unwrap();
    fiberpencil(&["info", s(&path)])
        .failed_with("its zip entries together would inflate past 64.0 MiB")
        .under_mib(150.0);

    // A .trk.gz of a real header and 300 MB of zeros.
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&std::fs::read(formats("fibers.trk")).unwrap()[..1000]).unwrap();
    write_zeros(&mut gz, 300 << 20);
    let path = scratch("bomb.trk.gz");
    std::fs::write(&path, gz.finish().unwrap()).unwrap();
    fiberpencil(&["info", s(&path)]).failed_with("its gzip stream would inflate past 64.0 MiB").under_mib(150.0);

    // A .vtp whose first zlib array declares 4 GiB.
    use base64::Engine;
    let vtp = std::fs::read_to_string(formats("fibers_binary_zlib.vtp")).unwrap();
    let header = [1u32, 32768, u32::MAX, 435].iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<_>>();
    let huge = vtp.replacen("AQAAAACAAACoAQAAswEAAA==", &base64::engine::general_purpose::STANDARD.encode(header), 1);
    assert_ne!(huge, vtp);
    let path = scratch("huge.vtp");
    std::fs::write(&path, huge).unwrap();
    fiberpencil(&["info", s(&path)]).failed_with("declares 4294967295 bytes, past the").under_mib(150.0);

    // The cap itself: a file larger than --max-memory is refused before it is read.
    let ukf = common::data("ukf_seeds_tc.vtk");
    fiberpencil(&["info", s(&ukf), "--max-memory", "0.0001"]).failed_with(
        "the file would take 719.3 KiB, more than the memory budget of 104.9 KiB (--max-memory GIB raises it)",
    );
}

/// 5. Outputs go through a temporary file: what was there stays when a write fails.
#[test]
fn a_failed_write_keeps_the_old_file_and_leaves_no_other() {
    let folder = scratch("full-disk");
    std::fs::create_dir_all(&folder).unwrap();
    let png = folder.join("picture.png");
    std::fs::write(&png, b"the user's picture").unwrap();
    let ukf = common::data("ukf_seeds_tc.vtk");
    // A full disk: writes past 10 KB fail (SIGXFSZ ignored, as a shell's trap does).
    let script = format!(
        "trap '' XFSZ; ulimit -f 20; exec {} render {} --size 400x400 --overwrite -o {}",
        env!("CARGO_BIN_EXE_fiberpencil"),
        s(&ukf),
        s(&png)
    );
    let env = [("MESA_SHADER_CACHE_DISABLE", "true")];
    run_with("sh", &["-c", &script], &env, false, Duration::from_secs(60)).failed_with("could not write");
    assert_eq!(std::fs::read(&png).unwrap(), b"the user's picture");
    let left: Vec<_> = std::fs::read_dir(&folder).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "{left:?}");
}

#[test]
fn an_interrupted_bench_keeps_the_cells_it_finished() {
    let json = scratch("interrupted.json");
    let markdown = scratch("interrupted.md");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let child = common::fiberpencil()
        .args(["bench", s(&ukf), "--levels", "1,2", "--kernels", "7,5", "--sizes", "48x48"])
        .args(["--frames", "60", "--warmup", "0", "--json", s(&json), "--markdown", s(&markdown)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !json.exists() {
        assert!(started.elapsed() < Duration::from_secs(60), "no cell finished");
        std::thread::sleep(Duration::from_millis(20));
    }
    // SAFETY: our child's pid.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("interrupted:") && err.contains("of 4 cells measured, written to"), "{err}");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let (cells, missing) =
        (report["cells"].as_array().unwrap().len(), report["missing_cells"].as_array().unwrap().len());
    assert!(cells >= 1 && cells + missing == 4 && missing >= 1, "{cells} cells, {missing} missing");
    assert_eq!(report["interrupted"], true);
    assert!(std::fs::read_to_string(&markdown).unwrap().contains("**Incomplete:**"));
}

/// 6. A picture that would be blank is an error that says why.
#[test]
fn blank_pictures_and_bad_numbers_are_refused() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    let out = scratch("blank.png");
    let render = |extra: &[&str]| {
        let mut args = vec!["render", s(&ukf), "--size", "64x64", "-o", s(&out)];
        args.extend(extra);
        fiberpencil(&args)
    };
    for (flag, value, want) in [
        ("--zoom", "0", "must be above 0"),
        ("--zoom", "-1", "must be above 0"),
        ("--zoom", "nan", "not a finite number"),
        ("--zoom", "1e9", "the zoom is at most 10000"),
        ("--azimuth", "nan", "not a finite number"),
        ("--elevation", "inf", "not a finite number"),
        ("--depth-threshold", "nan", "not a finite number"),
        ("--ssao-depth-threshold", "-1", "must be 0 or more"),
        ("--radius", "0", "must be above 0"),
    ] {
        let run = render(&[flag, value]);
        run.failed_with(want);
        assert_eq!(run.code, Some(2), "{flag} {value}");
    }
    render(&["--disable-level", "1", "--disable-level", "2"]).failed_with("every level is disabled");
    render(&["--zoom", "0.001"]).failed_with("no fiber is in view");
    assert!(!out.exists());
    render(&["--zoom", "0.001", "--allow-empty"]).succeeded();
    assert!(out.exists());

    // Fibers of one repeated point: no tube to draw.
    let degenerate = scratch("degenerate.vtk");
    std::fs::write(
        &degenerate,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n1 1 1 1 1 1 2 2 2 2 2 2\nLINES 2 6\n2 0 1\n2 2 3\n",
    )
    .unwrap();
    let out2 = scratch("degenerate.png");
    fiberpencil(&["render", s(&degenerate), "--levels", "1", "-o", s(&out2)])
        .failed_with("no shown level has a tube to draw");
}

/// 7. Messages that say what is wrong.
#[test]
fn messages_name_the_real_problem() {
    let far = scratch("far.vtk");
    std::fs::write(
        &far,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0 1 1 1 1e30 0 0\nLINES 1 4\n3 0 1 2\n",
    )
    .unwrap();
    fiberpencil(&["info", s(&far)]).failed_with("point 2 has a coordinate of 1e30 mm, beyond 1e6 mm from the origin");

    let entry = |name: &str| std::fs::read(formats("fibers_trx").join(name)).unwrap();
    let header =
        String::from_utf8(entry("header.json")).unwrap().replace("\"NB_STREAMLINES\": 7", "\"NB_STREAMLINES\": -1");
    let trx = zip_of(&[
        ("header.json", header.into_bytes(), 0),
        ("positions.3.float32", entry("positions.3.float32"), 0),
        ("offsets.uint32", entry("offsets.uint32"), 0),
    ]);
    let path = scratch("negative.trx");
    std::fs::write(&path, trx).unwrap();
    fiberpencil(&["info", s(&path)]).failed_with("header.json's NB_STREAMLINES is -1, not a count of 0 or more");

    let same = scratch("same.vtk");
    std::fs::write(
        &same,
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n0 0 0 9 0 0 0 1 0 9 1 0\nLINES 2 6\n2 0 1\n2 2 3\nCELL_DATA 2\nSCALARS u float 1\nLOOKUP_TABLE default\n0.5 0.5\n",
    )
    .unwrap();
    let out = scratch("same.png");
    fiberpencil(&["render", s(&same), "-o", s(&out)])
        .failed_with("only 1 distinct value, too few for 2 levels: pass --levels 1");

    // A float64 .tck with a point past float32's range and no count line.
    let mut tck = b"mrtrix tracks\ndatatype: Float64LE\nfile: . 64\n".to_vec();
    tck.resize(60, b' ');
    tck.extend(b"END\n");
    for v in [0.0, 0.0, 0.0, 1e300, 0.0, 0.0, f64::NAN, f64::NAN, f64::NAN, f64::INFINITY, f64::INFINITY, f64::INFINITY]
    {
        tck.extend(v.to_le_bytes());
    }
    let path = scratch("far.tck");
    std::fs::write(&path, tck).unwrap();
    fiberpencil(&["info", s(&path)]).failed_with("the point at byte 88 has a coordinate of 1e300, out of range");
}

/// 8. A .tck whose count disagrees with its data reads as MRtrix reads it.
#[test]
fn a_tck_with_a_stale_count_reads_to_its_end_marker_with_a_warning() {
    let tck = std::fs::read(formats("fibers.tck")).unwrap();
    let stale = String::from_utf8_lossy(&tck[..40]).replace("count: 0000000007", "count: 0000000009");
    let mut patched = stale.into_bytes();
    patched.extend(&tck[40..]);
    let path = scratch("stale.tck");
    std::fs::write(&path, &patched).unwrap();
    let run = fiberpencil(&["info", s(&path)]);
    run.succeeded();
    assert!(run.stdout.contains("fibers: 7"), "{}", run.stdout);
    assert!(
        run.stderr.contains("warning:") && run.stderr.contains("counts 9 fibers but it holds 7 up to its end marker"),
        "{}",
        run.stderr
    );
    // Data without its end marker is still refused.
    let path = scratch("cut.tck");
    std::fs::write(&path, &patched[..patched.len() - 12]).unwrap();
    fiberpencil(&["info", s(&path)]).failed_with("before its end marker (Inf): truncated");
}
