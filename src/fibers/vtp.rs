//! Rewrites VTK XML files into the one layout vtkio 0.7 reads reliably:
//! uncompressed base64. VTK writes appended data raw by default and often
//! zlib-compresses; vtkio rejects raw appended data and fails on VTK's
//! compressed arrays (empty arrays underflow its block count). Layouts:
//! each array is [N][bytes] uncompressed, or [nb][nu][np][nc_1..nc_nb][zlib
//! blocks] compressed, with N, nb... of the file's header_type; in base64
//! form the uncompressed array is encoded in one piece and the compressed
//! one as header and data separately.

use std::io::Read;

use base64::engine::general_purpose::STANDARD;
use base64::Engine;

/// An attribute's value inside one tag.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(&tag[at..at + tag[at..].find('"')?])
}

struct Layout {
    word: usize,
    big_endian: bool,
    compressed: bool,
}

impl Layout {
    fn read(&self, b: &[u8], i: usize) -> Result<usize, String> {
        let w = b.get(i * self.word..(i + 1) * self.word).ok_or("an array header is truncated")?;
        let mut v = [0u8; 8];
        if self.big_endian {
            v[8 - self.word..].copy_from_slice(w);
            Ok(u64::from_be_bytes(v) as usize)
        } else {
            v[..self.word].copy_from_slice(w);
            Ok(u64::from_le_bytes(v) as usize)
        }
    }

    fn word_bytes(&self, n: usize) -> Vec<u8> {
        let v = (n as u64).to_le_bytes();
        if self.big_endian {
            (n as u64).to_be_bytes()[8 - self.word..].to_vec()
        } else {
            v[..self.word].to_vec()
        }
    }

    /// An uncompressed array as base64 of [N][bytes].
    fn encode(&self, data: &[u8]) -> String {
        let mut block = self.word_bytes(data.len());
        block.extend_from_slice(data);
        STANDARD.encode(block)
    }

    /// Inflates the zlib blocks described by `header` from `data`.
    fn inflate(&self, header: &[u8], data: &[u8], limit: usize) -> Result<Vec<u8>, String> {
        let (nb, nu, np) = (self.read(header, 0)?, self.read(header, 1)?, self.read(header, 2)?);
        let total = if nb == 0 {
            Some(0)
        } else {
            nu.checked_mul(nb - 1).and_then(|t| t.checked_add(if np == 0 { nu } else { np }))
        }
        .ok_or("an array's block sizes overflow")?;
        if total > limit {
            return Err(format!(
                "an array declares {total} bytes, past the {limit} the file's arrays may inflate to (a decompression bomb or corrupt)"
            ));
        }
        let mut out = Vec::with_capacity(total);
        let mut at = 0usize;
        for i in 0..nb {
            let size = self.read(header, 3 + i)?;
            let block = data.get(at..at.saturating_add(size)).ok_or("a compressed block is truncated")?;
            // Never past the declared total, whatever the block holds.
            let room = (total - out.len()) as u64 + 1;
            flate2::read::ZlibDecoder::new(block)
                .take(room)
                .read_to_end(&mut out)
                .map_err(|e| format!("a zlib block is broken ({e})"))?;
            if out.len() > total {
                return Err("a compressed array inflates past the size it declares".into());
            }
            at += size;
        }
        if out.len() != total {
            return Err("a compressed array inflates to the wrong size".into());
        }
        Ok(out)
    }
}

fn b64_len(bytes: usize) -> usize {
    bytes.div_ceil(3) * 4
}

fn decode(text: &[u8]) -> Result<Vec<u8>, String> {
    STANDARD.decode(text).map_err(|e| format!("an array's base64 is broken ({e})"))
}

/// A base64 array (inline, or appended at its offset): its uncompressed
/// bytes, checked against the sizes it declares.
fn decode_base64_array(l: &Layout, text: &[u8], limit: usize) -> Result<Vec<u8>, String> {
    let text: Vec<u8> = text.iter().copied().filter(|c| !c.is_ascii_whitespace()).collect();
    if !l.compressed {
        let first = decode(text.get(..b64_len(l.word)).ok_or("an array header is truncated")?)?;
        let n = l.read(&first, 0)?;
        let chars = b64_len(n.checked_add(l.word).filter(|&t| t <= limit).ok_or("an array declares too many bytes")?);
        let block = decode(text.get(..chars).ok_or("an array is truncated")?)?;
        return Ok(block.get(l.word..l.word + n).ok_or("an array is truncated")?.to_vec());
    }
    let first = decode(text.get(..b64_len(l.word * 3)).ok_or("an array header is truncated")?)?;
    let nb = l.read(&first, 0)?;
    let header_chars = b64_len(l.word.checked_mul(3 + nb).ok_or("an array header overflows")?);
    let header = decode(text.get(..header_chars).ok_or("an array header is truncated")?)?;
    let compressed: usize = (0..nb).map(|i| l.read(&header, 3 + i)).sum::<Result<usize, String>>()?;
    let data = decode(text.get(header_chars..header_chars + b64_len(compressed)).ok_or("an array is truncated")?)?;
    l.inflate(&header, &data, limit)
}

