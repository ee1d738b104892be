//! NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz): the voxels (8- and 16-bit
//! integers as the file holds them, other types as f32 after the header's
//! scaling), and the voxel-to-world affine (RAS+ millimetres)
//! chosen as nibabel chooses it: the sform when its code is set, else the
//! qform, else the base affine from the voxel sizes. Read within the same
//! loading budget as fiber files.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use glam::{DMat3, DMat4, DVec3, DVec4};

use crate::error::{Error, Result};
use crate::fibers::{self, budget};

mod quantiles;
mod voxels;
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
    /// Voxels along i, j, k (and the sizes of further dimensions, if any).
    pub dims: Vec<usize>,
    /// Voxel to world (RAS+ mm).
    pub affine: DMat4,
    pub affine_source: AffineSource,
    /// The NIfTI data type's name (int16, float32, ...).
    pub datatype: &'static str,
    /// Every voxel, i fastest.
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
    use std::io::Read;
    let head = |reader: &mut dyn Read| {
        let mut head = Vec::with_capacity(540);
        reader.take(540).read_to_end(&mut head).map(|_| head).unwrap_or_default()
    };
    // Only a regular file: opening a FIFO would wait for a writer.
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    let open = || std::fs::File::open(path).ok();
    let Some(mut file) = open() else { return false };
    let start = head(&mut file);
    if start.starts_with(&[0x1f, 0x8b]) {
        let Some(file) = open() else { return false };
        return is_nifti(&head(&mut flate2::read::MultiGzDecoder::new(file)));
    }
    is_nifti(&start)
}

/// Reads the volume at `path` (gzipped or not). The file is streamed:
/// its voxels become floats a megabyte at a time, so that neither the
/// file's bytes nor an inflated copy of them are held with the floats.
pub fn load(path: &Path) -> Result<Volume> {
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
        return read_stream(&mut file, Some(meta.len())).map_err(|failure| match failure {
            Failure::Problem(problem) => Error::volume(path, problem),
            Failure::Read(e) => io(e),
        });
    }
    // Inflated within the same budget as a gzipped fiber file.
    let limit = budget::inflated_limit(meta.len());
    let mut stream =
        Counted { inner: flate2::bufread::MultiGzDecoder::new(file).take(limit.saturating_add(1)), read: 0 };
    let volume = read_stream(&mut stream, None);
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
    read_stream(&mut &bytes[..], Some(bytes.len() as u64)).map_err(|failure| match failure {
        Failure::Problem(problem) => problem,
        Failure::Read(e) => e.to_string(),
    })
}

