//! Selection by region (`--include`, `--exclude`): the streamlines that
//! pass through every include region and through no exclude region. A
//! region is a sphere (centre and radius in world RAS+ millimetres) or a
//! NIfTI mask's nonzero voxels, placed by its affine.
//!
//! "Passes through" a sphere: some point of the polyline, its segments
//! included, lies within the radius of the centre. "Passes through" a
//! mask: some point of the streamline, or of the points sampled along each
//! segment at most half the mask's smallest voxel size apart, falls in a
//! nonzero voxel (NaN counts as zero); a point's voxel is the nearest one, its continuous index
//! from the inverse affine rounded (`floor(x + 0.5)` on each axis). The
//! test of a streamline is linear in its points (and its samples).

use std::fmt;
use std::path::PathBuf;

use glam::{DMat4, DVec3, Vec3};
use rayon::prelude::*;

use super::{Fibers, Scalar};
use crate::error::{Error, Result};

/// A region streamlines pass through, or not.
#[derive(Clone, Debug, PartialEq)]
pub enum Region {
    /// A ball: its centre and radius, in world millimetres.
    Sphere { centre: DVec3, radius: f64 },
    /// A NIfTI mask's nonzero voxels (read when the selection is applied).
    Mask(PathBuf),
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Region::Sphere { centre: c, radius } => write!(f, "sphere:{},{},{},{radius}", c.x, c.y, c.z),
            Region::Mask(path) => write!(f, "{}", path.display()),
        }
    }
}

/// `sphere:X,Y,Z,R` (finite millimetres, R above 0), or any other text as
/// a mask's path.
pub fn parse_region(s: &str) -> std::result::Result<Region, String> {
    let Some(values) = s.strip_prefix("sphere:") else {
        return match s.trim() {
            "" => Err("a region is a NIfTI mask's path or sphere:X,Y,Z,R".into()),
            _ => Ok(Region::Mask(PathBuf::from(s))),
        };
    };
    let bad = || format!("{s:?} is not sphere:X,Y,Z,R (the centre's world coordinates and a radius above 0, in mm)");
    let values: Vec<f64> = values
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(bad))
        .collect::<std::result::Result<_, _>>()?;
    match values[..] {
        [x, y, z, radius] if radius > 0.0 => Ok(Region::Sphere { centre: DVec3::new(x, y, z), radius }),
        _ => Err(bad()),
    }
}

/// Which streamlines the levels and their thresholds are computed on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum LevelsFrom {
    /// The streamlines the selection keeps.
    #[default]
    Kept,
    /// All of the file's, the thresholds then applied to the kept ones.
    All,
}

/// The regions a streamline must pass through, and those it must not.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    pub include: Vec<Region>,
    pub exclude: Vec<Region>,
    pub levels_from: LevelsFrom,
}

/// What a selection kept.
#[derive(Clone, Debug, PartialEq)]
pub struct Kept {
    /// The kept streamlines' indices among all of them, increasing.
    pub indices: Vec<usize>,
    /// How many there were.
    pub of: usize,
    pub levels_from: LevelsFrom,
}

impl Kept {
    /// The note a front end prints: "kept 1,234 of 36,763 streamlines".
    pub fn note(&self) -> String {
        let all = match self.levels_from {
            LevelsFrom::All => ", the levels from all of them",
            LevelsFrom::Kept => "",
        };
        format!("kept {} of {} streamlines{all}", thousands(self.indices.len()), thousands(self.of))
    }
}

/// `n` with its thousands separated by commas.
pub(crate) fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

impl Selection {
    /// Whether it keeps everything (no region given).
    pub fn is_empty(&self) -> bool {
        self.include.is_empty() && self.exclude.is_empty()
    }

    /// The streamlines of `fibers` it keeps (None: no region, all kept);
    /// a sentence when it keeps none, or a mask cannot be read.
    pub fn keep(&self, fibers: &Fibers) -> Result<Option<Kept>> {
        if self.is_empty() {
            return Ok(None);
        }
        let include = prepare(&self.include, "--include")?;
        let exclude = prepare(&self.exclude, "--exclude")?;
        let kept = |i: usize| {
            let fiber = fibers.fiber(i);
            include.iter().all(|t| t.passes(fiber)) && !exclude.iter().any(|t| t.passes(fiber))
        };
        let indices: Vec<usize> = (0..fibers.len()).into_par_iter().filter(|&i| kept(i)).collect();
        if indices.is_empty() {
            return Err(Error::Usage(format!(
                "no streamline passes through every --include and no --exclude: {}",
                self.why_none(fibers, &include)
            )));
        }
        Ok(Some(Kept { indices, of: fibers.len(), levels_from: self.levels_from }))
    }

