//! One uncertainty value per fiber: from a scalar in the file, or computed
//! as DTITool does, as the distance of each fiber to the mean fiber of its
//! bundle, with bundles found by QuickBundles-style clustering.

use glam::Vec3;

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
            let (values, bundles) = bundle_distance(fibers);
            (values, Source::BundleDistance { bundles })
        }
    };
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::Usage(format!("the {source} has values that are not finite numbers")));
    }
    Ok((values, source))
}

/// Resamples a polyline to `n` points equally spaced along its length.
pub fn resample(fiber: &[Vec3], n: usize) -> Vec<Vec3> {
    let mut cumulative = Vec::with_capacity(fiber.len());
    let mut total = 0.0f32;
    for (i, p) in fiber.iter().enumerate() {
        if i > 0 {
            total += p.distance(fiber[i - 1]);
        }
        cumulative.push(total);
    }
    if total == 0.0 {
        return vec![fiber.first().copied().unwrap_or_default(); n];
    }
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for k in 0..n {
        let s = total * k as f32 / (n - 1) as f32;
        while seg + 2 < fiber.len() && cumulative[seg + 1] < s {
            seg += 1;
        }
        let len = cumulative[seg + 1] - cumulative[seg];
        let t = if len > 0.0 { ((s - cumulative[seg]) / len).clamp(0.0, 1.0) } else { 0.0 };
        out.push(fiber[seg].lerp(fiber[seg + 1], t));
    }
    out
}

/// Mean of closest points distance between two resampled fibers, trying
/// both orientations; stops early once both exceed `bound`. Returns the
/// distance and whether `b` had to be flipped.
fn mdf(a: &[Vec3], b: &[Vec3], bound: f32) -> (f32, bool) {
    let n = a.len();
    let limit = bound * n as f32;
    let (mut direct, mut flipped) = (0.0f32, 0.0f32);
    for i in 0..n {
        direct += a[i].distance(b[i]);
        flipped += a[i].distance(b[n - 1 - i]);
        if direct > limit && flipped > limit {
            return (f32::INFINITY, false);
        }
    }
    if direct <= flipped {
        (direct / n as f32, false)
    } else {
        (flipped / n as f32, true)
    }
}

/// QuickBundles: each fiber joins the nearest bundle whose centroid is
/// within the threshold, else starts a bundle. Returns each fiber's MDF
/// distance to its bundle's final centroid, and the number of bundles.
pub fn bundle_distance(fibers: &Fibers) -> (Vec<f32>, usize) {
    let n = RESAMPLE_POINTS;
    let tracks: Vec<Vec<Vec3>> = (0..fibers.len()).map(|i| resample(fibers.fiber(i), n)).collect();
    let mut sums: Vec<Vec<Vec3>> = Vec::new();
    let mut counts: Vec<u32> = Vec::new();
    let mut centroids: Vec<Vec<Vec3>> = Vec::new();
    let mut member = Vec::with_capacity(tracks.len());
    for t in &tracks {
        let mut best = (BUNDLE_THRESHOLD_MM, usize::MAX, false);
        for (c, centroid) in centroids.iter().enumerate() {
            let (d, flip) = mdf(centroid, t, best.0);
            if d < best.0 {
                best = (d, c, flip);
            }
        }
        let (_, c, flip) = best;
        if c == usize::MAX {
            sums.push(t.clone());
            counts.push(1);
            centroids.push(t.clone());
            member.push(centroids.len() - 1);
            continue;
        }
        for i in 0..n {
            sums[c][i] += if flip { t[n - 1 - i] } else { t[i] };
        }
        counts[c] += 1;
        let k = counts[c] as f32;
        for i in 0..n {
            centroids[c][i] = sums[c][i] / k;
        }
        member.push(c);
    }
    let values = tracks.iter().zip(&member).map(|(t, &c)| mdf(&centroids[c], t, f32::INFINITY).0).collect();
    (values, centroids.len())
}

/// A text histogram of `values` with `bins` rows.
pub fn histogram(values: &[f32], bins: usize) -> String {
    let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut counts = vec![0usize; bins];
    for &v in values {
        let b = if hi > lo { (((v - lo) / (hi - lo)) * bins as f32) as usize } else { 0 };
        counts[b.min(bins - 1)] += 1;
    }
    let most = counts.iter().copied().max().unwrap_or(1).max(1);
    let mut out = String::new();
    for (b, &c) in counts.iter().enumerate() {
        let from = lo + (hi - lo) * b as f32 / bins as f32;
        let to = lo + (hi - lo) * (b + 1) as f32 / bins as f32;
        let bar = "#".repeat((c * 40).div_ceil(most));
        out += &format!("  {from:>10.4} .. {to:<10.4} {c:>7} {bar}\n");
    }
    out
}
