//! VTK polydata (POINTS + LINES) through vtkio: legacy files (ASCII or
//! BINARY, versions 3.0 to 5.1) and XML PolyData (.vtp: ascii, binary or
//! appended data, zlib-compressed or not).

use std::path::Path;

use glam::Vec3;
use vtkio::model::{Attribute, DataSet, ElementType, IOBuffer, Piece, VertexNumbers};

use super::{Fibers, Scalar};
use crate::error::{Error, Result};

/// Counts in a header that exceed the file's size cannot be honest: reject
/// them before the parser sizes anything by them.
fn check_declared_counts(path: &Path, bytes: &[u8]) -> Result<()> {
    const KEYWORDS: [&str; 8] =
        ["POINTS", "LINES", "VERTICES", "POLYGONS", "TRIANGLE_STRIPS", "POINT_DATA", "CELL_DATA", "OFFSETS"];
    for (at, line) in bytes.split(|&b| b == b'\n').scan(0usize, |at, l| {
        let start = *at;
        *at += l.len() + 1;
        Some((start, l))
    }) {
        let Ok(text) = std::str::from_utf8(line) else {
            continue;
        };
        let mut words = text.split_ascii_whitespace();
        let Some(key) = words.next() else { continue };
        if !KEYWORDS.contains(&key) {
            continue;
        }
        for count in words.filter_map(|w| w.parse::<u64>().ok()) {
            if count > bytes.len() as u64 {
                return Err(Error::format(
                    path,
                    format!("{key} at byte {at} declares {count} items but the file has only {} bytes", bytes.len()),
                ));
            }
        }
    }
    Ok(())
}

/// An array's values as f32 (None where they are not numbers), refused
/// where a finite value does not fit in 32-bit floats (a double array),
/// which would become infinite.
fn to_f32(path: &Path, what: &str, buf: &IOBuffer) -> Result<Option<Vec<f32>>> {
    let wide = match buf {
        IOBuffer::F32(v) => return Ok(Some(v.clone())),
        other => other.cast_into::<f64>(),
    };
    let Some(wide) = wide else { return Ok(None) };
    if let Some(far) = wide.iter().find(|v| v.is_finite() && !(**v as f32).is_finite()) {
        return Err(Error::format(path, format!("{what} hold {far:e}, which does not fit in 32-bit floats")));
    }
    Ok(Some(wide.into_iter().map(|x| x as f32).collect()))
}

/// The connectivity list and each cell's (start, end) in it.
type Cells = (Vec<u64>, Vec<(usize, usize)>);

fn cells(lines: VertexNumbers) -> Option<Cells> {
    match lines {
        VertexNumbers::Legacy { num_cells, vertices } => {
            let mut ranges = Vec::with_capacity(num_cells as usize);
            let mut i = 0usize;
            for _ in 0..num_cells {
                let n = *vertices.get(i)? as usize;
                let end = i.checked_add(1 + n).filter(|&e| e <= vertices.len())?;
                ranges.push((i + 1, end));
                i = end;
            }
            (i == vertices.len()).then_some(())?;
            Some((vertices.into_iter().map(u64::from).collect(), ranges))
        }
        VertexNumbers::XML { connectivity, offsets } => {
            // Version 5 files store a leading 0; XML files do not.
            let mut start = 0u64;
            let ends = if offsets.first() == Some(&0) { &offsets[1..] } else { &offsets[..] };
            let mut ranges = Vec::with_capacity(ends.len());
            for &end in ends {
                if end < start || end > connectivity.len() as u64 {
                    return None;
                }
                ranges.push((start as usize, end as usize));
                start = end;
            }
            Some((connectivity, ranges))
        }
    }
}

/// Cells, not counting the leading 0 offset of version 5 files.
fn real_cells(v: &VertexNumbers) -> usize {
    match v {
        VertexNumbers::XML { offsets, .. } if offsets.first() == Some(&0) => offsets.len() - 1,
        other => other.num_cells(),
    }
}

fn scalars(path: &Path, attributes: Vec<Attribute>) -> Result<Vec<Scalar>> {
    let mut out = Vec::new();
    for a in attributes {
        match a {
            Attribute::DataArray(d) => {
                if matches!(d.elem, ElementType::Scalars { num_comp: 1, .. } | ElementType::Generic(1)) {
                    if let Some(values) = to_f32(path, &format!("its array {:?}'s values", d.name), &d.data)? {
                        out.push(Scalar { name: d.name, values });
                    }
                }
            }
            Attribute::Field { data_array, .. } => {
                for f in data_array.into_iter().filter(|f| f.elem == 1) {
                    if let Some(values) = to_f32(path, &format!("its array {:?}'s values", f.name), &f.data)? {
                        out.push(Scalar { name: f.name, values });
                    }
                }
            }
        }
    }
    Ok(out)
}

