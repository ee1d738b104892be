//! TRX: a zip archive (or a folder) of little-endian arrays with a JSON
//! header. positions.3.<float16|float32|float64> are world millimetres
//! (RAS+); offsets.<uint32|uint64> start each fiber; dps/ holds per-fiber
//! data, dpv/ per-point data and groups/ the fibers of each group.
//!
//! Files are memory-mapped: the arrays of a folder, and those stored
//! uncompressed in a zip, are read in place, and float32 positions become
//! the fibers' points without a copy (`Points::Mapped`).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use memmap2::Mmap;

use super::{budget, Fibers, Points, Scalar};
use crate::error::{Error, Result};

/// An entry's bytes: inflated into memory, or a range of a mapped file.
enum Data {
    Owned(Vec<u8>),
    Mapped(Arc<Mmap>, Range<usize>),
}

impl std::ops::Deref for Data {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            Data::Owned(v) => v,
            Data::Mapped(map, range) => &map[range.clone()],
        }
    }
}

/// The files of the archive or folder that TRX defines, by their path inside it.
type Entries = BTreeMap<String, Data>;

/// `path` mapped into memory, read-only.
pub fn map_file(path: &Path) -> Result<Arc<Mmap>> {
    let io = |source| Error::Io { path: path.to_path_buf(), action: "read", source };
    let file = std::fs::File::open(path).map_err(io)?;
    // SAFETY: the mapping is read-only and private to this process. Another program that
    // truncates the file while it is mapped makes reading it fail (SIGBUS), as for every
    // program that maps its input; docs/RELIABILITY.md says so.
    let map = unsafe { memmap2::MmapOptions::new().map(&file) }.map_err(io)?;
    Ok(Arc::new(map))
}

/// Whether `name` (a path inside the archive or folder) is one TRX defines:
/// the header, the positions and offsets, and the arrays of dps/, dpv/
/// and groups/. Nothing else is read.
fn is_trx_entry(name: &str) -> bool {
    let name = name.trim_start_matches("./");
    match name.split_once('/') {
        None => name == "header.json" || name.starts_with("positions.3.") || name.starts_with("offsets."),
        Some((folder, file)) => ["dps", "dpv", "groups"].contains(&folder) && !file.is_empty() && !file.contains('/'),
    }
}

/// The TRX entries of a zip archive held in `bytes`, which is all of `map`
/// where the archive is a mapped file: entries stored uncompressed are then
/// ranges of it, read in place.
fn zip_entries(path: &Path, bytes: &[u8], map: Option<&Arc<Mmap>>) -> Result<Entries> {
    let bad = |e: zip::result::ZipError| Error::format(path, format!("its zip archive is broken ({e})"));
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(bad)?;
    // All the entries together inflate within the budget, each to the size it declares.
    let limit = budget::inflated_limit(bytes.len() as u64);
    let mut left = limit;
    let mut entries = Entries::new();
    for i in 0..archive.len() {
        let mut file = archive.by_index(i).map_err(bad)?;
        if file.is_dir() || !is_trx_entry(file.name()) {
            continue;
        }
        let (name, declared) = (file.name().trim_start_matches("./").to_string(), file.size());
        if let (Some(map), zip::CompressionMethod::Stored) = (map, file.compression()) {
            let start = file.data_start();
            let range = start as usize..start.saturating_add(declared) as usize;
            if file.compressed_size() == declared && range.end <= map.len() {
                entries.insert(name, Data::Mapped(map.clone(), range));
                continue;
            }
        }
        let too_large = || Error::TooLarge {
            path: path.to_path_buf(),
            problem: budget::inflated_too_much("its zip entries together", limit, bytes.len() as u64),
        };
        left = left.checked_sub(declared).ok_or_else(too_large)?;
        let broken = |e: std::io::Error| Error::format(path, format!("zip entry {name} is broken ({e})"));
        let data = budget::read_to_end_within(&mut file, declared).map_err(broken)?.map_err(|()| {
            Error::format(path, format!("zip entry {name} holds more than the {declared} bytes it declares"))
        })?;
        if data.len() as u64 != declared {
            return Err(Error::format(
                path,
                format!("zip entry {name} holds {} of the {declared} bytes it declares", data.len()),
            ));
        }
        entries.insert(name, Data::Owned(data));
    }
    Ok(entries)
}

