//! NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz): the voxels (8- and 16-bit
//! integers as the file holds them, other types as f32 after the header's
//! scaling), and the voxel-to-world affine (RAS+ millimetres)
//! chosen as nibabel chooses it: the sform when its code is set, else the
//! qform, else the base affine from the voxel sizes. Read within the same
//! loading budget as fiber files.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use glam::DMat4;

use crate::error::{Error, Result};
use crate::fibers::{self, budget};

mod affine;
mod quantiles;
mod voxels;
use affine::affine;
pub use quantiles::quantiles;
pub use voxels::{Scale, Voxels};

/// Where a volume's affine came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AffineSource {
    Sform(i32),
    Qform(i32),
    /// Neither code set: voxel sizes about the centre, x flipped (nibabel's base affine).
    Base,
}

#[derive(Clone, Debug)]
pub struct Volume {
    /// NIfTI-1 or NIfTI-2.
    pub version: u8,
    /// Voxels along i, j, k (and the sizes of further dimensions, if
    /// any): the file's whole shape, whatever `voxels` holds of it.
    pub dims: Vec<usize>,
    /// Voxel to world (RAS+ mm).
    pub affine: DMat4,
    pub affine_source: AffineSource,
    /// The NIfTI data type's name (int16, float32, ...).
    pub datatype: &'static str,
    /// The voxels held, i fastest: every voxel (`load`), or those of one
    /// 3-D volume of a 4-D to 7-D file (`load_index`).
    pub voxels: Voxels,
}

/// Whether `bytes` (inflated) start with a NIfTI-1 or NIfTI-2 header.
pub fn is_nifti(bytes: &[u8]) -> bool {
    header(bytes).is_some()
}

/// The NIfTI version of the header `bytes` start with, and whether it is
/// big-endian: its first int32 is its size (348 or 540) in either byte
/// order, and its magic is that version's.
fn header(bytes: &[u8]) -> Option<(u8, bool)> {
    let first: [u8; 4] = bytes.get(..4)?.try_into().ok()?;
    let magic = |at: usize, names: [&[u8]; 2]| bytes.get(at..at + 3).is_some_and(|m| names.contains(&m));
    [(1, 348, 344, [&b"n+1"[..], b"ni1"]), (2, 540, 4, [&b"n+2"[..], b"ni2"])].into_iter().find_map(
        |(version, size, at, names)| {
            let big = i32::from_be_bytes(first) == size;
            let sized = i32::from_le_bytes(first) == size || big;
            (sized && bytes.len() >= size as usize && magic(at, names)).then_some((version, big))
        },
    )
}

/// Whether the regular file at `path` holds a NIfTI header (inflating a
/// gzip stream's first bytes only); false where it cannot be read.
pub fn sniff(path: &Path) -> bool {
    head(path).is_some_and(|head| is_nifti(&head))
}

/// The shape the NIfTI header of the file at `path` gives (inflating a
/// gzip stream's first bytes only); None where it cannot be read, which
/// `load` then says why.
pub fn shape(path: &Path) -> Option<Vec<usize>> {
    let f = fields(&head(path)?).ok()?;
    let ndim = usize::try_from(f.dim[0]).ok().filter(|n| (1..=7).contains(n))?;
    f.dim[1..=ndim].iter().map(|&d| usize::try_from(d).ok().filter(|&d| d > 0)).collect()
}

/// How many 3-D volumes a volume of `dims` holds: the product of the
/// dimensions past the third (1 for a 3-D one).
pub fn volume_count(dims: &[usize]) -> usize {
    dims.iter().skip(3).product()
}

