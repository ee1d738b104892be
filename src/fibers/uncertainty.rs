//! One uncertainty value per fiber: from a scalar in the file, or computed
//! as DTITool does, as the distance of each fiber to the mean fiber of its
//! bundle, with bundles found by QuickBundles-style clustering.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use super::{Fibers, Scalar};
use crate::error::{Error, Result};

/// Points each fiber is resampled to before fibers are compared.
pub const RESAMPLE_POINTS: usize = 12;
/// Bundle radius for the clustering, in millimetres of MDF distance.
pub const BUNDLE_THRESHOLD_MM: f32 = 10.0;

#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A per-fiber scalar (VTK CELL_DATA, TrackVis property).
    FiberScalar(String),
    /// The mean along each fiber of a per-point scalar.
    PointScalarMean(String),
    /// Distance to the mean fiber of the fiber's bundle.
    BundleDistance { bundles: usize },
    /// The file's groups (TRX), one level each: the value is the index of
    /// the fiber's first group, or the number of groups for fibers in none.
    Groups(Vec<String>),
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::FiberScalar(n) => write!(f, "per-fiber scalar {n:?}"),
            Source::PointScalarMean(n) => write!(f, "mean along each fiber of per-point scalar {n:?}"),
            Source::Groups(names) => write!(f, "the file's groups as levels: {}", names.join(", ")),
            Source::BundleDistance { bundles } => write!(
                f,
                "distance to the mean fiber of its bundle (computed: {bundles} bundles, MDF < {BUNDLE_THRESHOLD_MM} mm on {RESAMPLE_POINTS} points)"
            ),
        }
    }
}

/// Picks the uncertainty: the scalar `name` if given; else a scalar whose
/// name says "uncertainty", per fiber before per point; else the file's
/// first per-fiber scalar, else its first per-point scalar; else the
/// file's groups (TRX), else the computed bundle distance.
pub fn uncertainty(fibers: &Fibers, name: Option<&str>) -> Result<(Vec<f32>, Source)> {
    // (scalar, is it per fiber) of the first scalar that `want` accepts, per fiber first.
    let pick = |want: &dyn Fn(&Scalar) -> bool| {
        let per_fiber = fibers.fiber_scalars.iter().find(|s| want(s)).map(|s| (s, true));
        per_fiber.or_else(|| fibers.point_scalars.iter().find(|s| want(s)).map(|s| (s, false)))
    };
    let chosen = match name {
        Some(name) => Some(pick(&|s| s.name == name).ok_or_else(|| Error::UnknownScalar {
            name: name.to_string(),
            available: fibers.fiber_scalars.iter().chain(&fibers.point_scalars).map(|s| s.name.clone()).collect(),
        })?),
        None => pick(&|s| s.name.to_lowercase().contains("uncertain")).or_else(|| pick(&|_| true)),
    };
    let (values, source) = match chosen {
        Some((s, true)) => (s.values.clone(), Source::FiberScalar(s.name.clone())),
        Some((s, false)) => {
            let mean = |i: usize| {
                let v = &s.values[fibers.offsets[i]..fibers.offsets[i + 1]];
                (v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64) as f32
            };
            ((0..fibers.len()).map(mean).collect(), Source::PointScalarMean(s.name.clone()))
        }
        None if !fibers.groups.is_empty() => {
            let mut values = vec![fibers.groups.len() as f32; fibers.len()];
            for (g, (_, members)) in fibers.groups.iter().enumerate().rev() {
                for &m in members {
                    values[m as usize] = g as f32;
                }
            }
            let mut names: Vec<String> = fibers.groups.iter().map(|(n, _)| n.clone()).collect();
            if values.iter().any(|&v| v as usize == fibers.groups.len()) {
                names.push("(no group)".into());
            }
            (values, Source::Groups(names))
        }
        None => {
            let step = crate::progress::Step::start(
                &format!("computing the uncertainty (QuickBundles on {} fibers)", fibers.len()),
                Some(fibers.len() as u64),
            );
            let (values, bundles) = bundle_distance_with(fibers, &mut |done| step.set(done as u64));
            step.finish();
            (values, Source::BundleDistance { bundles })
        }
    };
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::Usage(format!("the {source} has values that are not finite numbers")));
    }
    Ok((values, source))
}