pub fn parse_legacy(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    check_declared_counts(path, bytes)?;
    let vtk = vtkio::Vtk::parse_legacy_be(bytes).map_err(|e| {
        Error::format(
            path,
            match super::vtk_locate::locate(bytes) {
                Some(place) => format!("{place} (the VTK parser: {e})"),
                None => format!("the VTK parser rejected it ({e})"),
            },
        )
    })?;
    // The parser accepts a data section header with nothing after it.
    if let DataSet::PolyData { pieces, .. } = &vtk.data {
        if let Some(Piece::Inline(p)) = pieces.first() {
            let declared = |key: &[u8]| bytes.windows(key.len()).position(|w| w == key);
            let empty = |list: &[Attribute]| {
                list.is_empty()
                    || list.iter().any(|a| matches!(a, Attribute::Field { data_array, .. } if data_array.is_empty()))
            };
            for (key, list) in [(&b"\nCELL_DATA "[..], &p.data.cell), (&b"\nPOINT_DATA "[..], &p.data.point)] {
                if let Some(at) = declared(key).filter(|_| empty(list)) {
                    let name = String::from_utf8_lossy(&key[1..key.len() - 1]).into_owned();
                    let line = bytes[..=at].iter().filter(|&&c| c == b'\n').count() + 1;
                    return Err(Error::format(path, format!("line {line}: its {name} section is empty: truncated")));
                }
            }
        }
    }
    // A structural problem the parser skipped over (a section cut short)
    // explains a model that lacks something: say where it is.
    from_model(path, vtk, bytes.len()).map_err(|e| match (e, super::vtk_locate::locate(bytes)) {
        (Error::Format { problem, .. }, Some(place)) => Error::format(path, format!("{place}; so {problem}")),
        (Error::Format { problem, .. }, None) if problem == NO_LINES => {
            let lines = bytes.iter().filter(|&&c| c == b'\n').count() + 1;
            Error::format(path, format!("{problem}: it ends at line {lines} without one"))
        }
        (e, _) => e,
    })
}

pub fn parse_xml(path: &Path, bytes: &[u8]) -> Result<Fibers> {
    let normal = super::vtp::normalize(bytes).map_err(|e| Error::format(path, e))?;
    let input = normal.as_deref().unwrap_or(bytes);
    // vtkio's XML reader panics on some inconsistent files that the
    // normalisation does not catch; such a panic is reported as an error.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let parsed = std::panic::catch_unwind(|| vtkio::Vtk::parse_xml(input));
    std::panic::set_hook(hook);
    let vtk = match parsed {
        Ok(result) => result.map_err(|e| {
            let place = locate_xml(input).map_or(String::new(), |p| format!("{p}; "));
            Error::format(path, format!("{place}the VTK XML parser rejected it ({e})"))
        })?,
        Err(_) => return Err(Error::format(path, "the VTK XML parser failed on its inconsistent arrays")),
    };
    from_model(path, vtk, bytes.len())
}

/// Where the XML (before any appended data) stops being well formed.
fn locate_xml(bytes: &[u8]) -> Option<String> {
    use quick_xml::events::Event;
    let end = bytes.windows(13).position(|w| w == b"<AppendedData").unwrap_or(bytes.len());
    let mut reader = quick_xml::Reader::from_reader(&bytes[..end]);
    let (mut buf, mut open) = (Vec::new(), 0usize);
    loop {
        match reader.read_event_into(&mut buf) {
            Ok(Event::Eof) => {
                return (open > 0 && end == bytes.len())
                    .then(|| format!("byte {}: the XML ends with {open} elements still open", bytes.len()));
            }
            Ok(Event::Start(_)) => open += 1,
            Ok(Event::End(_)) => open = open.saturating_sub(1),
            Ok(_) => {}
            Err(e) => return Some(format!("byte {}: {e}", reader.error_position())),
        }
        buf.clear();
    }
}

const NO_LINES: &str = "it has no LINES";