/// The first 540 bytes of the regular file at `path`, inflated where it
/// is gzipped; None where it cannot be read.
fn head(path: &Path) -> Option<Vec<u8>> {
    let head = |reader: &mut dyn Read| {
        let mut head = Vec::with_capacity(540);
        reader.take(540).read_to_end(&mut head).map(|_| head).ok()
    };
    // Only a regular file: opening a FIFO would wait for a writer.
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return None;
    }
    let open = || std::fs::File::open(path).ok();
    let start = head(&mut open()?)?;
    if start.starts_with(&[0x1f, 0x8b]) {
        return head(&mut flate2::read::MultiGzDecoder::new(open()?));
    }
    Some(start)
}

/// Reads the volume at `path` (gzipped or not), every voxel of it. The
/// file is streamed: its voxels become floats a megabyte at a time, so
/// that neither the file's bytes nor an inflated copy of them are held
/// with the floats.
pub fn load(path: &Path) -> Result<Volume> {
    load_held(path, None)
}

/// Reads 3-D volume `index` of the volume at `path` (the dimensions past
/// the third counted as one, the fourth fastest; 0 for a 3-D one), as
/// `load` does but keeping that volume's voxels only: the others are
/// read, checked and dropped as they stream by. Its `dims` are still the
/// file's whole shape. An index past the last volume is refused.
pub fn load_index(path: &Path, index: usize) -> Result<Volume> {
    load_held(path, Some(index))
}

/// `load` (`index` None) or `load_index`.
fn load_held(path: &Path, index: Option<usize>) -> Result<Volume> {
    // The fiber loaders' file checks, said of a volume.
    let as_volume = |e: Error| match e {
        Error::Format { path, problem } => {
            Error::Volume { path, problem: problem.replace("not a fiber file or a TRX folder", "not a NIfTI file") }
        }
        e => e,
    };
    let io = |source| Error::Io { path: path.to_path_buf(), action: "read", source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        // The fiber loaders name a folder or a special file before reading anything from it.
        let refusal = fibers::read_regular_file(path).err();
        return Err(refusal.map_or_else(|| Error::volume(path, "it is not a regular file"), as_volume));
    }
    let too_large = |problem| Error::TooLarge { path: path.to_path_buf(), problem };
    budget::check("the file", meta.len()).map_err(too_large)?;
    let mut file = BufReader::with_capacity(CHUNK, std::fs::File::open(path).map_err(io)?);
    if !file.fill_buf().map_err(io)?.starts_with(&[0x1f, 0x8b]) {
        return read_stream(&mut file, Some(meta.len()), index).map_err(|failure| match failure {
            Failure::Problem(problem) => Error::volume(path, problem),
            Failure::Read(e) => io(e),
        });
    }
    // Inflated within the same budget as a gzipped fiber file.
    let limit = budget::inflated_limit(meta.len());
    let mut stream =
        Counted { inner: flate2::bufread::MultiGzDecoder::new(file).take(limit.saturating_add(1)), read: 0 };
    let volume = read_stream(&mut stream, None, index);
    if stream.read > limit {
        return Err(too_large(budget::inflated_too_much("its gzip stream", limit, meta.len())));
    }
    volume.map_err(|failure| match failure {
        Failure::Problem(problem) => Error::volume(path, problem),
        Failure::Read(e) => Error::volume(path, format!("its gzip stream is broken ({e})")),
    })
}

/// How many bytes of voxels are converted at a time.
const CHUNK: usize = 1 << 20;

/// A reader that counts the bytes read through it.
struct Counted<R> {
    inner: R,
    read: u64,
}

impl<R: Read> Read for Counted<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        Ok(n)
    }
}

/// Why a volume could not be read: a sentence, or its stream's own error.
enum Failure {
    Problem(String),
    Read(std::io::Error),
}

impl From<String> for Failure {
    fn from(problem: String) -> Self {
        Failure::Problem(problem)
    }
}

impl From<&str> for Failure {
    fn from(problem: &str) -> Self {
        Failure::Problem(problem.into())
    }
}

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Read(e)
    }
}

/// Reads into `buf` until it is full or the stream ends; how many bytes it holds.
fn fill(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match reader.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// A header field reader in the file's byte order.
struct Header<'a> {
    bytes: &'a [u8],
    big: bool,
}

