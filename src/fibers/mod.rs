//! Fiber models: loading, uncertainty, levels and the tube mesh.

pub mod levels;
pub mod synthetic;
pub mod tck;
pub mod trk;
pub mod trx;
pub mod tubes;
pub mod uncertainty;
pub mod vtk;
mod vtk_locate;
mod vtp;

use std::io::Read;
use std::path::Path;

use glam::Vec3;

use crate::error::{Error, Result};

/// A scalar stored with the fibers, one value per fiber or per point.
#[derive(Clone, Debug, PartialEq)]
pub struct Scalar {
    pub name: String,
    pub values: Vec<f32>,
}

/// Polylines in world millimetres with the scalars their file carried.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fibers {
    pub points: Vec<Vec3>,
    /// `offsets[i]..offsets[i + 1]` are the points of fiber `i`.
    pub offsets: Vec<usize>,
    pub fiber_scalars: Vec<Scalar>,
    pub point_scalars: Vec<Scalar>,
    /// Named groups of fibers (TRX groups/): the fiber indices of each.
    pub groups: Vec<(String, Vec<u32>)>,
    /// What the loader did that a user should know: the transform it
    /// applied, what it skipped.
    pub notes: Vec<String>,
}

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

/// Reads a fiber file (or a TRX folder), choosing the format from its
/// content, and from its extension where the content cannot tell.
pub fn load(path: &Path) -> Result<Fibers> {
    if path.is_dir() {
        let fibers = trx::parse_folder(path)?;
        fibers.validate(path)?;
        return Ok(fibers);
    }
    let mut bytes =
        std::fs::read(path).map_err(|source| Error::Io { path: path.to_path_buf(), action: "read", source })?;
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut plain = Vec::new();
        flate2::read::MultiGzDecoder::new(&bytes[..])
            .read_to_end(&mut plain)
            .map_err(|e| Error::format(path, format!("its gzip stream is broken ({e})")))?;
        bytes = plain;
    }
    load_bytes(path, &bytes)
}

/// Parses the bytes of a fiber file; `path` names it in errors and its
/// extension breaks ties.
pub fn load_bytes(path: &Path, bytes: &[u8]) -> Result<Fibers> {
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
    } else if bytes.starts_with(b"PK\x03\x04") || bytes.starts_with(b"PK\x05\x06") {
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
    let path = Path::new(DEFAULT_SCENE_NAME);
    let mut plain = Vec::new();
    flate2::read::GzDecoder::new(DEFAULT_SCENE)
        .read_to_end(&mut plain)
        .map_err(|e| Error::format(path, format!("its gzip stream is broken ({e})")))?;
    load_bytes(path, &plain)
}

/// `path`'s fibers (the embedded scene without one) with a name to show,
/// and per-point scalars from an MRtrix .tsf file where given.
pub fn load_named(path: Option<&Path>, tsf: Option<&Path>) -> Result<(Fibers, String)> {
    let (mut fibers, name) = match path {
        Some(path) => (load(path)?, path.display().to_string()),
        None => (load_default_scene()?, format!("{DEFAULT_SCENE_NAME} (embedded)")),
    };
    if let Some(tsf) = tsf {
        tck::add_tsf(&mut fibers, tsf)?;
    }
    Ok((fibers, name))
}
