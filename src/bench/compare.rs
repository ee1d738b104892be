//! `fiberpencil bench-compare A.json B.json`: per cell and per pass, how
//! much slower or faster run B is than run A, with a 95 % interval.
//!
//! The interval is a bootstrap of median(B) / median(A): each run's frames
//! resampled with replacement, 2,000 times. A rank test (Mann-Whitney)
//! would say whether the runs differ, not by how much; the bootstrap gives
//! the ratio itself with its uncertainty, assumes no distribution (frame
//! times are skewed, with outliers), and works on medians. A difference is
//! real only when the whole interval lies beyond 1 by the margin.

use serde_json::Value;

/// What comparing two runs found for one cell or one pass of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The cell, and the pass after a slash.
    pub what: String,
    pub a_ms: f64,
    pub b_ms: f64,
    /// median(B) / median(A).
    pub ratio: f64,
    /// Its 95 % interval, where both runs hold their frames' times.
    pub interval: Option<(f64, f64)>,
    pub verdict: Verdict,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// B is slower: the interval is above 1 + margin.
    Slower,
    /// B is faster: the interval is below 1 - margin.
    Faster,
    /// The interval reaches within the margin of 1: no difference shown.
    Same,
    /// A run holds medians only (an older report): no interval.
    Unknown,
}

pub struct Comparison {
    pub a_device: String,
    pub b_device: String,
    pub margin: f64,
    pub rows: Vec<Row>,
    /// Cells in one run only.
    pub unmatched: Vec<String>,
}

fn cell_name(c: &Value) -> String {
    format!(
        "{} {} SSAO {} {}, {} levels, {}x{}, {}x{}",
        c["mode"].as_str().unwrap_or("?"),
        c["post"].as_str().unwrap_or("?"),
        c["ssao"].as_str().unwrap_or("?"),
        c["gbuffer"].as_str().unwrap_or("?"),
        c["levels"],
        c["kernel"],
        c["kernel"],
        c["width"],
        c["height"]
    )
}

fn samples(v: &Value) -> Option<Vec<f64>> {
    let s: Vec<f64> = v.as_array()?.iter().filter_map(Value::as_f64).collect();
    (!s.is_empty()).then_some(s)
}

fn row(what: String, a: (f64, Option<Vec<f64>>), b: (f64, Option<Vec<f64>>), margin: f64) -> Row {
    let interval = match (&a.1, &b.1) {
        (Some(sa), Some(sb)) => Some(super::stats::ratio_interval(sa, sb)),
        _ => None,
    };
    let verdict = match interval {
        None => Verdict::Unknown,
        Some((lo, _)) if lo > 1.0 + margin => Verdict::Slower,
        Some((_, hi)) if hi < 1.0 - margin => Verdict::Faster,
        Some(_) => Verdict::Same,
    };
    Row { what, a_ms: a.0, b_ms: b.0, ratio: b.0 / a.0, interval, verdict }
}

/// A cell's median and frames: GPU time where the run has it.
fn cell_time(c: &Value) -> Option<(f64, Option<Vec<f64>>)> {
    let median = c["gpu_ms"]["median"].as_f64().or_else(|| c["wall_ms"]["median"].as_f64())?;
    Some((median, samples(&c["frame_ms"])))
}

/// Refuses medians no ratio can be taken of: 0, negative or not finite.
fn comparable(what: &str, a: f64, b: f64) -> Result<(), String> {
    for (which, ms) in [("A", a), ("B", b)] {
        if !(ms.is_finite() && ms > 0.0) {
            return Err(format!("{what} has a median of {ms} ms in report {which}: no ratio can be taken of it"));
        }
    }
    Ok(())
}

/// Compares run `b` with run `a` (two `bench --json` reports).
pub fn compare(a: &Value, b: &Value, margin: f64) -> Result<Comparison, String> {
    let cells = |r: &Value, which: &str| {
        r["cells"]
            .as_array()
            .cloned()
            .ok_or_else(|| format!("report {which} has no cells: is it a bench --json report?"))
    };
    let (ca, cb) = (cells(a, "A")?, cells(b, "B")?);
    let mut rows = Vec::new();
    let mut unmatched = Vec::new();
    for x in &ca {
        let name = cell_name(x);
        let Some(y) = cb.iter().find(|y| cell_name(y) == name) else {
            unmatched.push(format!("{name} (A only)"));
            continue;
        };
        let (Some(ta), Some(tb)) = (cell_time(x), cell_time(y)) else { continue };
        comparable(&name, ta.0, tb.0)?;
        rows.push(row(name.clone(), ta, tb, margin));
        for p in x["passes"].as_array().into_iter().flatten() {
            let pass = p["name"].as_str().unwrap_or("?");
            let Some(q) = y["passes"].as_array().into_iter().flatten().find(|q| q["name"] == p["name"]) else {
                continue;
            };
            let (Some(ma), Some(mb)) = (p["median_ms"].as_f64(), q["median_ms"].as_f64()) else { continue };
            comparable(&format!("{name} / {pass}"), ma, mb)?;
            rows.push(row(
                format!("{name} / {pass}"),
                (ma, samples(&p["samples_ms"])),
                (mb, samples(&q["samples_ms"])),
                margin,
            ));
        }
    }
    unmatched.extend(
        cb.iter().map(cell_name).filter(|n| !ca.iter().any(|x| &cell_name(x) == n)).map(|n| format!("{n} (B only)")),
    );
    let device = |r: &Value| {
        format!(
            "{} ({})",
            r["device"]["name"].as_str().unwrap_or("?"),
            r["device"]["driver_info"].as_str().unwrap_or("?")
        )
    };
    Ok(Comparison { a_device: device(a), b_device: device(b), margin, rows, unmatched })
}