impl Header<'_> {
    fn raw<const N: usize>(&self, at: usize) -> [u8; N] {
        let mut b: [u8; N] = self.bytes[at..at + N].try_into().expect("within the header");
        if self.big {
            b.reverse();
        }
        b
    }
    fn i16(&self, at: usize) -> i64 {
        i16::from_le_bytes(self.raw(at)) as i64
    }
    fn i32(&self, at: usize) -> i64 {
        i32::from_le_bytes(self.raw(at)) as i64
    }
    fn i64(&self, at: usize) -> i64 {
        i64::from_le_bytes(self.raw(at))
    }
    fn f32(&self, at: usize) -> f64 {
        f32::from_le_bytes(self.raw(at)) as f64
    }
    fn f64(&self, at: usize) -> f64 {
        f64::from_le_bytes(self.raw(at))
    }
}

/// The fields both versions share, read at each version's offsets.
struct Fields {
    version: u8,
    big: bool,
    datatype: i64,
    dim: [i64; 8],
    pixdim: [f64; 8],
    vox_offset: f64,
    scl_slope: f64,
    scl_inter: f64,
    qform_code: i64,
    sform_code: i64,
    quatern: [f64; 3],
    qoffset: [f64; 3],
    srow: [[f64; 4]; 3],
}

fn fields(bytes: &[u8]) -> std::result::Result<Fields, String> {
    let Some((version, big)) = header(bytes) else {
        return Err(if bytes.len() < 348 {
            format!("it is {} bytes long, shorter than a NIfTI header", bytes.len())
        } else {
            "it is not a NIfTI-1 or NIfTI-2 file (no n+1, ni1, n+2 or ni2 magic)".into()
        });
    };
    let h = Header { bytes, big };
    Ok(if version == 1 {
        Fields {
            version,
            big,
            datatype: h.i16(70),
            dim: std::array::from_fn(|k| h.i16(40 + 2 * k)),
            pixdim: std::array::from_fn(|k| h.f32(76 + 4 * k)),
            vox_offset: h.f32(108),
            scl_slope: h.f32(112),
            scl_inter: h.f32(116),
            qform_code: h.i16(252),
            sform_code: h.i16(254),
            quatern: std::array::from_fn(|k| h.f32(256 + 4 * k)),
            qoffset: std::array::from_fn(|k| h.f32(268 + 4 * k)),
            srow: std::array::from_fn(|r| std::array::from_fn(|c| h.f32(280 + 16 * r + 4 * c))),
        }
    } else {
        Fields {
            version,
            big,
            datatype: h.i16(12),
            dim: std::array::from_fn(|k| h.i64(16 + 8 * k)),
            pixdim: std::array::from_fn(|k| h.f64(104 + 8 * k)),
            vox_offset: h.i64(168) as f64,
            scl_slope: h.f64(176),
            scl_inter: h.f64(184),
            qform_code: h.i32(344),
            sform_code: h.i32(348),
            quatern: std::array::from_fn(|k| h.f64(352 + 8 * k)),
            qoffset: std::array::from_fn(|k| h.f64(376 + 8 * k)),
            srow: std::array::from_fn(|r| std::array::from_fn(|c| h.f64(400 + 32 * r + 8 * c))),
        }
    })
}

/// Reads one value of a data type from its bytes, big-endian or not.
type ReadValue = fn(&[u8], bool) -> f64;

