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

/// A cell's name: what it ran (reports from before round tubes drew sided
/// ones, those from before culling drew every tube).
fn cell_name(c: &Value) -> String {
    format!(
        "{} tubes, culling {}, {} {} SSAO {} {}, {} levels, {}x{}, {}x{}",
        c["tubes"].as_str().unwrap_or("sided"),
        c["culling"].as_str().unwrap_or("off"),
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

/// One side's times of a cell or pass: each run's median and frames (none
/// in an older report).
type Runs = Vec<(f64, Option<Vec<f64>>)>;

/// The median of the runs' medians.
fn centre(runs: &Runs) -> f64 {
    super::stats::median(&runs.iter().map(|r| r.0).collect::<Vec<_>>())
}

fn row(what: String, a: &Runs, b: &Runs, margin: f64) -> Row {
    let frames = |runs: &Runs| runs.iter().map(|r| r.1.clone()).collect::<Option<Vec<Vec<f64>>>>();
    let interval = match (frames(a), frames(b)) {
        (Some(sa), Some(sb)) if sa.len() == 1 && sb.len() == 1 => Some(super::stats::ratio_interval(&sa[0], &sb[0])),
        (Some(sa), Some(sb)) => Some(super::stats::runs_ratio_interval(&sa, &sb)),
        _ => None,
    };
    let verdict = match interval {
        None => Verdict::Unknown,
        Some((lo, _)) if lo > 1.0 + margin => Verdict::Slower,
        Some((_, hi)) if hi < 1.0 - margin => Verdict::Faster,
        Some(_) => Verdict::Same,
    };
    let (ma, mb) = (centre(a), centre(b));
    Row { what, a_ms: ma, b_ms: mb, ratio: mb / ma, interval, verdict }
}

/// A cell's median and frames: GPU time where the run has it.
fn cell_time(c: &Value) -> Option<(f64, Option<Vec<f64>>)> {
    let median = c["gpu_ms"]["median"].as_f64().or_else(|| c["wall_ms"]["median"].as_f64())?;
    Some((median, samples(&c["frame_ms"])))
}

/// A pass's median and frames in cell `c`.
fn pass_time(c: &Value, pass: &Value) -> Option<(f64, Option<Vec<f64>>)> {
    let p = c["passes"].as_array()?.iter().find(|q| q["name"] == *pass)?;
    Some((p["median_ms"].as_f64()?, samples(&p["samples_ms"])))
}

/// Refuses medians no ratio can be taken of: 0, negative or not finite.
fn comparable(what: &str, a: &Runs, b: &Runs) -> Result<(), String> {
    for (which, runs) in [("A", a), ("B", b)] {
        if let Some(ms) = runs.iter().map(|r| r.0).find(|ms| !(ms.is_finite() && *ms > 0.0)) {
            return Err(format!("{what} has a median of {ms} ms in report {which}: no ratio can be taken of it"));
        }
    }
    Ok(())
}

/// Compares the runs `b` with the runs `a` (`bench --json` reports, one
/// run each): with one report a side, the interval resamples each run's
/// frames; with several, the runs too (`stats::runs_ratio_interval`), so
/// that the drift between runs of one binary is not taken for a change. A
/// cell is compared where every report holds it.
pub fn compare(a: &[Value], b: &[Value], margin: f64) -> Result<Comparison, String> {
    let cells = |r: &Value, which: &str| {
        r["cells"]
            .as_array()
            .cloned()
            .ok_or_else(|| format!("report {which} has no cells: is it a bench --json report?"))
    };
    let ca: Vec<Vec<Value>> = a.iter().map(|r| cells(r, "A")).collect::<Result<_, _>>()?;
    let cb: Vec<Vec<Value>> = b.iter().map(|r| cells(r, "B")).collect::<Result<_, _>>()?;
    let (Some(first_a), Some(first_b)) = (ca.first(), cb.first()) else {
        return Err("bench-compare needs a report on each side".into());
    };
    // The cell named `name` in each report of a side, where all hold it.
    let find = |side: &[Vec<Value>], name: &str| -> Option<Vec<Value>> {
        side.iter().map(|cells| cells.iter().find(|c| cell_name(c) == name).cloned()).collect()
    };
    let mut rows = Vec::new();
    let mut unmatched = Vec::new();
    for x in first_a {
        let name = cell_name(x);
        let (Some(xs), Some(ys)) = (find(&ca, &name), find(&cb, &name)) else {
            unmatched.push(format!("{name} (not in every report)"));
            continue;
        };
        let times = |cells: &[Value]| cells.iter().map(cell_time).collect::<Option<Runs>>();
        let (Some(ta), Some(tb)) = (times(&xs), times(&ys)) else { continue };
        comparable(&name, &ta, &tb)?;
        rows.push(row(name.clone(), &ta, &tb, margin));
        for p in x["passes"].as_array().into_iter().flatten() {
            let pass = p["name"].as_str().unwrap_or("?");
            let times = |cells: &[Value]| cells.iter().map(|c| pass_time(c, &p["name"])).collect::<Option<Runs>>();
            let (Some(pa), Some(pb)) = (times(&xs), times(&ys)) else { continue };
            let what = format!("{name} / {pass}");
            comparable(&what, &pa, &pb)?;
            rows.push(row(what, &pa, &pb, margin));
        }
    }
    unmatched.extend(
        first_b
            .iter()
            .map(cell_name)
            .filter(|n| !first_a.iter().any(|x| &cell_name(x) == n))
            .map(|n| format!("{n} (B only)")),
    );
    let device = |r: &[Value]| {
        let names: Vec<String> = r
            .iter()
            .map(|r| {
                format!(
                    "{} ({})",
                    r["device"]["name"].as_str().unwrap_or("?"),
                    r["device"]["driver_info"].as_str().unwrap_or("?")
                )
            })
            .collect();
        let mut distinct = names.clone();
        distinct.dedup();
        match r.len() {
            1 => names[0].clone(),
            n if distinct.len() == 1 => format!("{}, {n} runs", names[0]),
            n => format!("{n} runs on {}", distinct.join(" and ")),
        }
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
        let c = compare(&[report(&frames(100.0, 0.01, 30))], &[report(&frames(110.0, 0.01, 30))], margin).unwrap();
        assert_eq!(c.rows.len(), 2);
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Slower && (r.ratio - 1.1).abs() < 0.01), "{:?}", c.rows);
        assert_eq!(c.regressions(5.0).len(), 2);
        assert!(c.regressions(20.0).is_empty());
        // The same medians, each run spread over a factor of 2 (±33 %).
        let c = compare(&[report(&frames(100.0, 1.0 / 3.0, 30))], &[report(&frames(110.0, 1.0 / 3.0, 30))], margin)
            .unwrap();
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Same), "{:?}", c.rows);
        assert!(c.regressions(5.0).is_empty());
        // Faster is told apart from slower; an old report without frames gets no interval.
        let c = compare(&[report(&frames(110.0, 0.01, 30))], &[report(&frames(100.0, 0.01, 30))], margin).unwrap();
        assert!(c.rows.iter().all(|r| r.verdict == Verdict::Faster));
        let mut old = report(&frames(100.0, 0.01, 30));
        old["cells"][0]["frame_ms"] = Value::Null;
        let c = compare(&[old], &[report(&frames(100.0, 0.01, 30))], margin).unwrap();
        assert_eq!(c.rows[0].verdict, Verdict::Unknown);
        assert!(c.markdown().contains("no frames: no interval"));
    }

    /// Two runs of one binary that differ by 10 % while each run's frames
    /// are steady: the frames alone call B slower, the runs a side call it
    /// the same; a copy 1.5 times slower is slower either way.
    #[test]
    fn runs_a_side_tell_drift_from_a_change() {
        let margin = 0.10;
        let (a1, a2) = (report(&frames(100.0, 0.01, 20)), report(&frames(110.0, 0.01, 20)));
        let (b1, b2) = (report(&frames(108.0, 0.01, 20)), report(&frames(99.0, 0.01, 20)));
        let one = compare(std::slice::from_ref(&a1), &[report(&frames(111.0, 0.01, 20))], 0.05).unwrap();
        assert!(one.rows.iter().all(|r| r.verdict == Verdict::Slower), "one run a side: {:?}", one.rows);
        let same = compare(&[a1.clone(), a2.clone()], &[b1, b2], margin).unwrap();
        assert!(same.rows.iter().all(|r| r.verdict == Verdict::Same), "{:?}", same.rows);
        assert!(same.regressions(10.0).is_empty());
        let slow = |r: &Value| {
            report(&samples(&r["cells"][0]["frame_ms"]).unwrap().iter().map(|t| t * 1.5).collect::<Vec<_>>())
        };
        let slower = compare(&[a1.clone(), a2.clone()], &[slow(&a1), slow(&a2)], margin).unwrap();
        assert!(
            slower.rows.iter().all(|r| r.verdict == Verdict::Slower && (r.ratio - 1.5).abs() < 0.01),
            "{:?}",
            slower.rows
        );
        assert_eq!(slower.regressions(10.0).len(), 2);
        assert!(slower.a_device.ends_with("2 runs"), "{}", slower.a_device);
    }
}
