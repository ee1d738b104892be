//! A deterministic model the size of the thesis's (5.9): exactly 4,493
//! fibers and 1.5 million triangles as tubes, shaped like fiber bundles:
//! smooth curves through a brain-sized box, grouped around bundle
//! centrelines, generated with rand from a seed.

use glam::Vec3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::{Fibers, Scalar};

pub const NAME: &str = "thesis-synthetic";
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fibers::tubes;

    #[test]
    fn thesis_sized_and_deterministic() {
        let f = thesis_synthetic(1);
        assert_eq!(f.len(), FIBERS);
        let t: usize = (0..f.len()).map(|i| tubes::triangles(tubes::tube_points(f.fiber(i)))).sum();
        let t = t as f64;
        assert!((t / TRIANGLES as f64 - 1.0).abs() < 0.01, "{t} triangles");
        assert_eq!(f, thesis_synthetic(1));
        assert_ne!(f, thesis_synthetic(2));
        let (lo, hi) = f.bounds();
        assert!((hi - lo).max_element() < 300.0 && (hi - lo).min_element() > 50.0, "{lo} {hi}");
    }
}