/// The file in uncompressed base64 form with every binary array checked,
/// or None when it has no binary or appended arrays.
///
/// One of the two functions over 80 lines: one walk over the XML that
/// rewrites each array in turn, carrying the appended data's moved offsets
/// and the inflation budget left; its steps share that state.
pub fn normalize(bytes: &[u8]) -> Result<Option<Vec<u8>>, String> {
    let appended_at = bytes.windows(13).position(|w| w == b"<AppendedData");
    // The XML part: everything before the appended data (raw bytes may follow).
    let xml_end = appended_at.unwrap_or(bytes.len());
    let xml = std::str::from_utf8(&bytes[..xml_end]).map_err(|_| "its XML is not UTF-8")?;
    let root = xml
        .find("<VTKFile")
        .map(|i| &xml[i..i + xml[i..].find('>').unwrap_or(0)])
        .ok_or("it has no VTKFile element")?;
    let compressor = attribute(root, "compressor");
    let layout = Layout {
        word: if attribute(root, "header_type") == Some("UInt64") { 8 } else { 4 },
        big_endian: attribute(root, "byte_order") == Some("BigEndian"),
        compressed: compressor.is_some(),
    };
    if let Some(c) = compressor.filter(|&c| c != "vtkZLibDataCompressor") {
        return Err(format!("its compressor {c} is not supported (only zlib)"));
    }
    let (appended, raw) = match appended_at {
        Some(at) => {
            let tag_end = at
                + bytes[at..]
                    .iter()
                    .position(|&b| b == b'>')
                    .ok_or_else(|| format!("its AppendedData at byte {at} has no closing '>'"))?;
            let tag = std::str::from_utf8(&bytes[at..tag_end])
                .map_err(|_| format!("its AppendedData tag at byte {at} is not text"))?;
            let start = tag_end
                + 1
                + bytes[tag_end + 1..]
                    .iter()
                    .position(|&b| b == b'_')
                    .ok_or_else(|| format!("its AppendedData at byte {at} has no '_'"))?
                + 1;
            let end = bytes
                .windows(15)
                .rposition(|w| w == b"</AppendedData>")
                .filter(|&e| e >= start)
                .ok_or_else(|| format!("its AppendedData at byte {at} is not closed: truncated"))?;
            (&bytes[start..end], attribute(tag, "encoding") != Some("base64"))
        }
        None => (&b""[..], false),
    };
    if appended_at.is_none() && !xml.contains("format=\"binary\"") {
        return Ok(None);
    }
    // All the arrays together stay within what the file may inflate to.
    let mut left = super::budget::inflated_limit(bytes.len() as u64).min(usize::MAX as u64) as usize;
    let mut out = String::with_capacity(xml.len());
    let mut new_appended = String::new();
    let mut moved: Vec<(usize, usize)> = Vec::new(); // old offset -> new offset
    let mut rest = xml;
    while let Some(i) = rest.find("<DataArray") {
        let pos = xml.len() - rest.len() + i;
        let here = |e: String| format!("the DataArray at byte {pos}: {e}");
        let tag_end = i + rest[i..].find('>').ok_or_else(|| here("its tag is not closed".into()))?;
        let tag = &rest[i..tag_end];
        out.push_str(&rest[..i]);
        match attribute(tag, "format") {
            Some("binary") => {
                let close =
                    tag_end + rest[tag_end..].find("</DataArray>").ok_or_else(|| here("it is not closed".into()))?;
                let data = decode_base64_array(&layout, &rest.as_bytes()[tag_end + 1..close], left).map_err(here)?;
                left -= data.len();
                out.push_str(tag);
                out.push('>');
                out.push_str(&layout.encode(&data));
                rest = &rest[close..];
                continue;
            }
            Some("appended") => {
                let offset: usize = attribute(tag, "offset")
                    .and_then(|o| o.parse().ok())
                    .ok_or("an appended DataArray has no offset")?;
                let new = match moved.iter().find(|m| m.0 == offset) {
                    Some(&(_, new)) => new,
                    None => {
                        let block = appended.get(offset..).ok_or_else(|| here("its offset is past the data".into()))?;
                        let data = (|| -> Result<Vec<u8>, String> {
                            Ok(match (raw, layout.compressed) {
                                (true, false) => {
                                    let n = layout.read(block, 0)?;
                                    block
                                        .get(layout.word..layout.word + n)
                                        .ok_or("an appended array is truncated")?
                                        .to_vec()
                                }
                                (true, true) => {
                                    let nb = layout.read(block, 0)?;
                                    let header =
                                        block.get(..layout.word * (3 + nb)).ok_or("an array header is truncated")?;
                                    layout.inflate(header, &block[header.len()..], left)?
                                }
                                (false, _) => decode_base64_array(&layout, block, left)?,
                            })
                        })()
                        .map_err(here)?;
                        left =
                            left.checked_sub(data.len()).ok_or_else(|| here("it passes the loading budget".into()))?;
                        let new = new_appended.len();
                        new_appended.push_str(&layout.encode(&data));
                        moved.push((offset, new));
                        new
                    }
                };
                out.push_str(&tag.replace(&format!("offset=\"{offset}\""), &format!("offset=\"{new}\"")));
            }
            _ => out.push_str(tag),
        }
        rest = &rest[tag_end..];
    }
    out.push_str(rest);
    if let Some(c) = compressor {
        out = out.replacen(&format!(" compressor=\"{c}\""), "", 1);
    }
    if appended_at.is_some() {
        out.push_str("<AppendedData encoding=\"base64\">\n_");
        out.push_str(&new_appended);
        out.push_str("\n</AppendedData>\n</VTKFile>\n");
    }
    Ok(Some(out.into_bytes()))
}