    /// Why nothing was kept: how many streamlines pass each include, or
    /// that those passing them all pass an exclude too.
    fn why_none(&self, fibers: &Fibers, include: &[Test]) -> String {
        let of = thousands(fibers.len());
        let count = |f: &(dyn Fn(&[Vec3]) -> bool + Sync)| {
            (0..fibers.len()).into_par_iter().filter(|&i| f(fibers.fiber(i))).count()
        };
        let through_all = count(&|f| include.iter().all(|t| t.passes(f)));
        if through_all > 0 {
            return format!(
                "of {of}, {} pass through every --include and each of them through an --exclude",
                thousands(through_all)
            );
        }
        if include.len() == 1 {
            return format!("none of {of} passes through {}", self.include[0]);
        }
        let each: Vec<String> = include
            .iter()
            .zip(&self.include)
            .map(|(t, region)| format!("{} through {region}", thousands(count(&|f| t.passes(f)))))
            .collect();
        format!("of {of}, {}, and none through all of them", each.join(", "))
    }
}

/// A region made ready to test streamlines against.
enum Test {
    Sphere { centre: DVec3, radius: f64 },
    Mask(Mask),
}

/// A mask's nonzero voxels and the affine from world millimetres to its
/// continuous voxel indices.
struct Mask {
    world_to_voxel: DMat4,
    dims: [usize; 3],
    /// A bit a voxel, i fastest: whether it is nonzero.
    nonzero: Vec<u64>,
    /// Half the smallest voxel size, in millimetres: the most apart the
    /// samples along a segment are.
    step: f64,
}

/// The tests of `regions` (given with `flag`), their masks read.
fn prepare(regions: &[Region], flag: &str) -> Result<Vec<Test>> {
    regions
        .iter()
        .map(|region| match region {
            Region::Sphere { centre, radius } => Ok(Test::Sphere { centre: *centre, radius: *radius }),
            Region::Mask(path) => Mask::load(path, flag).map(Test::Mask),
        })
        .collect()
}

impl Mask {
    /// The mask at `path` through the project's NIfTI reader; a 4-D mask
    /// (more than one volume) is refused, naming `flag`.
    fn load(path: &std::path::Path, flag: &str) -> Result<Mask> {
        let volume = crate::volume::load(path).map_err(|e| Error::Usage(format!("{e} (the mask of {flag})")))?;
        let size = |k: usize| volume.dims.get(k).copied().unwrap_or(1);
        let volumes: usize = volume.dims.iter().skip(3).product();
        if volumes != 1 {
            return Err(Error::Usage(format!(
                "{flag} {}: the mask holds {volumes} volumes (it is 4-D): give a 3-D mask",
                path.display()
            )));
        }
        let dims = [size(0), size(1), size(2)];
        let world_to_voxel = volume.affine.inverse();
        let m = volume.affine;
        let smallest =
            [m.x_axis, m.y_axis, m.z_axis].map(|c| c.truncate().length()).into_iter().fold(f64::MAX, f64::min);
        if !world_to_voxel.is_finite() || !smallest.is_finite() || smallest <= 0.0 {
            return Err(Error::Usage(format!(
                "{flag} {}: the mask's affine cannot be inverted, so no point can be placed in it",
                path.display()
            )));
        }
        let n: usize = dims.iter().product();
        let mut nonzero = vec![0u64; n.div_ceil(64)];
        for i in (0..n).filter(|&i| mask_value(volume.voxels.get(i))) {
            nonzero[i / 64] |= 1 << (i % 64);
        }
        Ok(Mask { world_to_voxel, dims, nonzero, step: smallest / 2.0 })
    }

    /// Whether the voxel nearest the continuous index `v` is nonzero.
    fn holds(&self, v: DVec3) -> bool {
        let mut index = 0usize;
        for k in (0..3).rev() {
            let i = (v[k] + 0.5).floor();
            if !(0.0..self.dims[k] as f64).contains(&i) {
                return false;
            }
            index = index * self.dims[k] + i as usize;
        }
        self.nonzero[index / 64] >> (index % 64) & 1 != 0
    }