/// A fiber resampled to `RESAMPLE_POINTS` points: what QuickBundles compares.
pub type Track = [Vec3; RESAMPLE_POINTS];

/// Resamples a polyline to `N` points equally spaced along its length, as
/// dipy's `set_number_of_points` does for float32 streamlines (arc lengths
/// in float64, each point interpolated in float64 and stored in float32),
/// so that the clustering below sees the points dipy's sees.
pub fn resample<const N: usize>(fiber: impl DoubleEndedIterator<Item = Vec3> + Clone) -> [Vec3; N] {
    let points: Vec<Vec3> = fiber.collect();
    let mut out = [points.first().copied().unwrap_or_default(); N];
    if points.len() < 2 {
        return out;
    }
    let mut arc = Vec::with_capacity(points.len());
    arc.push(0.0f64);
    for w in points.windows(2) {
        let d = w[1] - w[0];
        let squared = (d.x as f64) * (d.x as f64) + (d.y as f64) * (d.y as f64) + (d.z as f64) * (d.z as f64);
        arc.push(arc[arc.len() - 1] + squared.sqrt());
    }
    let total = arc[arc.len() - 1];
    let step = total / (N - 1) as f64;
    let (mut next, mut i, mut j) = (0.0f64, 0usize, 0usize);
    while next < total && i < N - 1 {
        if next == arc[j] {
            out[i] = points[j];
            next += step;
            i += 1;
            j += 1;
        } else if next < arc[j] {
            let ratio = 1.0 - (arc[j] - next) / (arc[j] - arc[j - 1]);
            let (a, b) = (points[j - 1], points[j]);
            let lerp = |a: f32, b: f32| (a as f64 + ratio * (b - a) as f64) as f32;
            out[i] = Vec3::new(lerp(a.x, b.x), lerp(a.y, b.y), lerp(a.z, b.z));
            next += step;
            i += 1;
        } else {
            j += 1;
        }
    }
    out[N - 1] = points[points.len() - 1];
    out
}

/// The fiber's track, and its track when it is walked backwards (dipy
/// resamples the reversed streamline, which may round differently).
fn tracks(fiber: &[Vec3]) -> (Track, Track) {
    (resample(fiber.iter().copied()), resample(fiber.iter().rev().copied()))
}

/// dipy's AveragePointwiseEuclideanMetric: the mean distance between
/// corresponding points, each difference taken in float32 and the rest in
/// float64. Gives up (infinity) once the mean would pass `bound`.
fn mean_distance(centroid: &Track, track: &Track, bound: f64) -> f64 {
    let n = RESAMPLE_POINTS as f64;
    let mut sum = 0.0f64;
    for (c, t) in centroid.iter().zip(track) {
        let d = *c - *t;
        sum += ((d.x as f64) * (d.x as f64) + (d.y as f64) * (d.y as f64) + (d.z as f64) * (d.z as f64)).sqrt();
        if sum / n > bound {
            return f64::INFINITY;
        }
    }
    sum / n
}

/// The means of a track's first and second halves.
fn half_means(track: &Track) -> [DVec3; 2] {
    let (first, second) = track.split_at(RESAMPLE_POINTS / 2);
    let mean = |half: &[Vec3]| half.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / half.len() as f64;
    [mean(first), mean(second)]
}

/// A lower bound of `mean_distance` from the tracks' half means: by the
/// triangle inequality, the mean distance over a half is at least the
/// distance between the halves' means.
fn half_bound(a: &[DVec3; 2], b: &[DVec3; 2]) -> f64 {
    0.5 * (a[0].distance(b[0]) + a[1].distance(b[1]))
}

/// The clusters found so far, with two grids over their centroids' half
/// means (cells a little over the threshold wide). A centroid within the
/// threshold of a track has a half mean within the threshold of the
/// track's (`half_bound`), so only the centroids in the 27 cells around
/// the track's half means, in either grid, need be compared; and of them,
/// only those `half_bound` leaves within reach.
struct Clusters {
    centroids: Vec<Track>,
    sizes: Vec<u32>,
    halves: Vec<[DVec3; 2]>,
    cells: Vec<[[i64; 3]; 2]>,
    grids: [HashMap<[i64; 3], Vec<u32>>; 2],
    cell: f64,
}