/// Refuses LINES whose `ranges` refer to more points (each with its
/// `scalars` values) than `content` bytes may inflate to.
fn refuse_expansion(path: &Path, ranges: &[(usize, usize)], scalars: usize, content: usize) -> Result<()> {
    let referenced: u64 = ranges.iter().map(|&(start, end)| (end - start) as u64).sum();
    let expanded = referenced.saturating_mul(12 + 4 * scalars as u64);
    let limit = super::budget::inflated_limit(content as u64);
    if expanded <= limit {
        return Ok(());
    }
    let what = format!("its LINES' {referenced} point references");
    let problem = super::budget::expands_too_much(&what, expanded, limit, content as u64);
    Err(Error::TooLarge { path: path.to_path_buf(), problem })
}

/// The fibers of `vtk`, parsed from `content` bytes: their points, which
/// its LINES may reuse, may expand to what compressed data may inflate to
/// (`budget::inflated_limit`), so that a small file of reused indices is
/// no memory bomb.
fn from_model(path: &Path, vtk: vtkio::Vtk, content: usize) -> Result<Fibers> {
    let piece = match vtk.data {
        DataSet::PolyData { mut pieces, .. } if pieces.len() == 1 => match pieces.pop() {
            Some(Piece::Inline(p)) => *p,
            _ => return Err(Error::format(path, "its polydata refers to pieces in other files")),
        },
        DataSet::PolyData { .. } => return Err(Error::format(path, "its polydata has no single piece")),
        _ => return Err(Error::format(path, "it is not VTK POLYDATA")),
    };
    let coords =
        to_f32(path, "its POINTS", &piece.points)?.ok_or_else(|| Error::format(path, "its POINTS are not numbers"))?;
    if coords.len() % 3 != 0 {
        return Err(Error::format(path, "its POINTS do not come in triples"));
    }
    let file_points: Vec<Vec3> = coords.chunks_exact(3).map(Vec3::from_slice).collect();
    let Some(lines) = piece.lines else {
        return Err(Error::format(path, NO_LINES));
    };
    let (connectivity, ranges) =
        cells(lines).ok_or_else(|| Error::format(path, "its LINES cell sizes do not match its index list"))?;
    let point_scalars = scalars(path, piece.data.point)?;
    refuse_expansion(path, &ranges, point_scalars.len(), content)?;
    let cell_values_before_lines = piece.verts.as_ref().map_or(0, real_cells);
    let mut notes = vec!["VTK points are taken as world millimetres: no transform".to_string()];
    for (name, cells) in [("VERTICES", &piece.verts), ("POLYGONS", &piece.polys), ("TRIANGLE_STRIPS", &piece.strips)] {
        if let Some(n) = cells.as_ref().map(real_cells).filter(|&n| n > 0) {
            notes.push(format!("skipped {n} {name} cells: only LINES are fibers"));
        }
    }

    let cell_scalars = scalars(path, piece.data.cell)?;
    let mut fibers = Fibers { offsets: vec![0], notes, ..Default::default() };
    for s in &point_scalars {
        if s.values.len() != file_points.len() {
            return Err(Error::format(
                path,
                format!("POINT_DATA {:?} has {} values for {} points", s.name, s.values.len(), file_points.len()),
            ));
        }
    }
    let mut picked: Vec<Scalar> =
        point_scalars.iter().map(|s| Scalar { name: s.name.clone(), values: Vec::new() }).collect();
    for (cell, &(start, end)) in ranges.iter().enumerate() {
        for &index in &connectivity[start..end] {
            let Some(&p) = file_points.get(index as usize) else {
                return Err(Error::format(
                    path,
                    format!(
                        "cell {cell} of LINES refers to point {index} but there are only {} points",
                        file_points.len()
                    ),
                ));
            };
            fibers.points.push(p);
            for (dst, src) in picked.iter_mut().zip(&point_scalars) {
                dst.values.push(src.values[index as usize]);
            }
        }
        fibers.offsets.push(fibers.points.len());
    }
    fibers.point_scalars = picked;
    for s in cell_scalars {
        let range = cell_values_before_lines..cell_values_before_lines + ranges.len();
        let Some(values) = s.values.get(range) else {
            return Err(Error::format(
                path,
                format!("CELL_DATA {:?} has {} values for {} lines", s.name, s.values.len(), ranges.len()),
            ));
        };
        fibers.fiber_scalars.push(Scalar { name: s.name, values: values.to_vec() });
    }
    Ok(fibers)
}
