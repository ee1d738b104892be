//! Fiber models: loading, uncertainty, levels and the tube mesh.

pub mod budget;
pub mod cut;
pub mod levels;
pub mod selection;
pub mod synthetic;
pub mod tck;
pub mod trk;
pub mod trx;
pub mod tubes;
pub mod uncertainty;
pub mod vtk;
mod vtk_locate;
mod vtp;

use std::path::Path;

use glam::Vec3;

use crate::error::{Error, Result};

/// A scalar stored with the fibers, one value per fiber or per point.
#[derive(Clone, Debug, PartialEq)]
pub struct Scalar {
    pub name: String,
    pub values: Vec<f32>,
}

/// The points of every fiber, one after the other: held in memory, or
/// read in place from a memory-mapped file (TRX float32 positions).
#[derive(Clone)]
pub enum Points {
    Owned(Vec<Vec3>),
    /// `len` points from byte `offset` of the mapping (4-byte aligned).
    Mapped {
        map: std::sync::Arc<memmap2::Mmap>,
        offset: usize,
        len: usize,
    },
}

impl Default for Points {
    fn default() -> Self {
        Points::Owned(Vec::new())
    }
}

impl std::ops::Deref for Points {
    type Target = [Vec3];
    fn deref(&self) -> &[Vec3] {
        match self {
            Points::Owned(v) => v,
            Points::Mapped { map, offset, len } => bytemuck::cast_slice(&map[*offset..*offset + len * 12]),
        }
    }
}

impl PartialEq for Points {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl std::fmt::Debug for Points {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let how = if matches!(self, Points::Mapped { .. }) { "mapped" } else { "owned" };
        write!(f, "{} points ({how})", self.len())
    }
}

impl<'a> IntoIterator for &'a Points {
    type Item = &'a Vec3;
    type IntoIter = std::slice::Iter<'a, Vec3>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl From<Vec<Vec3>> for Points {
    fn from(v: Vec<Vec3>) -> Self {
        Points::Owned(v)
    }
}

impl Points {
    pub fn with_capacity(n: usize) -> Self {
        Points::Owned(Vec::with_capacity(n))
    }

    /// The points as a vector, copying mapped ones out first.
    pub fn to_mut(&mut self) -> &mut Vec<Vec3> {
        if let Points::Mapped { .. } = self {
            *self = Points::Owned(self.to_vec());
        }
        match self {
            Points::Owned(v) => v,
            Points::Mapped { .. } => unreachable!("made owned above"),
        }
    }

    pub fn push(&mut self, p: Vec3) {
        self.to_mut().push(p);
    }

    pub fn extend_from_slice(&mut self, points: &[Vec3]) {
        self.to_mut().extend_from_slice(points);
    }

    /// Whether they are read in place from a mapped file.
    pub fn is_mapped(&self) -> bool {
        matches!(self, Points::Mapped { .. })
    }
}

/// Polylines in world millimetres with the scalars their file carried.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fibers {
    pub points: Points,
    /// `offsets[i]..offsets[i + 1]` are the points of fiber `i`.
    pub offsets: Vec<usize>,
    pub fiber_scalars: Vec<Scalar>,
    pub point_scalars: Vec<Scalar>,
    /// Named groups of fibers (TRX groups/): the fiber indices of each.
    pub groups: Vec<(String, Vec<u32>)>,
    /// What the loader did that a user should know: the transform it
    /// applied, what it skipped.
    pub notes: Vec<String>,
    /// What the file got wrong that the loader worked around (every
    /// command prints these).
    pub warnings: Vec<String>,
}

/// Coordinates past this many millimetres are not a brain's: the file's
/// units or transform are wrong, and the passes' depths would overflow.
pub const MAX_COORDINATE_MM: f32 = 1e6;

impl Fibers {
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn fiber(&self, i: usize) -> &[Vec3] {
        &self.points[self.offsets[i]..self.offsets[i + 1]]
    }