impl Clusters {
    fn new(threshold: f64) -> Self {
        // Wider than the threshold by more than rounding can move a mean.
        let cell = threshold * (1.0 + 1e-6) + 1e-3;
        Clusters {
            centroids: Vec::new(),
            sizes: Vec::new(),
            halves: Vec::new(),
            cells: Vec::new(),
            grids: Default::default(),
            cell,
        }
    }

    fn cell(&self, p: DVec3) -> [i64; 3] {
        (p / self.cell).floor().as_i64vec3().to_array()
    }

    /// Adds `track` to cluster `c` (a new one if `c` is the count): its
    /// centroid becomes the running mean, in float32 as dipy computes it.
    fn add(&mut self, c: usize, track: &Track) {
        if c == self.centroids.len() {
            self.centroids.push([Vec3::ZERO; RESAMPLE_POINTS]);
            self.sizes.push(0);
            self.halves.push([DVec3::ZERO; 2]);
            self.cells.push([[i64::MIN; 3]; 2]);
        }
        let n = self.sizes[c] as f32;
        for (m, t) in self.centroids[c].iter_mut().zip(track) {
            *m = (*m * n + *t) / (n + 1.0);
        }
        self.sizes[c] += 1;
        self.halves[c] = half_means(&self.centroids[c]);
        for h in 0..2 {
            let cell = self.cell(self.halves[c][h]);
            if cell != self.cells[c][h] {
                if let Some(ids) = self.grids[h].get_mut(&self.cells[c][h]) {
                    ids.retain(|&i| i as usize != c);
                }
                self.grids[h].entry(cell).or_default().push(c as u32);
                self.cells[c][h] = cell;
            }
        }
    }

    /// The cluster nearest to `track` within `threshold`, with its
    /// distance: the first such on ties, as dipy's scan finds it.
    fn nearest(&self, track: &Track, threshold: f64) -> Option<(f64, usize)> {
        let halves = half_means(track);
        let reach = self.cell * self.cell;
        let mut best = (threshold, usize::MAX);
        for (h, grid) in self.grids.iter().enumerate() {
            let [x, y, z] = self.cell(halves[h]);
            for k in 0..27 {
                let Some(ids) = grid.get(&[x + k % 3 - 1, y + k / 3 % 3 - 1, z + k / 9 - 1]) else { continue };
                for &c in ids {
                    let c = c as usize;
                    // Beyond the threshold by this half, it is within it by the
                    // other or not at all: the other grid has it then.
                    if self.halves[c][h].distance_squared(halves[h]) >= reach {
                        continue;
                    }
                    // Rounding in the bound is far below this margin.
                    if half_bound(&self.halves[c], &halves) - 1e-6 > best.0 {
                        continue;
                    }
                    let d = mean_distance(&self.centroids[c], track, best.0);
                    let tie = best.1 != usize::MAX && d == best.0 && c < best.1;
                    if d < best.0 || tie {
                        best = (d, c);
                    }
                }
            }
        }
        (best.1 != usize::MAX).then_some(best)
    }
}

/// What QuickBundles found: each fiber's cluster, and the clusters'
/// centroids (tracks).
#[derive(Clone, Debug, PartialEq)]
pub struct Bundles {
    pub member: Vec<u32>,
    pub centroids: Vec<Track>,
}

/// Fibers are clustered this many at a time: their tracks are resampled in
/// parallel, then assigned in order.
const CHUNK: usize = 1 << 14;