/// The TRX entries of the folder `root`: regular files inside it (a link
/// may point only within it), within the budget together.
fn folder_entries(root: &Path) -> Result<Entries> {
    let io = |path: &Path, source| Error::Io { path: path.to_path_buf(), action: "read", source };
    if !root.join("header.json").is_file() {
        return Err(Error::format(root, "it is a folder without a header.json, so not a TRX folder"));
    }
    let inside = std::fs::canonicalize(root).map_err(|e| io(root, e))?;
    let mut files = Vec::new();
    for folder in ["", "dps", "dpv", "groups"] {
        let dir = root.join(folder);
        if !folder.is_empty() && !dir.is_dir() {
            continue;
        }
        for entry in std::fs::read_dir(&dir).map_err(|e| io(&dir, e))? {
            let entry = entry.map_err(|e| io(&dir, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let name = if folder.is_empty() { name } else { format!("{folder}/{name}") };
            if is_trx_entry(&name) && !entry.path().is_dir() {
                files.push((name, entry.path()));
            }
        }
    }
    let mut total = 0u64;
    for (name, p) in &files {
        let real = std::fs::canonicalize(p).map_err(|e| io(p, e))?;
        if !real.starts_with(&inside) {
            return Err(Error::format(root, format!("{name} links outside the folder, to {}", real.display())));
        }
        let meta = std::fs::metadata(&real).map_err(|e| io(p, e))?;
        if !meta.is_file() {
            return Err(Error::format(root, format!("{name} is not a regular file")));
        }
        total = total.saturating_add(meta.len());
    }
    budget::check("its files together", total)
        .map_err(|problem| Error::TooLarge { path: root.to_path_buf(), problem })?;
    let mut entries = Entries::new();
    for (name, p) in files {
        let map = map_file(&p)?;
        let range = 0..map.len();
        entries.insert(name, Data::Mapped(map, range));
    }
    Ok(entries)
}

/// An array file's values, from its dtype extension, each as f64 made
/// into a `T` by `convert`.
fn decode<T>(path: &Path, name: &str, data: &[u8], convert: impl Fn(f64) -> T) -> Result<Vec<T>> {
    let dtype = name.rsplit('.').next().unwrap_or("");
    let size = match dtype {
        "float16" | "int16" | "uint16" => 2,
        "float32" | "int32" | "uint32" => 4,
        "float64" | "int64" | "uint64" => 8,
        "int8" | "uint8" | "bool" => 1,
        _ => return Err(Error::format(path, format!("{name} has an unknown dtype {dtype:?}"))),
    };
    if !data.len().is_multiple_of(size) {
        return Err(Error::format(path, format!("{name} is {} bytes, not a whole number of {dtype}", data.len())));
    }
    Ok(data
        .chunks_exact(size)
        .map(|c| {
            convert(match dtype {
                "float16" => half::f16::from_le_bytes([c[0], c[1]]).to_f64(),
                "float32" => f32::from_le_bytes(c.try_into().unwrap()) as f64,
                "float64" => f64::from_le_bytes(c.try_into().unwrap()),
                "int16" => i16::from_le_bytes([c[0], c[1]]) as f64,
                "uint16" => u16::from_le_bytes([c[0], c[1]]) as f64,
                "int32" => i32::from_le_bytes(c.try_into().unwrap()) as f64,
                "uint32" => u32::from_le_bytes(c.try_into().unwrap()) as f64,
                "int64" => i64::from_le_bytes(c.try_into().unwrap()) as f64,
                "uint64" => u64::from_le_bytes(c.try_into().unwrap()) as f64,
                "int8" => c[0] as i8 as f64,
                _ => c[0] as f64,
            })
        })
        .collect())
}

/// An array's values as f32: refused where a finite value does not fit
/// in 32-bit floats (a float64 array), which would become infinite.
fn decode_f32(path: &Path, name: &str, data: &[u8]) -> Result<Vec<f32>> {
    let far = std::cell::Cell::new(None);
    let values = decode(path, name, data, |v| {
        let narrow = v as f32;
        if v.is_finite() && !narrow.is_finite() && far.get().is_none() {
            far.set(Some(v));
        }
        narrow
    })?;
    match far.get() {
        Some(v) => Err(Error::format(path, format!("{name} holds {v:e}, which does not fit in 32-bit floats"))),
        None => Ok(values),
    }
}

/// An array of offsets or fiber indices (`what`): each value a whole
/// number of 0 or more, else a sentence naming the array and the value.
fn decode_whole(path: &Path, name: &str, data: &[u8], what: &str) -> Result<Vec<usize>> {
    decode(path, name, data, |v| v)?
        .into_iter()
        .map(|v| {
            if v < 0.0 {
                Err(Error::format(path, format!("{name}: {what} {v} is negative")))
            } else if v.fract() != 0.0 {
                // Also NaN and infinity, whose fractional part is NaN.
                Err(Error::format(path, format!("{name}: {what} {v} is not a whole number")))
            } else {
                Ok(v as usize)
            }
        })
        .collect()
}

/// The positions as points: read in place where they are float32 in a
/// mapped file (on a little-endian machine, 4-byte aligned), else decoded.
fn points(path: &Path, name: &str, data: &Data, n_points: usize) -> Result<Points> {
    if let Data::Mapped(map, range) = data {
        let aligned = range.start.is_multiple_of(4) && cfg!(target_endian = "little");
        if name.ends_with(".float32") && aligned && Some(range.len()) == n_points.checked_mul(12) {
            return Ok(Points::Mapped { map: map.clone(), offset: range.start, len: n_points });
        }
    }
    let coords = decode_f32(path, name, data)?;
    if Some(coords.len()) != n_points.checked_mul(3) {
        return Err(Error::format(path, format!("{name} holds {} values for {n_points} points", coords.len())));
    }
    Ok(Points::Owned(coords.chunks_exact(3).map(Vec3::from_slice).collect()))
}

/// The single entry whose name is `stem` followed by a dtype.
fn find<'a>(entries: &'a Entries, stem: &str) -> Option<(&'a String, &'a Data)> {
    entries
        .iter()
        .find(|(name, _)| name.strip_prefix(stem).is_some_and(|rest| !rest.contains('/') && !rest.contains('.')))
}

/// The entries under `folder/` with one component per value: (name, values).
fn arrays(path: &Path, entries: &Entries, folder: &str, expected: usize) -> Result<Vec<Scalar>> {
    let mut out = Vec::new();
    for (name, data) in entries.iter().filter(|(n, _)| n.starts_with(&format!("{folder}/"))) {
        let file = &name[folder.len() + 1..];
        let parts: Vec<&str> = file.split('.').collect();
        // name.dtype or name.1.dtype hold one value per item; name.N.dtype N values: skipped.
        let one = parts.len() == 2 || (parts.len() == 3 && parts[1] == "1");
        if !one {
            continue;
        }
        let values = decode_f32(path, name, data)?;
        if values.len() != expected {
            return Err(Error::format(path, format!("{name} has {} values, expected {expected}", values.len())));
        }
        out.push(Scalar { name: parts[0].to_string(), values });
    }
    Ok(out)
}

/// A TRX zip held in memory.
pub fn parse_zip(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    parse_entries(path, &zip_entries(path, bytes, None)?)
}

/// A TRX zip file, mapped.
pub fn parse_zip_file(path: &Path) -> Result<Fibers> {
    let map = map_file(path)?;
    parse_entries(path, &zip_entries(path, &map, Some(&map))?)
}

pub fn parse_folder(path: &Path) -> Result<Fibers> {
    parse_entries(path, &folder_entries(path)?)
}

fn parse_entries(path: &Path, entries: &Entries) -> Result<Fibers> {
    let header = entries.get("header.json").ok_or_else(|| Error::format(path, "it has no header.json"))?;
    let header: serde_json::Value = serde_json::from_slice(header)
        .map_err(|e| Error::format(path, format!("its header.json is not JSON ({e})")))?;
    let count = |key: &str| match &header[key] {
        serde_json::Value::Null => Err(Error::format(path, format!("header.json has no {key}"))),
        v => v
            .as_u64()
            .and_then(|v| usize::try_from(v).ok())
            .ok_or_else(|| Error::format(path, format!("header.json's {key} is {v}, not a count of 0 or more"))),
    };
    let (n_fibers, n_points) = (count("NB_STREAMLINES")?, count("NB_VERTICES")?);
    let (name, data) =
        find(entries, "positions.3.").ok_or_else(|| Error::format(path, "it has no positions.3.<dtype>"))?;
    let size = data.len() / 3;
    if n_points > size {
        return Err(Error::format(path, format!("header.json declares {n_points} points but {name} holds fewer")));
    }
    let points = points(path, name, data, n_points)?;
    let (name, data) = find(entries, "offsets.").ok_or_else(|| Error::format(path, "it has no offsets.<dtype>"))?;
    let mut offsets = decode_whole(path, name, data, "offset")?;
    // Older files end with the total; newer ones hold just the starts.
    let starts = offsets.len();
    if starts != n_fibers && Some(starts) != n_fibers.checked_add(1) {
        return Err(Error::format(
            path,
            format!("header.json's NB_STREAMLINES is {n_fibers} but {name} has {starts} entries (one per fiber, or one more)"),
        ));
    }
    if starts == n_fibers {
        offsets.push(n_points);
    }
    if offsets[0] != 0 || offsets[n_fibers] != n_points || offsets.windows(2).any(|w| w[0] > w[1]) {
        return Err(Error::format(path, format!("{name} is not increasing from 0 to {n_points}")));
    }
    let mut fibers = Fibers {
        fiber_scalars: arrays(path, entries, "dps", n_fibers)?,
        point_scalars: arrays(path, entries, "dpv", n_points)?,
        points,
        offsets,
        ..Default::default()
    };
    for (name, data) in entries.iter().filter(|(n, _)| n.starts_with("groups/")) {
        let members = decode_whole(path, name, data, "streamline index")?;
        let members = members
            .into_iter()
            .map(|m| u32::try_from(m).ok().filter(|_| m < n_fibers).ok_or(m))
            .collect::<std::result::Result<Vec<u32>, usize>>()
            .map_err(|bad| Error::format(path, format!("{name} names fiber {bad} of {n_fibers}")))?;
        let group = name["groups/".len()..].split('.').next().unwrap_or("").to_string();
        fibers.groups.push((group, members));
    }
    if let Some(m) = header["VOXEL_TO_RASMM"].as_array() {
        let m = serde_json::to_string(m).unwrap_or_default();
        fibers
            .notes
            .push(format!("points are world millimetres (TRX): no transform; VOXEL_TO_RASMM of its image: {m}"));
    }
    Ok(fibers)
}