/// A NIfTI data type: its name, bytes a value, and the value as f64.
fn datatype(code: i64) -> Option<(&'static str, usize, ReadValue)> {
    fn get<const N: usize>(b: &[u8], big: bool) -> [u8; N] {
        let mut a: [u8; N] = b[..N].try_into().unwrap();
        if big {
            a.reverse();
        }
        a
    }
    Some(match code {
        2 => ("uint8", 1, |b, _| b[0] as f64),
        256 => ("int8", 1, |b, _| b[0] as i8 as f64),
        4 => ("int16", 2, |b, big| i16::from_le_bytes(get(b, big)) as f64),
        512 => ("uint16", 2, |b, big| u16::from_le_bytes(get(b, big)) as f64),
        8 => ("int32", 4, |b, big| i32::from_le_bytes(get(b, big)) as f64),
        768 => ("uint32", 4, |b, big| u32::from_le_bytes(get(b, big)) as f64),
        1024 => ("int64", 8, |b, big| i64::from_le_bytes(get(b, big)) as f64),
        1280 => ("uint64", 8, |b, big| u64::from_le_bytes(get(b, big)) as f64),
        16 => ("float32", 4, |b, big| f32::from_le_bytes(get(b, big)) as f64),
        64 => ("float64", 8, |b, big| f64::from_le_bytes(get(b, big))),
        _ => return None,
    })
}

/// Parses an inflated NIfTI file; a sentence's problem on failure.
pub fn parse(bytes: &[u8]) -> std::result::Result<Volume, String> {
    read_stream(&mut &bytes[..], Some(bytes.len() as u64), None).map_err(|failure| match failure {
        Failure::Problem(problem) => problem,
        Failure::Read(e) => e.to_string(),
    })
}

/// Reads an inflated NIfTI stream of `length` bytes (None: not known
/// before its end, as for an inflating stream, which is then read to its
/// end so that a broken or oversized one is found), keeping every voxel
/// or those of 3-D volume `index`.
fn read_stream(
    stream: &mut impl Read,
    length: Option<u64>,
    index: Option<usize>,
) -> std::result::Result<Volume, Failure> {
    let mut head = Vec::with_capacity(540);
    stream.by_ref().take(540).read_to_end(&mut head)?;
    let f = fields(&head)?;
    let ndim = f.dim[0];
    if !(1..=7).contains(&ndim) {
        return Err(format!("its dim[0] is {ndim}: a NIfTI file has 1 to 7 dimensions").into());
    }
    let dims: Vec<usize> = (1..=ndim as usize)
        .map(|k| usize::try_from(f.dim[k]).ok().filter(|&d| d > 0))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("its dimensions {:?} are not all positive", &f.dim[1..=ndim as usize]))?;
    let (name, width, value_of) = datatype(f.datatype)
        .ok_or_else(|| format!("its data type {} is not a scalar type fiberpencil reads", f.datatype))?;
    let voxels = dims.iter().try_fold(1usize, |n, &d| n.checked_mul(d)).ok_or("its dimensions overflow")?;
    let data_bytes = voxels.checked_mul(width).ok_or("its dimensions overflow")?;
    let kept = held(&dims, index)?;
    budget::check("its voxels", (kept.len() as u64).saturating_mul(Voxels::width(name)))?;
    let offset = f.vox_offset;
    if !offset.is_finite() || offset < 0.0 || offset.fract() != 0.0 {
        return Err(format!("its vox_offset {offset} is not a byte offset").into());
    }
    let past_end = |length: u64| {
        format!("its vox_offset {} is past the end of the file, which has {length} bytes", number(offset))
    };
    if let Some(length) = length.filter(|&l| offset > l as f64) {
        return Err(past_end(length).into());
    }
    let start = (offset as u64).max(if f.version == 1 { 348 } else { 540 });
    let end = start.checked_add(data_bytes as u64).ok_or("its dimensions overflow")?;
    let truncated = |has: u64| {
        format!(
            "it is truncated: {voxels} voxels of {name} need {data_bytes} bytes from byte {start}, the file has {has}"
        )
    };
    if let Some(length) = length.filter(|&l| l < end) {
        return Err(truncated(length.saturating_sub(start)).into());
    }
    // Up to the voxels: the header's extensions, skipped.
    let mut at = head.len() as u64;
    if start > at {
        at += std::io::copy(&mut stream.by_ref().take(start - at), &mut std::io::sink())?;
        if at < start {
            return Err(past_end(at).into());
        }
    }
    let scale = scaling(&f)?;
    let in_head = &head[(start as usize).min(head.len())..];
    let mut voxel_bytes = in_head.chain(stream.by_ref()).take(data_bytes as u64);
    let data = read_voxels(&mut voxel_bytes, (name, width, value_of), f.big, scale, voxels, kept, truncated)?;
    if length.is_none() {
        std::io::copy(stream, &mut std::io::sink())?;
    }
    let (affine, affine_source) = affine(&f, &dims)?;
    Ok(Volume { version: f.version, dims, affine, affine_source, datatype: name, voxels: data })
}

