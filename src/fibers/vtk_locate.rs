//! Finds where a legacy VTK file stops following its format, for the
//! error message when vtkio rejects it (vtkio says what, not where). It
//! walks the sections by their declared counts without allocating.

/// Bytes per value of a legacy type name.
fn type_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "bit" | "char" | "unsigned_char" => 1,
        "short" | "unsigned_short" => 2,
        "int" | "unsigned_int" | "float" => 4,
        "long" | "unsigned_long" | "double" | "vtktypeint64" | "vtktypeuint64" => 8,
        _ => return None,
    })
}

struct Walk<'a> {
    b: &'a [u8],
    at: usize,
    binary: bool,
}

impl<'a> Walk<'a> {
    fn line(&self, at: usize) -> usize {
        self.b[..at.min(self.b.len())].iter().filter(|&&c| c == b'\n').count() + 1
    }

    fn word(&mut self) -> Option<&'a str> {
        while self.at < self.b.len() && self.b[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        let start = self.at;
        while self.at < self.b.len() && !self.b[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        (self.at > start).then(|| std::str::from_utf8(&self.b[start..self.at]).unwrap_or("\u{fffd}"))
    }

    fn peek(&mut self) -> Option<&'a str> {
        let at = self.at;
        let w = self.word();
        self.at = at;
        w
    }

    fn count(&mut self, section: &str) -> Result<usize, String> {
        let at = self.at;
        let w = self.word().ok_or_else(|| format!("line {}: the file ends inside {section}", self.line(at)))?;
        w.parse().map_err(|_| format!("line {}: {w:?} is not a count (in {section})", self.line(self.at)))
    }

    fn type_name(&mut self, section: &str) -> Result<usize, String> {
        let w = self.word().ok_or_else(|| format!("line {}: the file ends inside {section}", self.line(self.at)))?;
        type_size(w).ok_or_else(|| format!("line {}: {w:?} is not a VTK data type (in {section})", self.line(self.at)))
    }

    /// Steps over `n` values of `size` bytes (binary) or `n` numbers (ASCII).
    fn values(&mut self, n: usize, size: usize, section: &str) -> Result<(), String> {
        if self.binary {
            // The data start after the end of the section's line.
            let start = self.b[self.at..].iter().position(|&c| c == b'\n').map_or(self.b.len(), |i| self.at + i + 1);
            let end = n.checked_mul(size).and_then(|bytes| start.checked_add(bytes)).unwrap_or(usize::MAX);
            if end > self.b.len() {
                return Err(format!(
                    "byte {} (line {}): the file ends inside {section}, which needs {} bytes from there",
                    self.b.len(),
                    self.line(start),
                    n.saturating_mul(size)
                ));
            }
            self.at = end;
            return Ok(());
        }
        for k in 0..n {
            let at = self.at;
            let Some(w) = self.word() else {
                return Err(format!("line {}: the file ends inside {section}, after {k} of {n} values", self.line(at)));
            };
            if w.parse::<f64>().is_err() {
                return Err(format!("line {}: {w:?} is not a number (value {k} of {section})", self.line(self.at)));
            }
        }
        Ok(())
    }
}

/// Where the file first departs from the legacy format, or None if the
/// walk finds nothing wrong.
pub fn locate(bytes: &[u8]) -> Option<String> {
    let first = bytes.iter().position(|&c| c == b'\n');
    let version_ok = first.is_some_and(|end| {
        let line = String::from_utf8_lossy(&bytes[..end]);
        line.strip_prefix("# vtk DataFile Version ").is_some_and(|v| v.trim().parse::<f32>().is_ok())
    });
    if !version_ok {
        return Some("line 1: it is not \"# vtk DataFile Version X.Y\"".into());
    }
    let Some(header_end) = bytes.iter().enumerate().filter(|(_, &c)| c == b'\n').nth(1).map(|(i, _)| i + 1) else {
        return Some("line 2: the file ends in its title line".into());
    };
    let mut w = Walk { b: bytes, at: header_end, binary: false };
    match w.word() {
        Some("ASCII") => {}
        Some("BINARY") => w.binary = true,
        other => return Some(format!("line 3: {:?} is neither ASCII nor BINARY", other.unwrap_or(""))),
    }
    let (a, b) = (w.word(), w.word());
    if (a, b) != (Some("DATASET"), Some("POLYDATA")) {
        return Some(format!("line {}: expected DATASET POLYDATA", w.line(w.at)));
    }
    let mut items = 0usize; // values per attribute: points or cells
    let step = |w: &mut Walk, key: &str, items: &mut usize| -> Result<(), String> {
        match key {
            "POINTS" => {
                let n = w.count(key)?;
                let size = w.type_name(key)?;
                w.values(n.saturating_mul(3), size, key)
            }
            "LINES" | "VERTICES" | "POLYGONS" | "TRIANGLE_STRIPS" => {
                let (n, size) = (w.count(key)?, w.count(key)?);
                if w.peek() == Some("OFFSETS") {
                    w.word();
                    let bytes = w.type_name("OFFSETS")?;
                    w.values(n, bytes, &format!("{key} OFFSETS"))?;
                    if w.word() != Some("CONNECTIVITY") {
                        return Err(format!("line {}: expected CONNECTIVITY in {key}", w.line(w.at)));
                    }
                    let bytes = w.type_name("CONNECTIVITY")?;
                    w.values(size, bytes, &format!("{key} CONNECTIVITY"))
                } else {
                    w.values(size, 4, key)
                }
            }
            "POINT_DATA" | "CELL_DATA" => {
                *items = w.count(key)?;
                Ok(())
            }
            "SCALARS" => {
                w.word();
                let size = w.type_name(key)?;
                let comps = match w.peek().and_then(|p| p.parse::<usize>().ok()) {
                    Some(c) => {
                        w.word();
                        c
                    }
                    None => 1,
                };
                if w.peek() == Some("LOOKUP_TABLE") {
                    w.word();
                    w.word();
                }
                w.values(items.saturating_mul(comps), size, key)
            }
            "VECTORS" | "NORMALS" | "TENSORS" => {
                w.word();
                let size = w.type_name(key)?;
                w.values(items.saturating_mul(if key == "TENSORS" { 9 } else { 3 }), size, key)
            }
            "FIELD" => {
                w.word();
                for _ in 0..w.count(key)? {
                    let name = w.word().unwrap_or("").to_string();
                    let (comps, tuples) = (w.count(&name)?, w.count(&name)?);
                    let size = w.type_name(&name)?;
                    w.values(comps.saturating_mul(tuples), size, &format!("FIELD array {name:?}"))?;
                }
                Ok(())
            }
            "METADATA" => {
                // Free-form until a blank line.
                let rest = &w.b[w.at..];
                w.at += rest.windows(2).position(|p| p == b"\n\n").map_or(rest.len(), |i| i + 2);
                Ok(())
            }
            other => Err(format!("line {}: {other:?} is not a legacy VTK section", w.line(w.at))),
        }
    };
    while let Some(key) = w.word() {
        if let Err(e) = step(&mut w, key, &mut items) {
            return Some(e);
        }
    }
    None
}