    /// The part `[t0, t1]` of the segment from `v0` to `v1` (voxel
    /// indices) that lies within the grid's voxels, if any.
    fn within_grid(&self, v0: DVec3, v1: DVec3) -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for k in 0..3 {
            let (lo, hi, d) = (-0.5, self.dims[k] as f64 - 0.5, v1[k] - v0[k]);
            if d == 0.0 {
                if !(lo..hi).contains(&v0[k]) {
                    return None;
                }
                continue;
            }
            let (a, b) = ((lo - v0[k]) / d, (hi - v0[k]) / d);
            (t0, t1) = (t0.max(a.min(b)), t1.min(a.max(b)));
        }
        (t0 <= t1).then_some((t0, t1))
    }

    /// Whether `fiber`, its points or the samples along its segments,
    /// falls in a nonzero voxel.
    fn passes(&self, fiber: &[Vec3]) -> bool {
        let voxel = |p: DVec3| self.world_to_voxel.transform_point3(p);
        let Some(&first) = fiber.first() else { return false };
        let (mut p0, mut v0) = (first.as_dvec3(), voxel(first.as_dvec3()));
        if self.holds(v0) {
            return true;
        }
        for &p in &fiber[1..] {
            let p1 = p.as_dvec3();
            let v1 = voxel(p1);
            let samples = ((p1 - p0).length() / self.step).ceil().max(1.0);
            // Only the samples within the grid are looked at (a stray segment
            // kilometres long costs no more than one across the mask); a
            // sample off by rounding at the grid's edge is looked at too.
            if let Some((t0, t1)) = self.within_grid(v0, v1) {
                let first = (t0 * samples - 1.0).ceil().max(1.0) as u64;
                let last = (t1 * samples + 1.0).floor().min(samples) as u64;
                for k in first..=last {
                    if self.holds(v0 + (v1 - v0) * (k as f64 / samples)) {
                        return true;
                    }
                }
            }
            (p0, v0) = (p1, v1);
        }
        false
    }
}

/// Whether a mask's voxel value counts as inside: nonzero and not NaN.
fn mask_value(v: f32) -> bool {
    v != 0.0 && !v.is_nan()
}

impl Test {
    fn passes(&self, fiber: &[Vec3]) -> bool {
        match self {
            Test::Sphere { centre, radius } => {
                let within = |a: Vec3, b: Vec3| segment_distance(a.as_dvec3(), b.as_dvec3(), *centre) <= *radius;
                match fiber {
                    [] => false,
                    [p] => within(*p, *p),
                    _ => fiber.windows(2).any(|s| within(s[0], s[1])),
                }
            }
            Test::Mask(mask) => mask.passes(fiber),
        }
    }
}