impl Comparison {
    /// The rows where B is slower, really, by more than `percent`.
    pub fn regressions(&self, percent: f64) -> Vec<&Row> {
        self.rows.iter().filter(|r| r.verdict == Verdict::Slower && r.ratio > 1.0 + percent / 100.0).collect()
    }

    pub fn markdown(&self) -> String {
        let mut md = format!(
            "## B / A\n\nA: {}\nB: {}\n\nRatio of medians B/A with its 95 % bootstrap interval; a difference is real when the interval is beyond 1 ± {:.0} %.\n\n\
             | cell / pass | A ms | B ms | B/A | 95 % interval | |\n|---|---|---|---|---|---|\n",
            self.a_device,
            self.b_device,
            self.margin * 100.0
        );
        for r in &self.rows {
            let interval = r.interval.map_or("–".into(), |(lo, hi)| format!("{lo:.3}–{hi:.3}"));
            let verdict = match r.verdict {
                Verdict::Slower => "**slower**",
                Verdict::Faster => "**faster**",
                Verdict::Same => "same",
                Verdict::Unknown => "no frames: no interval",
            };
            md +=
                &format!("| {} | {:.2} | {:.2} | {:.3} | {interval} | {verdict} |\n", r.what, r.a_ms, r.b_ms, r.ratio);
        }
        if !self.unmatched.is_empty() {
            md += &format!("\nIn one run only: {}.\n", self.unmatched.join("; "));
        }
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// A report of one cell whose frames (and its one pass's) are `frames`.
    fn report(frames: &[f64]) -> Value {
        let median = super::super::stats::median(frames);
        json!({
            "device": { "name": "a device", "driver_info": "a driver" },
            "cells": [{
                "mode": "thesis", "post": "fragment", "ssao": "level", "gbuffer": "rgba32f",
                "levels": 1, "kernel": 7, "width": 500, "height": 500,
                "gpu_ms": { "median": median }, "frame_ms": frames,
                "passes": [{ "name": "level1/geometry", "median_ms": median, "samples_ms": frames }],
            }],
        })
    }

    /// `n` values about `centre`, spread evenly over ±`spread` of it, in a shuffled order.
    fn frames(centre: f64, spread: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| centre * (1.0 + spread * (((i * 7) % n) as f64 / (n - 1) as f64 * 2.0 - 1.0))).collect()
    }

    #[test]
    fn a_tight_slowdown_is_real_and_a_noisy_one_is_not() {
        let margin = 0.05;
        // 10 % slower, each run within ±1 %.
        let c = compare(&report(&frames(100.0, 0.01, 30)), &report(&frames(110.0, 0.01, 30)), margin).unwrap();
        assert_eq!(c.rows.len(), 2);
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Slower && (r.ratio - 1.1).abs() < 0.01), "{:?}", c.rows);
        assert_eq!(c.regressions(5.0).len(), 2);
        assert!(c.regressions(20.0).is_empty());
        // The same medians, each run spread over a factor of 2 (±33 %).
        let c =
            compare(&report(&frames(100.0, 1.0 / 3.0, 30)), &report(&frames(110.0, 1.0 / 3.0, 30)), margin).unwrap();
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Same), "{:?}", c.rows);
        assert!(c.regressions(5.0).is_empty());
        // Faster is told apart from slower; an old report without frames gets no interval.
        let c = compare(&report(&frames(110.0, 0.01, 30)), &report(&frames(100.0, 0.01, 30)), margin).unwrap();
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Faster));
        let mut old = report(&frames(100.0, 0.01, 30));
        old["cells"][0]["frame_ms"] = Value::Null;
        let c = compare(&old, &report(&frames(100.0, 0.01, 30)), margin).unwrap();
        assert_eq!(c.rows[0].verdict, Verdict::Unknown);
        assert!(c.markdown().contains("no frames: no interval"));
    }
}