/// QuickBundles (Garyfallidis et al. 2012) as dipy's QuickBundles with its
/// default metric ("MDF_12points") runs it: in order, each fiber joins the
/// cluster whose centroid is nearest to it (walked either way; the first
/// such cluster on ties, the forward walk on ties between walks) if that
/// is nearer than `threshold` millimetres, else starts a cluster; the
/// centroid is the running mean of its members' tracks, each walked the
/// way it matched. dipy compares every fiber with every centroid; here only
/// the centroids a bound allows (`Clusters`) are compared, which finds the
/// same clusters, with the tracks resampled on every core.
pub fn quickbundles(fibers: &Fibers, threshold: f64, progress: &mut dyn FnMut(usize)) -> Bundles {
    use rayon::prelude::*;
    let mut clusters = Clusters::new(threshold);
    let mut member = Vec::with_capacity(fibers.len());
    for start in (0..fibers.len()).step_by(CHUNK) {
        let end = (start + CHUNK).min(fibers.len());
        let chunk: Vec<(Track, Track)> = (start..end).into_par_iter().map(|i| tracks(fibers.fiber(i))).collect();
        for (forward, backward) in &chunk {
            let f = clusters.nearest(forward, threshold);
            let b = clusters.nearest(backward, threshold);
            let (c, track) = match (f, b) {
                (None, None) => (clusters.centroids.len(), forward),
                (Some(f), Some(b)) if f.0 <= b.0 => (f.1, forward),
                (Some(f), None) => (f.1, forward),
                (_, Some(b)) => (b.1, backward),
            };
            clusters.add(c, track);
            member.push(c as u32);
        }
        progress(end);
    }
    Bundles { member, centroids: clusters.centroids }
}

/// Each fiber's distance to the mean fiber of its bundle (QuickBundles at
/// `BUNDLE_THRESHOLD_MM` on `RESAMPLE_POINTS` points): the mean distance
/// between its track, walked the nearer way, and its bundle's centroid.
/// Returns the distances and the number of bundles.
pub fn bundle_distance(fibers: &Fibers) -> (Vec<f32>, usize) {
    bundle_distance_with(fibers, &mut |_| {})
}

/// `bundle_distance`, calling `progress` with the fibers clustered so far.
pub fn bundle_distance_with(fibers: &Fibers, progress: &mut dyn FnMut(usize)) -> (Vec<f32>, usize) {
    use rayon::prelude::*;
    let bundles = quickbundles(fibers, BUNDLE_THRESHOLD_MM as f64, progress);
    let values = (0..fibers.len())
        .into_par_iter()
        .map(|i| {
            let (forward, backward) = tracks(fibers.fiber(i));
            let centroid = &bundles.centroids[bundles.member[i] as usize];
            let d =
                mean_distance(centroid, &forward, f64::INFINITY).min(mean_distance(centroid, &backward, f64::INFINITY));
            d as f32
        })
        .collect();
    (values, bundles.centroids.len())
}

/// The lowest and highest of `values` and how many fall in each of
/// `bins` equal bins between them (all in the first where they are
/// equal), in f64: the span of finite f32 values can exceed f32's range.
pub fn bin(values: &[f32], bins: usize) -> (f64, f64, Vec<usize>) {
    let lo = values.iter().map(|&v| v as f64).fold(f64::INFINITY, f64::min);
    let hi = values.iter().map(|&v| v as f64).fold(f64::NEG_INFINITY, f64::max);
    let mut counts = vec![0usize; bins];
    for &v in values {
        let b = if hi > lo { ((v as f64 - lo) / (hi - lo) * bins as f64) as usize } else { 0 };
        counts[b.min(bins - 1)] += 1;
    }
    (lo, hi, counts)
}

/// A text histogram of `values` with `bins` rows.
/// The bins are computed in f64: the span of finite f32 values can
/// exceed f32's range (from -3.4e38 to 3.4e38).
pub fn histogram(values: &[f32], bins: usize) -> String {
    let (lo, hi, counts) = bin(values, bins);
    let most = counts.iter().copied().max().unwrap_or(1).max(1);
    let mut out = String::new();
    for (b, &c) in counts.iter().enumerate() {
        let from = lo + (hi - lo) * b as f64 / bins as f64;
        let to = lo + (hi - lo) * (b + 1) as f64 / bins as f64;
        let bar = "#".repeat((c * 40).div_ceil(most));
        out += &format!("  {from:>10.4} .. {to:<10.4} {c:>7} {bar}\n");
    }
    out
}
