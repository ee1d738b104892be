//! MRtrix .tck tracks and .tsf track scalars: a text header ending in
//! "END", then float triplets (or single floats for .tsf) with a NaN
//! between fibers and an Inf at the end. Points are scanner-space
//! millimetres (RAS+), so no transform applies.

use std::path::Path;

use glam::Vec3;

use super::Fibers;
use crate::error::{Error, Result};

struct Header {
    /// Byte offset of the data.
    data: usize,
    float64: bool,
    big_endian: bool,
    count: Option<usize>,
}

fn header(path: &Path, bytes: &[u8], magic: &str) -> Result<Header> {
    if !bytes.starts_with(magic.as_bytes()) {
        return Err(Error::format(path, format!("it does not start with {magic:?}")));
    }
    let end = bytes
        .windows(4)
        .position(|w| w == b"END\n")
        .ok_or_else(|| Error::format(path, "its header has no END line"))?;
    let text = std::str::from_utf8(&bytes[..end]).map_err(|_| Error::format(path, "its header is not text"))?;
    let (mut data, mut datatype, mut count) = (None, None, None);
    for (number, line) in text.lines().enumerate().skip(1) {
        let Some((key, value)) = line.split_once(':') else {
            continue;
        };
        let value = value.trim();
        match key.trim() {
            "file" => {
                let offset = value.strip_prefix('.').map(str::trim).and_then(|v| v.parse::<usize>().ok());
                data = Some(offset.ok_or_else(|| {
                    Error::format(path, format!("line {}: \"file: {value}\" is not \". OFFSET\"", number + 1))
                })?);
            }
            "datatype" => datatype = Some(value.to_string()),
            "count" => count = value.parse::<usize>().ok(),
            _ => {}
        }
    }
    let data = data.ok_or_else(|| Error::format(path, "its header has no \"file: . OFFSET\" line"))?;
    if data < end + 4 || data > bytes.len() {
        return Err(Error::format(path, format!("its data offset {data} is outside the file ({} bytes)", bytes.len())));
    }
    let datatype = datatype.ok_or_else(|| Error::format(path, "its header has no datatype"))?;
    let (float64, big_endian) = match datatype.as_str() {
        "Float32LE" => (false, false),
        "Float32BE" => (false, true),
        "Float64LE" => (true, false),
        "Float64BE" => (true, true),
        other => return Err(Error::format(path, format!("datatype {other:?} is not Float32/Float64 LE/BE"))),
    };
    Ok(Header { data, float64, big_endian, count: count.filter(|&c| c > 0) })
}

/// The data as f64 values (so that a float64 file's values past f32's
/// range are seen as such), with the byte offset of each.
fn values<'a>(h: &'a Header, bytes: &'a [u8]) -> impl Iterator<Item = (usize, f64)> + 'a {
    let size = if h.float64 { 8 } else { 4 };
    bytes[h.data..].chunks_exact(size).enumerate().map(move |(i, c)| {
        let v = match (h.float64, h.big_endian) {
            (false, false) => f32::from_le_bytes(c.try_into().unwrap()) as f64,
            (false, true) => f32::from_be_bytes(c.try_into().unwrap()) as f64,
            (true, false) => f64::from_le_bytes(c.try_into().unwrap()),
            (true, true) => f64::from_be_bytes(c.try_into().unwrap()),
        };
        (h.data + i * size, v)
    })
}

fn truncated(path: &Path, at: usize) -> Error {
    Error::format(path, format!("it ends at byte {at} before its end marker (Inf): truncated"))
}

pub fn parse(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    let h = header(path, bytes, "mrtrix tracks")?;
    let mut fibers = Fibers {
        offsets: vec![0],
        notes: vec!["points are scanner-space millimetres (MRtrix): no transform".into()],
        ..Default::default()
    };
    let mut it = values(&h, bytes);
    loop {
        let Some((at, x)) = it.next() else {
            return Err(truncated(path, bytes.len()));
        };
        let (Some((_, y)), Some((_, z))) = (it.next(), it.next()) else {
            return Err(truncated(path, bytes.len()));
        };
        if [x, y, z].iter().all(|v| v.is_finite()) {
            if let Some(v) = [x, y, z].into_iter().find(|v| v.abs() > f32::MAX as f64) {
                return Err(Error::format(
                    path,
                    format!("the point at byte {at} has a coordinate of {v:e}, out of range"),
                ));
            }
            fibers.points.push(Vec3::new(x as f32, y as f32, z as f32));
        } else if x.is_nan() && y.is_nan() && z.is_nan() {
            if fibers.points.len() > *fibers.offsets.last().unwrap() {
                fibers.offsets.push(fibers.points.len());
            }
        } else if x.is_infinite() && y.is_infinite() && z.is_infinite() {
            break;
        } else {
            return Err(Error::format(path, format!("the point at byte {at} is not finite: ({x}, {y}, {z})")));
        }
    }
    if fibers.points.len() > *fibers.offsets.last().unwrap() {
        fibers.offsets.push(fibers.points.len());
    }
    // MRtrix writes the count when it finishes: interrupted or concatenated
    // runs leave one that disagrees, and MRtrix reads up to the end marker.
    if let Some(count) = h.count.filter(|&c| c != fibers.len()) {
        fibers.warnings.push(format!(
            "{}: its header counts {count} fibers but it holds {} up to its end marker; all {} were read, as MRtrix reads them",
            path.display(),
            fibers.len(),
            fibers.len()
        ));
    }
    Ok(fibers)
}

/// Reads a .tsf file of per-point scalars for `fibers` (from the .tck it
/// belongs to) and adds it as a per-point scalar named after the file.
pub fn add_tsf(fibers: &mut Fibers, path: &Path) -> Result<()> {
    let bytes = super::read_regular_file(path)?;
    let h = header(path, &bytes, "mrtrix track scalars")?;
    let mut scalars = Vec::with_capacity(fibers.points.len());
    let mut fiber = 0;
    let mut in_fiber = 0;
    let mismatch = |fiber: usize| {
        Error::format(path, format!("its fiber {fiber} does not have the same number of values as the tracks' points"))
    };
    let mut ended = false;
    for (_, v) in values(&h, &bytes) {
        if v.is_finite() {
            scalars.push(v as f32);
            in_fiber += 1;
        } else if v.is_nan() {
            if in_fiber > 0 {
                if fiber >= fibers.len() || in_fiber != fibers.offsets[fiber + 1] - fibers.offsets[fiber] {
                    return Err(mismatch(fiber));
                }
                fiber += 1;
                in_fiber = 0;
            }
        } else {
            ended = true;
            break;
        }
    }
    if !ended {
        return Err(truncated(path, bytes.len()));
    }
    if in_fiber > 0 {
        if fiber >= fibers.len() || in_fiber != fibers.offsets[fiber + 1] - fibers.offsets[fiber] {
            return Err(mismatch(fiber));
        }
        fiber += 1;
    }
    if fiber != fibers.len() {
        return Err(Error::format(path, format!("it has values for {fiber} fibers, the tracks have {}", fibers.len())));
    }
    let name = path.file_stem().map_or("tsf".into(), |s| s.to_string_lossy().into_owned());
    fibers.point_scalars.push(super::Scalar { name, values: scalars });
    Ok(())
}
