//! Generated models, deterministic from a seed: the size of the thesis's
//! (5.9: exactly 4,493 fibers and 1.5 million triangles as tubes), and
//! whole-brain-shaped ones of any size for the benchmark at scale. Both are
//! fiber bundles: smooth curves through a brain-sized box, grouped around
//! bundle centrelines.

use glam::Vec3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::{Fibers, Scalar};

pub const NAME: &str = "thesis-synthetic";

/// A generated model, as `--model` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// `thesis-synthetic`: the thesis's size, with an "uncertainty" scalar.
    Thesis,
    /// `synthetic:N[xP]`: N whole-brain-shaped fibers of P points (50 by
    /// default), without scalars (so their uncertainty is computed).
    Brain { fibers: usize, points: usize },
}

/// The most fibers and points a generated model may have.
const MOST_FIBERS: usize = 100_000_000;
const MOST_POINTS: usize = 10_000;

impl std::str::FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Model, String> {
        let usage = || format!("{s:?} is not a model: give thesis-synthetic or synthetic:N[xP] (N fibers of P points)");
        if s == NAME {
            return Ok(Model::Thesis);
        }
        let spec = s.strip_prefix("synthetic:").ok_or_else(usage)?;
        let (n, p) = spec.split_once('x').unwrap_or((spec, "50"));
        let parse = |v: &str| v.replace('_', "").parse::<usize>().map_err(|_| usage());
        let (fibers, points) = (parse(n)?, parse(p)?);
        if !(1..=MOST_FIBERS).contains(&fibers) || !(2..=MOST_POINTS).contains(&points) {
            return Err(format!("{s}: a synthetic model has 1 to {MOST_FIBERS} fibers of 2 to {MOST_POINTS} points"));
        }
        Ok(Model::Brain { fibers, points })
    }
}

impl std::fmt::Display for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Model::Thesis => write!(f, "{NAME}"),
            Model::Brain { fibers, points } => write!(f, "synthetic:{fibers}x{points}"),
        }
    }
}

impl Model {
    /// The model's fibers; where its points cannot be allocated on this
    /// machine, the reason.
    pub fn generate(&self, seed: u64) -> Result<Fibers, String> {
        match *self {
            Model::Thesis => Ok(thesis_synthetic(seed)),
            Model::Brain { fibers, points } => {
                let n = fibers.checked_mul(points).ok_or("its number of points overflows")?;
                let mut reserved = Vec::new();
                reserved.try_reserve_exact(n).map_err(|_| {
                    format!("its {n} points ({} MB) cannot be allocated on this machine", n as u64 * 12 / 1_000_000)
                })?;
                Ok(brain_in(reserved, fibers, points, seed))
            }
        }
    }

    /// The points it will have, before it is made (for the loading budget).
    pub fn points(&self) -> usize {
        match *self {
            Model::Thesis => (TRIANGLES + 4 * FIBERS) / 8,
            Model::Brain { fibers, points } => fibers * points,
        }
    }
}
pub const FIBERS: usize = 4_493;
pub const TRIANGLES: usize = 1_500_000;
const BUNDLES: usize = 24;
/// Half the box the bundles run through, in millimetres (x: left-right,
/// y: posterior-anterior, z: inferior-superior).
const HALF_BOX: Vec3 = Vec3::new(65.0, 85.0, 60.0);

fn bezier(c: &[Vec3; 4], t: f32) -> Vec3 {
    let u = 1.0 - t;
    c[0] * (u * u * u) + c[1] * (3.0 * u * u * t) + c[2] * (3.0 * u * t * t) + c[3] * (t * t * t)
}

/// The model; each fiber's "uncertainty" scalar is its distance from its
/// bundle's centreline relative to the bundle's radius, plus noise.
pub fn thesis_synthetic(seed: u64) -> Fibers {
    // A tube of n points has 8 (n - 1) + 4 triangles (thesis 5.3).
    let points_total = (TRIANGLES + 4 * FIBERS) / 8;
    let (base, extra) = (points_total / FIBERS, points_total % FIBERS);
    let mut rng = StdRng::seed_from_u64(seed);
    let point_in_box = |rng: &mut StdRng, shrink: f32| {
        Vec3::new(rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32))
            * HALF_BOX
            * shrink
    };
    let bundles: Vec<([Vec3; 4], f32)> = (0..BUNDLES)
        .map(|_| {
            let ends = [point_in_box(&mut rng, 1.0), point_in_box(&mut rng, 1.0)];
            let controls = [ends[0], point_in_box(&mut rng, 0.7), point_in_box(&mut rng, 0.7), ends[1]];
            (controls, rng.random_range(3.0..9.0f32))
        })
        .collect();
    let mut fibers = Fibers { offsets: vec![0], ..Default::default() };
    let mut uncertainty = Vec::with_capacity(FIBERS);
    for f in 0..FIBERS {
        let (controls, radius) = &bundles[f % BUNDLES];
        let n = base + usize::from(f < extra);
        let offset = loop {
            let v = Vec3::new(
                rng.random_range(-1.0..1.0f32),
                rng.random_range(-1.0..1.0f32),
                rng.random_range(-1.0..1.0f32),
            );
            if v.length_squared() <= 1.0 {
                break v * *radius;
            }
        };
        let (start, end) = (rng.random_range(0.0..0.15f32), rng.random_range(0.85..1.0f32));
        let (wiggle, phase) = (rng.random_range(0.3..1.5f32), rng.random_range(0.0..std::f32::consts::TAU));
        for k in 0..n {
            let t = start + (end - start) * k as f32 / (n - 1) as f32;
            let w = (t * 9.0 + phase).sin() * wiggle;
            fibers.points.push(bezier(controls, t) + offset + Vec3::new(w, -w, w * 0.5));
        }
        fibers.offsets.push(fibers.points.len());
        uncertainty.push(offset.length() / radius + rng.random_range(0.0..0.2f32));
    }
    fibers.fiber_scalars.push(Scalar { name: "uncertainty".into(), values: uncertainty });
    fibers
}

