//! One memory budget for loading. Every allocation a file's declared sizes
//! would drive is checked against the file's real size and a global cap
//! before it is made, and every decompressor stops at the size the file
//! declares and at the budget:
//!
//! - a file (or a TRX folder's entries together) may hold at most `cap`
//!   bytes (16 GiB, or what the machine has available if less, unless
//!   `--max-memory` says otherwise);
//! - compressed data (a .trk.gz, a TRX zip, VTK XML zlib arrays) may
//!   inflate to at most `RATIO` times its compressed size (at least
//!   `FLOOR`), and never past the cap. Tractograms compress 1.0 to 1.2
//!   times (float coordinates; the embedded scene 1.18), so this refuses
//!   only decompression bombs, and keeps the peak memory of loading any
//!   file of under 100 MB under 1 GB.

use std::io::Read;
use std::sync::atomic::{AtomicU64, Ordering};

/// The cap when none is set: 16 GiB.
pub const DEFAULT_CAP: u64 = 16 << 30;
/// How much compressed data may inflate, at most.
pub const RATIO: u64 = 4;
/// What compressed data may always inflate to, within the cap.
pub const FLOOR: u64 = 64 << 20;

/// The cap `--max-memory` set; 0: none, the machine's (`machine_cap`).
static CAP: AtomicU64 = AtomicU64::new(0);

/// Sets the most bytes one file may hold (`--max-memory`).
pub fn set_cap(bytes: u64) {
    CAP.store(bytes.max(1), Ordering::Relaxed);
}

pub fn cap() -> u64 {
    match CAP.load(Ordering::Relaxed) {
        0 => machine_cap(),
        set => set,
    }
}

/// 16 GiB, or less where the machine has less to give this process: the
/// memory available now (`MemAvailable`), a cgroup's limit
/// (`memory.max`) and the address-space limit (`ulimit -v`), read once.
pub fn machine_cap() -> u64 {
    static MACHINE: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *MACHINE.get_or_init(|| {
        let read = |path: &str| std::fs::read_to_string(path).ok();
        let available = read("/proc/meminfo").and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?.to_string();
            line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
        });
        let cgroup = read("/sys/fs/cgroup/memory.max").and_then(|v| v.trim().parse::<u64>().ok());
        let address_space = read("/proc/self/limits").and_then(|l| {
            let line = l.lines().find(|l| l.starts_with("Max address space"))?.to_string();
            line.split_whitespace().nth(3)?.parse::<u64>().ok()
        });
        [available, cgroup, address_space].into_iter().flatten().fold(DEFAULT_CAP, u64::min).max(1)
    })
}

/// `bytes` in the largest binary unit that keeps it at 1 or more.
fn gib(bytes: u64) -> String {
    let b = bytes as f64;
    match bytes {
        0..1024 => format!("{bytes} bytes"),
        1024..1_048_576 => format!("{:.1} KiB", b / 1024.0),
        1_048_576..1_073_741_824 => format!("{:.1} MiB", b / 1_048_576.0),
        _ => format!("{:.2} GiB", b / 1_073_741_824.0),
    }
}

/// Fails where `bytes` of `what` would pass the cap.
pub fn check(what: &str, bytes: u64) -> Result<(), String> {
    if bytes > cap() {
        return Err(format!(
            "{what} would take {}, more than the memory budget of {} (--max-memory GIB raises it)",
            gib(bytes),
            gib(cap())
        ));
    }
    Ok(())
}

/// The most bytes `compressed` bytes may inflate to.
pub fn inflated_limit(compressed: u64) -> u64 {
    cap().min(FLOOR.max(compressed.saturating_mul(RATIO)))
}

/// Why data stopped inflating: past `limit` bytes (`compressed` bytes in).
pub fn inflated_too_much(what: &str, limit: u64, compressed: u64) -> String {
    if limit == cap() {
        format!("{what} inflates past the memory budget of {} (--max-memory GIB raises it)", gib(cap()))
    } else {
        format!(
            "{what} would inflate past {} from {compressed} bytes, more than {RATIO} times: a decompression bomb or corrupt",
            gib(limit)
        )
    }
}

/// Why `what`, expanding to `bytes` from `content` bytes, is refused: past
/// `limit` (`inflated_limit` of the content).
pub fn expands_too_much(what: &str, bytes: u64, limit: u64, content: u64) -> String {
    format!(
        "{what} would take {}, past the {} a file of {} may expand to: points reused that often are a memory bomb or corrupt",
        gib(bytes),
        gib(limit),
        gib(content)
    )
}

/// Reads `reader` to its end, failing past `limit` bytes.
pub fn read_to_end_within(reader: impl Read, limit: u64) -> std::io::Result<Result<Vec<u8>, ()>> {
    let mut out = Vec::new();
    reader.take(limit.saturating_add(1)).read_to_end(&mut out)?;
    Ok(if out.len() as u64 > limit { Err(()) } else { Ok(out) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compressed_data_inflates_within_the_ratio_and_the_cap() {
        assert_eq!(inflated_limit(1 << 20), FLOOR);
        assert_eq!(inflated_limit(100 << 20), 400 << 20);
        assert_eq!(inflated_limit(u64::MAX), cap());
        let zeros = vec![0u8; 1000];
        assert_eq!(read_to_end_within(&zeros[..], 1000).unwrap().map(|v| v.len()), Ok(1000));
        assert!(read_to_end_within(&zeros[..], 999).unwrap().is_err());
        assert!(check("a file", DEFAULT_CAP + 1).unwrap_err().contains("--max-memory"));
    }
}