/// Reads an inflated NIfTI stream of `length` bytes (None: not known
/// before its end, as for an inflating stream, which is then read to its
/// end so that a broken or oversized one is found).
fn read_stream(stream: &mut impl Read, length: Option<u64>) -> std::result::Result<Volume, Failure> {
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
    budget::check("its voxels", (voxels as u64).saturating_mul(Voxels::width(name)))?;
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
    let mut data = Voxels::with_capacity(name, voxels, scale);
    let in_head = &head[(start as usize).min(head.len())..];
    let mut voxel_bytes = in_head.chain(stream.by_ref()).take(data_bytes as u64);
    let mut chunk = vec![0u8; CHUNK.min(data_bytes)];
    while data.len() < voxels {
        let want = ((voxels - data.len()) * width).min(chunk.len());
        let got = fill(&mut voxel_bytes, &mut chunk[..want])?;
        if got < want {
            return Err(truncated((data.len() * width + got) as u64).into());
        }
        for b in chunk[..want].chunks_exact(width) {
            let raw = value_of(b, f.big);
            // A NaN or infinite float voxel stays one; a finite one must stay finite.
            if raw.is_finite() && !scale.apply(raw).is_finite() {
                return Err(past_f32(data.len(), raw, scale).into());
            }
            data.push(raw, scale);
        }
    }
    if length.is_none() {
        std::io::copy(stream, &mut std::io::sink())?;
    }
    let (affine, affine_source) = affine(&f, &dims)?;
    Ok(Volume { version: f.version, dims, affine, affine_source, datatype: name, voxels: data })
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

/// The affine as nibabel's `get_best_affine` makes it.
fn affine(f: &Fields, dims: &[usize]) -> std::result::Result<(DMat4, AffineSource), String> {
    let (m, source) = if f.sform_code != 0 {
        let r = f.srow;
        let m = DMat4::from_cols(
            DVec4::new(r[0][0], r[1][0], r[2][0], 0.0),
            DVec4::new(r[0][1], r[1][1], r[2][1], 0.0),
            DVec4::new(r[0][2], r[1][2], r[2][2], 0.0),
            DVec4::new(r[0][3], r[1][3], r[2][3], 1.0),
        );
        (m, AffineSource::Sform(f.sform_code as i32))
    } else if f.qform_code != 0 {
        let [b, c, d] = f.quatern;
        // fillpositive: w from the unit norm, within float32 rounding.
        let w2 = 1.0 - (b * b + c * c + d * d);
        let w = if w2 >= 0.0 {
            w2.sqrt()
        } else if w2 > -3.0 * f32::EPSILON as f64 {
            0.0
        } else {
            return Err(format!("its qform quaternion ({b}, {c}, {d}) has a norm above 1"));
        };
        let rotation = quaternion_matrix(w, b, c, d);
        let mut zooms = DVec3::new(f.pixdim[1], f.pixdim[2], f.pixdim[3]);
        if zooms.min_element() < 0.0 {
            return Err(format!("its voxel sizes {zooms} are negative"));
        }
        // nibabel reads a qfac other than -1 as 1.
        if f.pixdim[0] == -1.0 {
            zooms.z = -zooms.z;
        }
        let m = rotation * DMat3::from_diagonal(zooms);
        let mut out = DMat4::from_mat3(m);
        out.w_axis = DVec4::new(f.qoffset[0], f.qoffset[1], f.qoffset[2], 1.0);
        (out, AffineSource::Qform(f.qform_code as i32))
    } else {
        let shape = DVec3::from_array(std::array::from_fn(|k| dims.get(k).copied().unwrap_or(1) as f64));
        let zooms = DVec3::from_array(std::array::from_fn(|k| if k < dims.len() { f.pixdim[k + 1] } else { 1.0 }))
            * DVec3::new(-1.0, 1.0, 1.0);
        let mut out = DMat4::from_mat3(DMat3::from_diagonal(zooms));
        out.w_axis = (-(shape - 1.0) * 0.5 * zooms).extend(1.0);
        (out, AffineSource::Base)
    };
    if !m.is_finite() {
        return Err("its affine holds a number that is not finite".into());
    }
    if m.determinant().abs() < 1e-12 {
        return Err("its affine is singular: the voxels have no extent in some direction".into());
    }
    Ok((m, source))
}

/// nibabel's quat2mat for the quaternion (w, x, y, z).
fn quaternion_matrix(w: f64, x: f64, y: f64, z: f64) -> DMat3 {
    let n = w * w + x * x + y * y + z * z;
    if n < f64::EPSILON {
        return DMat3::IDENTITY;
    }
    let s = 2.0 / n;
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    let (xx, xy, xz) = (x * xs, x * ys, x * zs);
    let (yy, yz, zz) = (y * ys, y * zs, z * zs);
    // The columns of the matrix nibabel writes row by row.
    DMat3::from_cols(
        DVec3::new(1.0 - (yy + zz), xy + wz, xz - wy),
        DVec3::new(xy - wz, 1.0 - (xx + zz), yz + wx),
        DVec3::new(xz + wy, yz - wx, 1.0 - (xx + yy)),
    )
}

impl Volume {
    /// The voxel at (i, j, k) of the first 3-D volume.
    pub fn at(&self, i: usize, j: usize, k: usize) -> f32 {
        let (nx, ny) = (self.dims[0], self.dims.get(1).copied().unwrap_or(1));
        self.voxels.get((k * ny + j) * nx + i)
    }

    /// The quantiles `qs` (each 0..1) of the finite voxel values; NaN for
    /// a volume without any.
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

    /// NIfTI-1 and NIfTI-2 files streamed a few bytes at a time, their
    /// voxels partly in the header's 540 bytes or past extensions, read as
    /// they are at once; cut short, they are truncated.
    #[test]
    fn a_volume_streamed_in_pieces_is_the_volume() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nifti");
        for name in ["ras.nii", "nifti2.nii", "big-endian.nii", "anatomical.nii", "reoriented_anat_moved.nii"] {
            let bytes = std::fs::read(dir.join(name)).unwrap();
            let whole = parse(&bytes).unwrap();
            let Ok(streamed) = read_stream(&mut Dribble(&bytes), None) else { panic!("{name} does not stream") };
            assert_eq!((&streamed.dims, streamed.affine), (&whole.dims, whole.affine), "{name}");
            assert!(streamed.voxels.iter().zip(whole.voxels.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{name}");
            let cut = read_stream(&mut Dribble(&bytes[..bytes.len() - 1]), None);
            let Err(Failure::Problem(cut)) = cut else { panic!("{name} cut short is read") };
            assert!(cut.starts_with("it is truncated"), "{name}: {cut}");
        }
    }
}