    pub fn bounds(&self) -> (Vec3, Vec3) {
        let lo = self.points.iter().fold(Vec3::splat(f32::MAX), |a, &p| a.min(p));
        let hi = self.points.iter().fold(Vec3::splat(f32::MIN), |a, &p| a.max(p));
        (lo, hi)
    }

    /// A tube radius for the fibers' density: an eighth of the mean spacing
    /// the fibers would have if they filled their bounding box side by
    /// side (the square root of its volume over their length), at least
    /// 0.35 mm, so that a sparse bundle gets wide tubes and a whole brain
    /// the thesis's thin ones.
    pub fn density_radius(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let extent = (hi - lo).max(Vec3::splat(1.0));
        let length: f64 =
            (0..self.len()).map(|i| self.fiber(i).windows(2).map(|s| s[0].distance(s[1]) as f64).sum::<f64>()).sum();
        let volume = extent.x as f64 * extent.y as f64 * extent.z as f64;
        (0.125 * (volume / length.max(1e-3)).sqrt()).clamp(0.35, 5.0) as f32
    }

    /// Checks what every loader must guarantee, so the rest of the program
    /// can rely on it: finite points, consistent offsets and scalars, and at
    /// least one fiber.
    pub fn validate(&self, path: &Path) -> Result<()> {
        if self.is_empty() {
            return Err(Error::NoFibers { path: path.to_path_buf() });
        }
        if let Some(i) = self.points.iter().position(|p| !p.is_finite()) {
            return Err(Error::format(path, format!("point {i} has a coordinate that is not a finite number")));
        }
        if let Some(i) = self.points.iter().position(|p| p.abs().max_element() > MAX_COORDINATE_MM) {
            let far = self.points[i].abs().max_element();
            return Err(Error::format(
                path,
                format!(
                    "point {i} has a coordinate of {far:e} mm, beyond {MAX_COORDINATE_MM:e} mm from the origin: its units or transform are wrong"
                ),
            ));
        }
        debug_assert!(self.offsets.windows(2).all(|w| w[0] <= w[1]));
        debug_assert_eq!(self.offsets.last(), Some(&self.points.len()));
        for s in &self.fiber_scalars {
            if s.values.len() != self.len() {
                return Err(Error::format(
                    path,
                    format!("cell scalar {:?} has {} values for {} fibers", s.name, s.values.len(), self.len()),
                ));
            }
        }
        for s in &self.point_scalars {
            if s.values.len() != self.points.len() {
                return Err(Error::format(
                    path,
                    format!("point scalar {:?} has {} values for {} points", s.name, s.values.len(), self.points.len()),
                ));
            }
        }
        Ok(())
    }
}

/// What a path that is neither a regular file nor a folder is.
fn special_kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else {
        "not a regular file"
    }
}

/// Reads a fiber file (or a TRX folder), choosing the format from its
/// content, and from its extension where the content cannot tell. Only a
/// regular file or a TRX folder (recognised by its header.json) is read,
/// within the loading budget (`budget`).
pub fn load(path: &Path) -> Result<Fibers> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "read", source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        let fibers = trx::parse_folder(path)?;
        fibers.validate(path)?;
        return Ok(fibers);
    }
    if meta.is_file() && is_zip(&read_head(path)?) {
        budget::check("the file", meta.len())
            .map_err(|problem| Error::TooLarge { path: path.to_path_buf(), problem })?;
        // Mapped, so that its uncompressed arrays are read in place.
        let fibers = trx::parse_zip_file(path)?;
        fibers.validate(path)?;
        return Ok(fibers);
    }
    load_bytes(path, &read_regular_file(path)?)
}

/// The first bytes of a file, enough to recognise its format.
fn read_head(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let io = |source| Error::Io { path: path.to_path_buf(), action: "read", source };
    let mut head = Vec::with_capacity(8);
    std::fs::File::open(path).map_err(io)?.take(8).read_to_end(&mut head).map_err(io)?;
    Ok(head)
}

fn is_zip(bytes: &[u8]) -> bool {
    bytes.starts_with(b"PK\x03\x04") || bytes.starts_with(b"PK\x05\x06")
}