/// `fibers` whole-brain-shaped fibers of `points` points each: bundles
/// (one per 200 fibers, at least 20) along curves through the brain's box,
/// each fiber a random offset from its bundle's curve within its radius,
/// wiggling, over most of its length. Points only: no scalars.
pub fn brain(fibers: usize, points: usize, seed: u64) -> Fibers {
    brain_in(Vec::with_capacity(fibers * points), fibers, points, seed)
}

/// `brain`, its points pushed into `reserved` (empty, with room for them).
fn brain_in(reserved: Vec<Vec3>, fibers: usize, points: usize, seed: u64) -> Fibers {
    let mut rng = StdRng::seed_from_u64(seed);
    let in_box = |rng: &mut StdRng, shrink: f32| {
        Vec3::new(rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32))
            * HALF_BOX
            * shrink
    };
    let bundles: Vec<([Vec3; 4], f32)> = (0..(fibers / 200).max(20))
        .map(|_| {
            let ends = [in_box(&mut rng, 0.9), in_box(&mut rng, 0.9)];
            ([ends[0], in_box(&mut rng, 0.6), in_box(&mut rng, 0.6), ends[1]], rng.random_range(2.0..6.0f32))
        })
        .collect();
    let mut out = Fibers {
        offsets: Vec::with_capacity(fibers + 1),
        points: super::Points::Owned(reserved),
        ..Default::default()
    };
    out.offsets.push(0);
    for _ in 0..fibers {
        let (controls, radius) = &bundles[rng.random_range(0..bundles.len())];
        let offset =
            Vec3::new(rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32), rng.random_range(-1.0..1.0f32))
                * *radius;
        let (start, end) = (rng.random_range(0.0..0.2f32), rng.random_range(0.8..1.0f32));
        let (wiggle, phase) = (rng.random_range(0.2..1.2f32), rng.random_range(0.0..std::f32::consts::TAU));
        for k in 0..points {
            let t = start + (end - start) * k as f32 / (points - 1) as f32;
            let w = (t * 11.0 + phase).sin() * wiggle;
            out.points.push(bezier(controls, t) + offset + Vec3::new(w, w * 0.5, -w));
        }
        out.offsets.push(out.points.len());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fibers::tubes;

    #[test]
    fn thesis_sized_and_deterministic() {
        let f = thesis_synthetic(1);
        assert_eq!(f.len(), FIBERS);
        let t: usize = (0..f.len()).map(|i| tubes::tube_size(f.fiber(i), 0.0, &Default::default()).triangles()).sum();
        let t = t as f64;
        assert!((t / TRIANGLES as f64 - 1.0).abs() < 0.01, "{t} triangles");
        assert_eq!(f, thesis_synthetic(1));
        assert_ne!(f, thesis_synthetic(2));
        let (lo, hi) = f.bounds();
        assert!((hi - lo).max_element() < 300.0 && (hi - lo).min_element() > 50.0, "{lo} {hi}");
    }

    #[test]
    fn brain_models_are_named_sized_and_deterministic() {
        assert_eq!("synthetic:1000x20".parse(), Ok(Model::Brain { fibers: 1000, points: 20 }));
        assert_eq!("synthetic:100_000".parse(), Ok(Model::Brain { fibers: 100_000, points: 50 }));
        assert_eq!("thesis-synthetic".parse(), Ok(Model::Thesis));
        for bad in ["synthetic:", "synthetic:0", "synthetic:10x1", "synthetic:ax5", "brain:10", "synthetic:1e9"] {
            assert!(bad.parse::<Model>().is_err(), "{bad}");
        }
        let f = brain(300, 7, 3);
        assert_eq!((f.len(), f.points.len()), (300, 2100));
        assert!(f.fiber_scalars.is_empty() && f.point_scalars.is_empty());
        assert_eq!(f, brain(300, 7, 3));
        assert_ne!(f, brain(300, 7, 4));
        let (lo, hi) = f.bounds();
        assert!((hi - lo).max_element() < 250.0 && (hi - lo).min_element() > 40.0, "{lo} {hi}");
        assert_eq!(Model::Brain { fibers: 300, points: 7 }.to_string(), "synthetic:300x7");
    }
}
