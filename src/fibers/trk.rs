//! TrackVis .trk: a 1000-byte header, then per fiber a point count, the
//! points with their scalars, and the fiber's properties.

use std::path::Path;

use glam::{DMat4, Mat4, Vec3, Vec4};

use super::{Fibers, Scalar};
use crate::error::{Error, Result};

const HEADER: usize = 1000;

struct Reader<'a> {
    bytes: &'a [u8],
    big_endian: bool,
}

impl Reader<'_> {
    fn word(&self, at: usize) -> [u8; 4] {
        let mut w: [u8; 4] = self.bytes[at..at + 4].try_into().unwrap();
        if self.big_endian {
            w.reverse();
        }
        w
    }
    fn i16(&self, at: usize) -> i16 {
        let b = [self.bytes[at], self.bytes[at + 1]];
        if self.big_endian {
            i16::from_be_bytes(b)
        } else {
            i16::from_le_bytes(b)
        }
    }
    fn i32(&self, at: usize) -> i32 {
        i32::from_le_bytes(self.word(at))
    }
    fn f32(&self, at: usize) -> f32 {
        f32::from_le_bytes(self.word(at))
    }
    fn name(&self, at: usize) -> String {
        let raw = &self.bytes[at..at + 20];
        let end = raw.iter().position(|&b| b == 0).unwrap_or(20);
        String::from_utf8_lossy(&raw[..end]).trim().to_string()
    }
}

/// The transform from the file's point coordinates (voxel millimetres,
/// origin at the corner of the first voxel) to world RAS+ millimetres, and
/// a sentence saying which it is; a problem where vox_to_ras is not
/// finite or flattens the fibers (singular, as a NIfTI affine is refused).
fn voxmm_to_ras(r: &Reader) -> std::result::Result<(Mat4, String), String> {
    let m: [f32; 16] = std::array::from_fn(|i| r.f32(440 + 4 * i));
    let vox_to_ras = Mat4::from_cols_array(&m).transpose();
    if m[15] == 0.0 {
        // Version 1 files, and version 2 files that left it empty.
        return Ok((Mat4::IDENTITY, "no vox_to_ras in the header: points taken as they are (voxel mm)".into()));
    }
    if !vox_to_ras.is_finite() {
        return Err("its vox_to_ras transform holds a number that is not finite".into());
    }
    if DMat4::from_cols_array(&m.map(f64::from)).determinant().abs() < 1e-12 {
        return Err("its vox_to_ras transform is singular: the voxels have no extent in some direction".into());
    }
    let size = Vec3::new(r.f32(12), r.f32(16), r.f32(20));
    let size = Vec3::select(size.cmpgt(Vec3::ZERO), size, Vec3::ONE);
    let rows: Vec<String> = m.chunks(4).map(|row| format!("{row:?}")).collect();
    let note =
        format!("applied vox_to_ras {} after dividing by voxel size {size} and shifting half a voxel", rows.join(" "));
    Ok((vox_to_ras * Mat4::from_translation(Vec3::splat(-0.5)) * Mat4::from_scale(size.recip()), note))
}

/// The header's reader (its byte order found), its per-point scalars and
/// per-fiber properties counts, checked.
fn read_header<'a>(path: &Path, bytes: &'a [u8]) -> Result<(Reader<'a>, usize, usize)> {
    if bytes.len() < HEADER {
        return Err(Error::format(path, format!("its TrackVis header is truncated ({} of 1000 bytes)", bytes.len())));
    }
    let le = i32::from_le_bytes(bytes[996..1000].try_into().unwrap());
    let big_endian = match le {
        1000 => false,
        _ if i32::from_be_bytes(bytes[996..1000].try_into().unwrap()) == 1000 => true,
        other => return Err(Error::format(path, format!("its header size field (byte 996) is {other}, not 1000"))),
    };
    let r = Reader { bytes, big_endian };
    let version = r.i32(992);
    if !(1..=2).contains(&version) {
        return Err(Error::format(path, format!("TrackVis version {version} is not 1 or 2")));
    }
    let n_scalars = r.i16(36);
    let n_props = r.i16(238);
    if !(0..=10).contains(&n_scalars) || !(0..=10).contains(&n_props) {
        return Err(Error::format(
            path,
            format!("it declares {n_scalars} scalars and {n_props} properties (at most 10 each)"),
        ));
    }
    Ok((r, n_scalars as usize, n_props as usize))
}

pub fn parse(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    let (r, n_scalars, n_props) = read_header(path, bytes)?;
    let n_count = r.i32(988);
    // 0 means the count is unknown.
    let declared = usize::try_from(n_count)
        .map_err(|_| Error::format(path, format!("its header's n_count is {n_count}, not a count of 0 or more")))?;
    let (to_ras, transform) = voxmm_to_ras(&r).map_err(|problem| Error::format(path, problem))?;

    let mut fibers = Fibers {
        offsets: vec![0],
        point_scalars: (0..n_scalars).map(|i| Scalar { name: r.name(38 + 20 * i), values: Vec::new() }).collect(),
        fiber_scalars: (0..n_props).map(|i| Scalar { name: r.name(240 + 20 * i), values: Vec::new() }).collect(),
        notes: vec![transform],
        ..Default::default()
    };
    let mut at = HEADER;
    while at < bytes.len() {
        if bytes.len() - at < 4 {
            return Err(Error::format(path, format!("it ends inside a fiber's point count at byte {at}")));
        }
        let n = r.i32(at);
        // The record's bytes after the count; None where n is below 1.
        let record = usize::try_from(n)
            .ok()
            .filter(|&n| n >= 1)
            .and_then(|n| n.checked_mul((3 + n_scalars) * 4))
            .and_then(|b| b.checked_add(n_props * 4));
        if record.is_none_or(|record| record > bytes.len() - at - 4) {
            return Err(Error::format(
                path,
                if n < 1 {
                    format!("fiber {} at byte {at} has {n} points", fibers.len())
                } else {
                    format!("fiber {} at byte {at} declares {n} points but the file ends first", fibers.len())
                },
            ));
        }
        at += 4;
        for _ in 0..n {
            let p = Vec3::new(r.f32(at), r.f32(at + 4), r.f32(at + 8));
            fibers.points.push((to_ras * Vec4::from((p, 1.0))).truncate());
            for (s, scalar) in fibers.point_scalars.iter_mut().enumerate() {
                scalar.values.push(r.f32(at + 12 + 4 * s));
            }
            at += (3 + n_scalars) * 4;
        }
        for prop in fibers.fiber_scalars.iter_mut() {
            prop.values.push(r.f32(at));
            at += 4;
        }
        fibers.offsets.push(fibers.points.len());
    }
    if declared != 0 && declared != fibers.len() {
        return Err(Error::format(
            path,
            format!("its header declares {declared} fibers but it holds {}", fibers.len()),
        ));
    }
    Ok(fibers)
}