/// The bytes of `path` if it is a regular file within the budget; a
/// sentence for anything else (a folder, a FIFO, a device).
pub fn read_regular_file(path: &Path) -> Result<Vec<u8>> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "read", source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(Error::format(path, "it is a folder"));
    }
    if !meta.is_file() {
        return Err(Error::format(path, format!("it is {}, not a fiber file or a TRX folder", special_kind(&meta))));
    }
    let too_large = |problem| Error::TooLarge { path: path.to_path_buf(), problem };
    budget::check("the file", meta.len()).map_err(too_large)?;
    std::fs::read(path).map_err(io)
}

/// The data of a gzip file, inflated within the budget.
pub fn gunzip(path: &Path, bytes: &[u8]) -> Result<Vec<u8>> {
    let limit = budget::inflated_limit(bytes.len() as u64);
    match budget::read_to_end_within(flate2::read::MultiGzDecoder::new(bytes), limit) {
        Ok(Ok(plain)) => Ok(plain),
        Ok(Err(())) => Err(Error::TooLarge {
            path: path.to_path_buf(),
            problem: budget::inflated_too_much("its gzip stream", limit, bytes.len() as u64),
        }),
        Err(e) => Err(Error::format(path, format!("its gzip stream is broken ({e})"))),
    }
}

/// Parses the bytes of a fiber file, gzipped or not; `path` names it in
/// errors and its extension breaks ties.
pub fn load_bytes(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        return parse_plain(path, &gunzip(path, bytes)?);
    }
    parse_plain(path, bytes)
}

fn parse_plain(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    let head = &bytes[..bytes.len().min(512)];
    let xml = head.starts_with(b"<?xml") || head.windows(8).any(|w| w == b"<VTKFile");
    let fibers = if bytes.starts_with(b"TRACK") {
        trk::parse(path, bytes)?
    } else if bytes.starts_with(b"# vtk DataFile") {
        vtk::parse_legacy(path, bytes)?
    } else if xml {
        vtk::parse_xml(path, bytes)?
    } else if bytes.starts_with(b"mrtrix tracks") {
        tck::parse(path, bytes)?
    } else if is_zip(bytes) {
        trx::parse_zip(path, bytes)?
    } else {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        return Err(Error::format(
            path,
            format!(
                "its first bytes match none of legacy VTK, VTK XML, TrackVis, MRtrix .tck or TRX (zip){}",
                if ext.is_empty() { String::new() } else { format!(", whatever its .{ext} extension says") }
            ),
        ));
    };
    fibers.validate(path)?;
    Ok(fibers)
}

/// The default scene, built into the binary: whole-brain tractography
/// (data/stroke.trk.gz, see data/README.md).
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../data/stroke.trk.gz");
pub const DEFAULT_SCENE_NAME: &str = "stroke.trk.gz";

pub fn load_default_scene() -> Result<Fibers> {
    load_bytes(Path::new(DEFAULT_SCENE_NAME), DEFAULT_SCENE)
}

/// `path`'s fibers (the embedded scene without one, or the generated
/// `model` with its seed) with a name to show, and per-point scalars from
/// an MRtrix .tsf file where given.
pub fn load_named(
    path: Option<&Path>,
    tsf: Option<&Path>,
    model: Option<(synthetic::Model, u64)>,
) -> Result<(Fibers, String)> {
    let (mut fibers, name) = match (path, model) {
        (Some(path), _) => (load(path)?, path.display().to_string()),
        (None, Some((model, seed))) => {
            let bytes = model.points() as u64 * std::mem::size_of::<Vec3>() as u64;
            budget::check("its points", bytes)
                .map_err(|problem| Error::TooLarge { path: model.to_string().into(), problem })?;
            let fibers =
                model.generate(seed).map_err(|problem| Error::TooLarge { path: model.to_string().into(), problem })?;
            (fibers, format!("{model} (seed {seed})"))
        }
        (None, None) => (load_default_scene()?, format!("{DEFAULT_SCENE_NAME} (embedded)")),
    };
    if let Some(tsf) = tsf {
        tck::add_tsf(&mut fibers, tsf)?;
    }
    Ok((fibers, name))
}
