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
            match w.parse::<f64>() {
                Err(_) => {
                    return Err(format!("line {}: {w:?} is not a number (value {k} of {section})", self.line(self.at)))
                }
                // nan and inf parse as f64, but the VTK parser refuses them.
                Ok(v) if !v.is_finite() => {
                    return Err(format!(
                        "line {}: {w:?} is not a finite number (value {k} of {section})",
                        self.line(self.at)
                    ))
                }
                Ok(_) => {}
            }
        }
        Ok(())
    }
}

impl Walk<'_> {
    /// Walks the section `key` begins; `items` is the values per attribute
    /// of the last POINT_DATA or CELL_DATA.
    fn section(&mut self, key: &str, items: &mut usize) -> Result<(), String> {
        match key {
            "POINTS" => {
                let n = self.count(key)?;
                let size = self.type_name(key)?;
                self.values(n.saturating_mul(3), size, key)
            }
            "LINES" | "VERTICES" | "POLYGONS" | "TRIANGLE_STRIPS" => {
                let (n, size) = (self.count(key)?, self.count(key)?);
                if self.peek() == Some("OFFSETS") {
                    self.word();
                    let bytes = self.type_name("OFFSETS")?;
                    self.values(n, bytes, &format!("{key} OFFSETS"))?;
                    if self.word() != Some("CONNECTIVITY") {
                        return Err(format!("line {}: expected CONNECTIVITY in {key}", self.line(self.at)));
                    }
                    let bytes = self.type_name("CONNECTIVITY")?;
                    self.values(size, bytes, &format!("{key} CONNECTIVITY"))
                } else {
                    self.values(size, 4, key)
                }
            }
            "POINT_DATA" | "CELL_DATA" => {
                *items = self.count(key)?;
                Ok(())
            }
            "SCALARS" => {
                self.word();
                let size = self.type_name(key)?;
                let comps = match self.peek().and_then(|p| p.parse::<usize>().ok()) {
                    Some(c) => {
                        self.word();
                        c
                    }
                    None => 1,
                };
                if self.peek() == Some("LOOKUP_TABLE") {
                    self.word();
                    self.word();
                }
                self.values(items.saturating_mul(comps), size, key)
            }
            "VECTORS" | "NORMALS" | "TENSORS" => {
                self.word();
                let size = self.type_name(key)?;
                self.values(items.saturating_mul(if key == "TENSORS" { 9 } else { 3 }), size, key)
            }
            "FIELD" => {
                self.word();
                for _ in 0..self.count(key)? {
                    let name = self.word().unwrap_or("").to_string();
                    let (comps, tuples) = (self.count(&name)?, self.count(&name)?);
                    let size = self.type_name(&name)?;
                    self.values(comps.saturating_mul(tuples), size, &format!("FIELD array {name:?}"))?;
                }
                Ok(())
            }
            "METADATA" => {
                // Free-form until a blank line.
                let rest = &self.b[self.at..];
                self.at += rest.windows(2).position(|p| p == b"\n\n").map_or(rest.len(), |i| i + 2);
                Ok(())
            }
            other => Err(format!("line {}: {other:?} is not a legacy VTK section", self.line(self.at))),
        }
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
    while let Some(key) = w.word() {
        if let Err(e) = w.section(key, &mut items) {
            return Some(e);
        }
    }
    None
}