/// Reads `count` voxels of the data type `(name, width, value_of)` from
/// `bytes` a chunk at a time, checking each and holding those of `kept`;
/// `truncated` says how the bytes ran out, given how many there were.
fn read_voxels(
    bytes: &mut impl Read,
    (name, width, value_of): (&str, usize, ReadValue),
    big: bool,
    scale: Scale,
    count: usize,
    kept: std::ops::Range<usize>,
    truncated: impl Fn(u64) -> String,
) -> std::result::Result<Voxels, Failure> {
    let mut data = Voxels::with_capacity(name, kept.len(), scale);
    let mut chunk = vec![0u8; CHUNK.min(count * width)];
    let mut seen = 0;
    while seen < count {
        let want = ((count - seen) * width).min(chunk.len());
        let got = fill(bytes, &mut chunk[..want])?;
        if got < want {
            return Err(truncated((seen * width + got) as u64).into());
        }
        for b in chunk[..want].chunks_exact(width) {
            let raw = value_of(b, big);
            // A NaN or infinite float voxel stays one; a finite one must stay finite.
            if raw.is_finite() && !scale.apply(raw).is_finite() {
                return Err(past_f32(seen, raw, scale).into());
            }
            if kept.contains(&seen) {
                data.push(raw, scale);
            }
            seen += 1;
        }
    }
    Ok(data)
}

/// The voxels (in the file's order) that volume `index` of a volume of
/// `dims` holds, or all of them; an index past the last is refused.
fn held(dims: &[usize], index: Option<usize>) -> std::result::Result<std::ops::Range<usize>, String> {
    let per_volume: usize = dims.iter().take(3).product();
    let count = volume_count(dims);
    match index {
        None => Ok(0..per_volume * count),
        Some(i) if i < count => Ok(i * per_volume..(i + 1) * per_volume),
        Some(i) => Err(format!("it holds {}, so it has no volume {i}", volumes(count))),
    }
}

/// How a sentence counts `count` 3-D volumes and their indices: "1
/// volume (0)" or "5 volumes, 0 to 4".
pub fn volumes(count: usize) -> String {
    match count {
        1 => "1 volume (0)".into(),
        n => format!("{n} volumes, 0 to {}", n - 1),
    }
}

/// The header's scaling (slope, intercept), by nibabel's rule: none
/// where the slope is 0 or not finite.
fn scaling(f: &Fields) -> std::result::Result<Scale, String> {
    if f.scl_slope == 0.0 || !f.scl_slope.is_finite() {
        Ok(Scale { slope: 1.0, inter: 0.0 })
    } else if !f.scl_inter.is_finite() {
        Err(format!("its scl_inter {} is not a finite number", f.scl_inter))
    } else {
        Ok(Scale { slope: f.scl_slope, inter: f.scl_inter })
    }
}

/// Why voxel `i`, finite in the file as `raw`, is refused once scaled.
fn past_f32(i: usize, raw: f64, Scale { slope, inter }: Scale) -> String {
    let scaled = if (slope, inter) == (1.0, 0.0) {
        String::new()
    } else {
        format!(" times scl_slope {} plus scl_inter {}", number(slope), number(inter))
    };
    format!("voxel {i}'s value {}{scaled} does not fit in 32-bit floats", number(raw))
}

