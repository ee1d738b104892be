//! Summaries of a cell's frame times, and the bootstrap intervals that say
//! how far a median can be trusted on a noisy machine.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

/// Median and the 5th and 95th percentiles.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Stats {
    pub median: f64,
    pub p5: f64,
    pub p95: f64,
}

/// The `q` quantile of sorted values, by linear interpolation.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let x = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (x.floor() as usize, x.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (x - lo as f64)
}

pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile(&v, 0.5)
}

impl Stats {
    /// Percentiles by linear interpolation between the sorted values.
    pub fn of(values: &[f64]) -> Stats {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Stats { median: quantile(&v, 0.5), p5: quantile(&v, 0.05), p95: quantile(&v, 0.95) }
    }

    pub fn fps(ms: &[f64]) -> Stats {
        Stats::of(&ms.iter().map(|t| 1e3 / t).collect::<Vec<_>>())
    }
}

/// Resamples for every interval: enough for a stable 95 % interval.
const RESAMPLES: usize = 2000;

/// The median of `values` drawn with replacement.
fn resampled_median(values: &[f64], rng: &mut StdRng, scratch: &mut Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend((0..values.len()).map(|_| values[rng.random_range(0..values.len())]));
    scratch.sort_by(f64::total_cmp);
    quantile(scratch, 0.5)
}

/// A 95 % bootstrap interval of the median of `values` (percentile method,
/// a fixed seed so that a report can be recomputed).
pub fn median_interval(values: &[f64]) -> (f64, f64) {
    let mut rng = StdRng::seed_from_u64(1);
    let mut scratch = Vec::with_capacity(values.len());
    let mut medians: Vec<f64> = (0..RESAMPLES).map(|_| resampled_median(values, &mut rng, &mut scratch)).collect();
    medians.sort_by(f64::total_cmp);
    (quantile(&medians, 0.025), quantile(&medians, 0.975))
}

/// A 95 % bootstrap interval of median(b) / median(a), each run resampled
/// on its own (the runs are independent).
pub fn ratio_interval(a: &[f64], b: &[f64]) -> (f64, f64) {
    let mut rng = StdRng::seed_from_u64(2);
    let mut scratch = Vec::with_capacity(a.len().max(b.len()));
    let mut ratios: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let ma = resampled_median(a, &mut rng, &mut scratch);
            resampled_median(b, &mut rng, &mut scratch) / ma
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    (quantile(&ratios, 0.025), quantile(&ratios, 0.975))
}

/// A 95 % interval of the ratio of B's runs to A's where each side holds
/// several runs (each its frames): a two-stage bootstrap, the runs
/// resampled with replacement and then each picked run's frames, the
/// ratio that of the medians of the picked runs' medians. So the interval
/// covers the drift between runs of one binary (which one run's frames
/// cannot show: a run's frames are steady while two runs differ by up to
/// 10 % on a shared machine) as well as the noise within them.
pub fn runs_ratio_interval(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64) {
    let mut rng = StdRng::seed_from_u64(3);
    let mut scratch = Vec::new();
    let mut side = |runs: &[Vec<f64>], rng: &mut StdRng| {
        let medians: Vec<f64> = (0..runs.len())
            .map(|_| resampled_median(&runs[rng.random_range(0..runs.len())], rng, &mut scratch))
            .collect();
        median(&medians)
    };
    let mut ratios: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            let ma = side(a, &mut rng);
            side(b, &mut rng) / ma
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    (quantile(&ratios, 0.025), quantile(&ratios, 0.975))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_and_intervals_hold_the_median() {
        let s = Stats::of(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!(s.median, 3.0);
        assert!((s.p5 - 1.2).abs() < 1e-12 && (s.p95 - 4.8).abs() < 1e-12);
        let values: Vec<f64> = (0..50).map(|i| 100.0 + (i % 10) as f64).collect();
        let (lo, hi) = median_interval(&values);
        assert!(lo <= median(&values) && median(&values) <= hi && hi - lo < 6.0, "{lo} {hi}");
        let slower: Vec<f64> = values.iter().map(|v| v * 1.5).collect();
        let (lo, hi) = ratio_interval(&values, &slower);
        assert!(lo > 1.4 && hi < 1.6, "{lo} {hi}");
    }
}