/// The distance from the point `c` to the segment from `a` to `b` (to `a`
/// where the segment is a point).
pub fn segment_distance(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let d = b - a;
    let length2 = d.dot(d);
    let t = if length2 > 0.0 { ((c - a).dot(d) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * t - c).length()
}

impl Fibers {
    /// The fibers `keep` lists (distinct indices, in the order given), with
    /// their scalars; each group keeps its kept members, renumbered (a
    /// group may end up empty); notes and warnings are kept.
    pub fn subset(&self, keep: &[usize]) -> Fibers {
        let mut renumbered = vec![u32::MAX; self.len()];
        for (new, &old) in keep.iter().enumerate() {
            assert_eq!(renumbered[old], u32::MAX, "fiber {old} is listed twice");
            renumbered[old] = new as u32;
        }
        let ranges: Vec<std::ops::Range<usize>> = keep.iter().map(|&i| self.offsets[i]..self.offsets[i + 1]).collect();
        let mut offsets = Vec::with_capacity(keep.len() + 1);
        offsets.push(0);
        let mut points = Vec::with_capacity(ranges.iter().map(|r| r.len()).sum());
        for r in &ranges {
            points.extend_from_slice(&self.points[r.clone()]);
            offsets.push(points.len());
        }
        let per_fiber =
            |s: &Scalar| Scalar { name: s.name.clone(), values: keep.iter().map(|&i| s.values[i]).collect() };
        let per_point = |s: &Scalar| Scalar {
            name: s.name.clone(),
            values: ranges.iter().flat_map(|r| s.values[r.clone()].iter().copied()).collect(),
        };
        let groups = self
            .groups
            .iter()
            .map(|(name, members)| {
                let kept = members.iter().map(|&m| renumbered[m as usize]).filter(|&n| n != u32::MAX).collect();
                (name.clone(), kept)
            })
            .collect();
        Fibers {
            points: points.into(),
            offsets,
            fiber_scalars: self.fiber_scalars.iter().map(per_fiber).collect(),
            point_scalars: self.point_scalars.iter().map(per_point).collect(),
            groups,
            notes: self.notes.clone(),
            warnings: self.warnings.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(points: &[[f32; 3]]) -> Vec<Vec3> {
        points.iter().map(|&p| Vec3::from(p)).collect()
    }

    /// A 10^3 mask of 1 mm voxels at the origin, with the one voxel (5, 5, 5) set.
    fn one_voxel() -> Mask {
        let mut nonzero = vec![0u64; 1000 / 64 + 1];
        let i = (5 * 10 + 5) * 10 + 5;
        nonzero[i / 64] |= 1 << (i % 64);
        Mask { world_to_voxel: DMat4::IDENTITY, dims: [10, 10, 10], nonzero, step: 0.5 }
    }

    #[test]
    fn a_long_segment_does_not_jump_over_a_voxel() {
        let mask = one_voxel();
        // Its ends are far from the voxel; a sample lands in it.
        assert!(mask.passes(&line(&[[5.0, 5.0, 0.0], [5.0, 5.0, 9.0]])));
        assert!(mask.passes(&line(&[[5.2, 4.8, 5.4]])));
        assert!(!mask.passes(&line(&[[5.0, 6.0, 0.0], [5.0, 6.0, 9.0]])));
        // Outside the volume on every side.
        assert!(!mask.passes(&line(&[[-3.0, 5.0, 5.0], [-1.0, 5.0, 5.0]])));
        assert!(!mask.passes(&[]));
        // A segment a million millimetres long through the voxel: found, and
        // only the samples within the grid are looked at (this returns at once).
        assert!(mask.passes(&line(&[[5.0, 5.0, -5e5], [5.0, 5.0, 5e5]])));
        assert!(!mask.passes(&line(&[[5.0, 7.0, -5e5], [5.0, 7.0, 5e5]])));
        assert_eq!(mask.within_grid(DVec3::new(5.0, 5.0, -10.0), DVec3::new(5.0, 5.0, 30.0)), Some((0.2375, 0.4875)));
        assert_eq!(mask.within_grid(DVec3::new(-3.0, 5.0, 5.0), DVec3::new(-1.0, 5.0, 5.0)), None);
    }

    #[test]
    fn the_nearest_voxel_rounds_half_up() {
        let mask = one_voxel();
        assert!(mask.holds(DVec3::new(4.5, 5.0, 5.0)));
        assert!(!mask.holds(DVec3::new(5.5, 5.0, 5.0)));
        assert!(mask.holds(DVec3::new(5.49, 4.5, 5.0)));
    }

    #[test]
    fn regions_parse_or_say_what_they_must_be() {
        assert_eq!(
            parse_region("sphere:1,-2,3.5,4"),
            Ok(Region::Sphere { centre: DVec3::new(1.0, -2.0, 3.5), radius: 4.0 })
        );
        assert_eq!(parse_region("roi.nii.gz"), Ok(Region::Mask("roi.nii.gz".into())));
        for bad in ["sphere:1,2,3", "sphere:1,2,3,0", "sphere:1,2,3,x", "sphere:1,2,3,4,5", "sphere:nan,0,0,1"] {
            assert!(parse_region(bad).unwrap_err().contains("is not sphere:X,Y,Z,R"), "{bad}");
        }
        assert_eq!(Region::Sphere { centre: DVec3::new(1.0, -2.0, 3.5), radius: 4.0 }.to_string(), "sphere:1,-2,3.5,4");
    }

    #[test]
    fn counts_are_written_with_thousands() {
        assert_eq!([0, 999, 1000, 36763, 1234567].map(thousands), ["0", "999", "1,000", "36,763", "1,234,567"]);
    }
}