/// A header number as a sentence shows it: as the float32 it was where it
/// was one (NIfTI-1), and with an exponent where it is large.
fn number(v: f64) -> String {
    let narrow = v as f32;
    match (v.abs() >= 1e15, narrow as f64 == v) {
        (true, true) => format!("{narrow:e}"),
        (true, false) => format!("{v:e}"),
        (false, true) => narrow.to_string(),
        (false, false) => v.to_string(),
    }
}

impl Volume {
    /// The voxel at (i, j, k) of the first 3-D volume held (the one held,
    /// for a volume read by `load_index`).
    pub fn at(&self, i: usize, j: usize, k: usize) -> f32 {
        let (nx, ny) = (self.dims[0], self.dims.get(1).copied().unwrap_or(1));
        self.voxels.get((k * ny + j) * nx + i)
    }

    /// How many 3-D volumes its shape holds (1 for a 3-D one), whatever
    /// `voxels` holds of them.
    pub fn volume_count(&self) -> usize {
        volume_count(&self.dims)
    }

    /// The quantiles `qs` (each 0..1) of the finite voxel values held; NaN
    /// for a volume without any.
    pub fn percentiles(&self, qs: &[f64]) -> Vec<f32> {
        quantiles(|| self.voxels.iter().filter(|v| v.is_finite()), qs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reader that gives at most 7 bytes a call.
    struct Dribble<'a>(&'a [u8]);

    impl Read for Dribble<'_> {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            let n = buf.len().min(7).min(self.0.len());
            buf[..n].copy_from_slice(&self.0[..n]);
            self.0 = &self.0[n..];
            Ok(n)
        }
    }

    fn inflate(bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(bytes).read_to_end(&mut out).unwrap();
        out
    }

    /// NIfTI-1 and NIfTI-2 files streamed a few bytes at a time, their
    /// voxels partly in the header's 540 bytes or past extensions, read as
    /// they are at once, and each 3-D volume of a 4-D one read alone as
    /// that part of them; cut short, they are truncated.
    #[test]
    fn a_volume_streamed_in_pieces_is_the_volume() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nifti");
        let names = ["ras.nii", "nifti2.nii", "big-endian.nii", "anatomical.nii", "reoriented_anat_moved.nii"];
        for name in names.into_iter().chain(["four-d.nii.gz", "example_nifti2.nii.gz"]) {
            let bytes = std::fs::read(dir.join(name)).unwrap();
            let bytes = if name.ends_with(".gz") { inflate(&bytes) } else { bytes };
            let whole = parse(&bytes).unwrap();
            let Ok(streamed) = read_stream(&mut Dribble(&bytes), None, None) else { panic!("{name} does not stream") };
            assert_eq!((&streamed.dims, streamed.affine), (&whole.dims, whole.affine), "{name}");
            assert!(streamed.voxels.iter().zip(whole.voxels.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{name}");
            for index in 0..whole.volume_count() {
                let one = read_stream(&mut Dribble(&bytes), None, Some(index)).ok().expect("one volume streams");
                let n = one.voxels.len();
                assert_eq!((n * whole.volume_count(), &one.dims), (whole.voxels.len(), &whole.dims), "{name}");
                let part = whole.voxels.iter().skip(index * n).take(n);
                assert!(one.voxels.iter().zip(part).all(|(a, b)| a.to_bits() == b.to_bits()), "{name} {index}");
            }
            let past = read_stream(&mut &bytes[..], None, Some(whole.volume_count()));
            let Err(Failure::Problem(past)) = past else { panic!("{name} has a volume past its last") };
            assert!(past.ends_with(&format!("so it has no volume {}", whole.volume_count())), "{name}: {past}");
            let cut = read_stream(&mut Dribble(&bytes[..bytes.len() - 1]), None, None);
            let Err(Failure::Problem(cut)) = cut else { panic!("{name} cut short is read") };
            assert!(cut.starts_with("it is truncated"), "{name}: {cut}");
        }
    }
}
