//! The tube model of thesis 5.3: a 4-sided tube around each fiber, offset
//! along two vectors perpendicular to each other and to the fiber, closed by
//! a cap quad at each end; every vertex carries the fiber's direction,
//! which orients the strokes later.
//!
//! The tubes are built on the GPU as their vertices are pulled
//! (shaders-glsl/tube.glsl): the device holds each fiber's points once, 16
//! bytes a point ([`TubePoint`]: the position and the ring frame's normal),
//! and one index pattern that serves every fiber. This file makes what the
//! shaders read, and is their CPU twin ([`vertex`]), which the tests
//! compare them with.
//!
//! Per fiber of n distinct points: 4 n ring vertices (consecutive segments
//! share the ring at their joint, mitred) plus 4 for the end cap, and
//! 8 (n - 1) + 4 triangles, as many as the thesis's mesh of a quad per side
//! per segment and a quad per cap.

use glam::{Vec2, Vec3};

use super::cut::Cut;

pub use crate::shaders::interface::{FiberSpan, TubePoint, TUBE_END_CAP};

/// A point closer than this (mm) to the previous one is the same point.
const SAME_POINT_MM: f32 = 1e-6;

/// How far a corner may slide along its segment, in radii (tube.glsl's
/// MITRE_LIMIT).
const MITRE_LIMIT: f32 = 4.0;

/// The fiber's points without repeats (consecutive points closer than
/// 1e-6 mm): the points its tube is built on.
pub fn distinct(fiber: &[Vec3]) -> impl Iterator<Item = Vec3> + '_ {
    let mut last: Option<Vec3> = None;
    fiber.iter().copied().filter(move |&p| {
        let new = last.is_none_or(|q| q.distance_squared(p) > SAME_POINT_MM * SAME_POINT_MM);
        if new {
            last = Some(p);
        }
        new
    })
}

/// Points a simplified segment may skip at most.
const MOST_SKIPPED: usize = 64;

/// The polyline the fiber's tube is built on, into `out` (cleared first):
/// its distinct points, less, with a `tolerance` above 0 (millimetres),
/// each point whose dropping moves the polyline by less than the
/// tolerance: a segment replaces the points between its ends while it
/// passes within the tolerance of each of them (of at most 64).
pub fn polyline(fiber: &[Vec3], tolerance: f32, out: &mut Vec<Vec3>) {
    out.clear();
    out.extend(distinct(fiber));
    if tolerance <= 0.0 || out.len() < 3 {
        return;
    }
    let near = |a: Vec3, b: Vec3, p: Vec3| {
        let ab = b - a;
        let t = ((p - a).dot(ab) / ab.length_squared().max(1e-30)).clamp(0.0, 1.0);
        (a + ab * t).distance_squared(p) < tolerance * tolerance
    };
    let (mut kept, mut anchor) = (1, 0);
    for end in 2..out.len() {
        let fits = end - anchor <= MOST_SKIPPED && (anchor + 1..end).all(|k| near(out[anchor], out[end], out[k]));
        if !fits {
            out[kept] = out[end - 1];
            kept += 1;
            anchor = end - 1;
        }
    }
    let last = out[out.len() - 1];
    out[kept] = last;
    out.truncate(kept + 1);
}

/// The size of a fiber's tube: its points, and the pieces a cut leaves of
/// it (each a tube of its own, with its caps): 1, or 0 for a fiber
/// without a tube.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TubeSize {
    pub points: u32,
    pub pieces: u32,
}

impl TubeSize {
    /// Its triangles: each piece's sides and caps.
    pub fn triangles(self) -> usize {
        8 * (self.points - self.pieces) as usize + 4 * self.pieces as usize
    }

    /// Its triangles as a round tube: a quad a segment.
    pub fn round_triangles(self) -> usize {
        2 * (self.points - self.pieces) as usize
    }
}

/// The polylines of the fiber's tube pieces, one after the other into
/// `line` (cleared first), and their points into `lengths` (cleared
/// first; each 2 at least): its `polyline`, cut by `cut`, each part
/// without repeats. `scratch` is scratch space.
pub fn tube_lines(
    fiber: &[Vec3],
    tolerance: f32,
    cut: &Cut,
    line: &mut Vec<Vec3>,
    lengths: &mut Vec<u32>,
    scratch: &mut Vec<Vec3>,
) {
    lengths.clear();
    polyline(fiber, tolerance, line);
    if cut.is_empty() {
        if line.len() >= 2 {
            lengths.push(line.len() as u32);
        }
        return;
    }
    let mut parts = Vec::new();
    scratch.clear();
    cut.pieces(line, scratch, &mut parts);
    line.clear();
    let mut at = 0;
    for n in parts {
        let start = line.len();
        line.extend(distinct(&scratch[at..at + n as usize]));
        at += n as usize;
        match line.len() - start {
            0 | 1 => line.truncate(start),
            kept => lengths.push(kept as u32),
        }
    }
}

/// The size of the fiber's tube (`tube_lines`).
pub fn tube_size(fiber: &[Vec3], tolerance: f32, cut: &Cut) -> TubeSize {
    if tolerance <= 0.0 && cut.is_empty() {
        let n = distinct(fiber).count() as u32;
        return if n < 2 { TubeSize::default() } else { TubeSize { points: n, pieces: 1 } };
    }
    let (mut line, mut lengths) = (Vec::new(), Vec::new());
    tube_lines(fiber, tolerance, cut, &mut line, &mut lengths, &mut Vec::new());
    TubeSize { points: lengths.iter().sum(), pieces: lengths.len() as u32 }
}

/// The triangles of a tube on `points` points.
pub fn triangles(points: u32) -> usize {
    if points < 2 {
        0
    } else {
        8 * (points as usize - 1) + 4
    }
}

/// The indices of a tube on `points` points, in the pattern of [`index_pattern`].
pub fn index_count(points: u32) -> u32 {
    12 + 24 * (points - 1)
}

/// One index pattern for every tube of at most `max_points` points: the
/// start cap, the end cap, then the sides segment by segment. A tube on n
/// points draws the first `index_count(n)` indices. Front faces wind
/// counter-clockwise seen from outside the tube.
pub fn index_pattern(max_points: u32) -> Vec<u32> {
    let e = TUBE_END_CAP;
    let mut indices = vec![0, 2, 1, 0, 3, 2, e, e + 1, e + 2, e, e + 2, e + 3];
    for s in 0..max_points.saturating_sub(1) {
        for k in 0..4 {
            let (s0, s1) = (4 * s + k, 4 * s + (k + 1) % 4);
            indices.extend_from_slice(&[s0, s1, s1 + 4, s0, s1 + 4, s0 + 4]);
        }
    }
    indices
}

/// The indices of a round tube on `points` points, in the pattern of
/// [`round_index_pattern`].
pub fn round_index_count(points: u32) -> u32 {
    6 * (points - 1)
}

/// One index pattern for every round tube of at most `max_points` points
/// (shaders-glsl/round_tube.vert): segment s is the quad of vertices 4s to
/// 4s + 3, its corners at the segment's ends (bit 0) and sides (bit 1).
pub fn round_index_pattern(max_points: u32) -> Vec<u32> {
    (0..max_points.saturating_sub(1)).flat_map(|s| [0, 1, 2, 2, 1, 3].map(|c| 4 * s + c)).collect()
}

/// Rotates `n` (perpendicular to `from`) as the rotation taking the unit
/// vector `from` to `to` does, about their common perpendicular: parallel
/// transport along a polyline. Hairpins (opposite directions) keep `n`
/// projected off `to`.
fn transport(n: Vec3, from: Vec3, to: Vec3) -> Vec3 {
    let c = from.dot(to);
    let moved = if c > -1.0 + 1e-6 {
        let k = from.cross(to);
        n * c + k.cross(n) + k * (k.dot(n) / (1.0 + c))
    } else {
        n
    };
    (moved - to * moved.dot(to)).try_normalize().unwrap_or_else(|| to.any_orthonormal_vector())
}

/// Appends the points of the fiber's tube pieces to `out` (`tube_lines`):
/// each point with the normal of the frame of the segment leaving it (a
/// piece's last point: of the segment arriving), carried along from an
/// arbitrary first one per piece; each piece's points into `lengths`.
/// Appends nothing for a fiber without a tube; returns how many. `line`
/// and `scratch` are scratch space.
pub fn push_points(
    fiber: &[Vec3],
    tolerance: f32,
    cut: &Cut,
    (line, scratch): (&mut Vec<Vec3>, &mut Vec<Vec3>),
    lengths: &mut Vec<u32>,
    out: &mut Vec<TubePoint>,
) -> u32 {
    tube_lines(fiber, tolerance, cut, line, lengths, scratch);
    let mut at = 0;
    for &n in lengths.iter() {
        push_piece(&line[at..at + n as usize], out);
        at += n as usize;
    }
    at as u32
}

/// Appends the points of one piece's polyline (2 points at least).
fn push_piece(line: &[Vec3], out: &mut Vec<TubePoint>) {
    let mut normal = Vec3::ZERO;
    for (i, &q) in line.iter().enumerate() {
        if let Some(&p) = line.get(i + 1) {
            let d = (p - q).normalize();
            normal =
                if i == 0 { d.any_orthonormal_vector() } else { transport(normal, (q - line[i - 1]).normalize(), d) };
        }
        out.push(TubePoint { position: q.to_array(), normal: encode_normal(normal) });
    }
}

/// A unit vector in 32 bits: octahedral, two snorm16 as GLSL's
/// packSnorm2x16 packs them (x low).
pub fn encode_normal(n: Vec3) -> u32 {
    let n = n / (n.x.abs() + n.y.abs() + n.z.abs());
    let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
    let e = if n.z >= 0.0 {
        Vec2::new(n.x, n.y)
    } else {
        Vec2::new((1.0 - n.y.abs()) * sign(n.x), (1.0 - n.x.abs()) * sign(n.y))
    };
    let snorm = |v: f32| ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32;
    snorm(e.x) | (snorm(e.y) << 16)
}

/// `encode_normal`'s inverse (tube.glsl's decodeNormal).
pub fn decode_normal(packed: u32) -> Vec3 {
    let unorm = |bits: u32| ((bits as u16 as i16) as f32 / 32767.0).clamp(-1.0, 1.0);
    let e = Vec2::new(unorm(packed & 0xffff), unorm(packed >> 16));
    let mut n = Vec3::new(e.x, e.y, 1.0 - e.x.abs() - e.y.abs());
    if n.z < 0.0 {
        let s = Vec2::new(if e.x >= 0.0 { 1.0 } else { -1.0 }, if e.y >= 0.0 { 1.0 } else { -1.0 });
        n.x = (1.0 - e.y.abs()) * s.x;
        n.y = (1.0 - e.x.abs()) * s.y;
    }
    n.normalize()
}

/// Vertex `index` (a ring's `4 * ring + corner`, or `TUBE_END_CAP +
/// corner`) of the tube on `points` (one fiber's, from `push_points`):
/// its position and direction, as tube.glsl computes them.
pub fn vertex(points: &[TubePoint], index: u32, radius: f32) -> (Vec3, Vec3) {
    let count = points.len();
    let end_cap = index >= TUBE_END_CAP;
    let ring = if end_cap { count - 1 } else { index as usize / 4 };
    let corner = if end_cap { index - TUBE_END_CAP } else { index % 4 };
    let at = |i: usize| Vec3::from(points[i].position);
    let p = at(ring);
    let arriving = if ring > 0 { (p - at(ring - 1)).normalize() } else { (at(1) - p).normalize() };
    let leaving = if ring + 1 < count { (at(ring + 1) - p).normalize() } else { arriving };
    let n = decode_normal(points[ring].normal);
    let n = (n - leaving * n.dot(leaving)).normalize();
    let b = leaving.cross(n);
    let c = [n, b, -n, -b][corner as usize];
    let bisector = arriving + leaving;
    let slide = (-c.dot(bisector) / leaving.dot(bisector).max(1e-6)).clamp(-MITRE_LIMIT, MITRE_LIMIT);
    let mean = arriving + leaving;
    let direction = if mean.length_squared() > 1e-12 { mean.normalize() } else { leaving };
    (p + radius * (c + slide * leaving), direction)
}

/// The tube of one fiber as triangles (each three positions), on the CPU:
/// what the GPU draws for it.
pub fn triangles_of(points: &[TubePoint], radius: f32) -> Vec<[Vec3; 3]> {
    let n = points.len() as u32;
    if n < 2 {
        return Vec::new();
    }
    let pattern = index_pattern(n);
    pattern[..index_count(n) as usize].chunks(3).map(|t| [0, 1, 2].map(|k| vertex(points, t[k], radius).0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tube(fiber: &[Vec3]) -> Vec<TubePoint> {
        let mut points = Vec::new();
        push_points(fiber, 0.0, &Cut::default(), (&mut Vec::new(), &mut Vec::new()), &mut Vec::new(), &mut points);
        points
    }

    #[test]
    fn counts_and_degenerate_input() {
        let fiber = [Vec3::ZERO, Vec3::X, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        let points = tube(&fiber);
        assert_eq!(points.len(), 3);
        assert_eq!(tube_size(&fiber, 0.0, &Cut::default()), TubeSize { points: 3, pieces: 1 });
        // Two segments: 8 triangles each, plus two caps of 2.
        assert_eq!(triangles(3), 2 * 8 + 4);
        assert_eq!(triangles_of(&points, 0.5).len(), 20);
        assert_eq!(index_count(3) as usize, 3 * 20);
        for degenerate in [&[Vec3::ONE][..], &[Vec3::ONE, Vec3::ONE], &[]] {
            assert_eq!(tube_size(degenerate, 0.0, &Cut::default()), TubeSize::default());
            let mut out = vec![TubePoint { position: [9.0; 3], normal: 0 }];
            let scratch = (&mut Vec::new(), &mut Vec::new());
            assert_eq!(push_points(degenerate, 0.0, &Cut::default(), scratch, &mut Vec::new(), &mut out), 0);
            assert_eq!(out.len(), 1, "nothing appended, nothing removed");
        }
    }

    #[test]
    fn normals_survive_their_encoding() {
        for n in
            [Vec3::X, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.5, -0.8).normalize(), Vec3::new(-1.0, 1.0, 1e-3)]
        {
            let n = n.normalize();
            let back = decode_normal(encode_normal(n));
            assert!(back.angle_between(n) < 1e-4, "{n} came back as {back}");
        }
    }

    /// Every edge of a tube's triangles (the end cap's corners are the last
    /// ring's) is used twice, once each way: the tube is closed and its
    /// faces consistently wound, so nothing shows through its joints.
    #[test]
    fn tubes_are_closed() {
        let fiber: Vec<Vec3> = (0..9).map(|i| Vec3::new(i as f32, (i % 2) as f32 * 1.5, (i / 3) as f32)).collect();
        let points = tube(&fiber);
        let n = points.len() as u32;
        let same = |i: u32| if i >= TUBE_END_CAP { 4 * (n - 1) + i - TUBE_END_CAP } else { i };
        for c in 0..4 {
            assert_eq!(vertex(&points, 4 * (n - 1) + c, 0.3), vertex(&points, TUBE_END_CAP + c, 0.3));
        }
        let mut edges = std::collections::HashMap::new();
        for t in index_pattern(n)[..index_count(n) as usize].chunks(3) {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((same(a), same(b))).or_insert(0) += 1;
            }
        }
        for (&(a, b), &count) in &edges {
            assert_eq!(count, 1, "edge {a}-{b} used {count} times the same way");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
        }
        assert_eq!(edges.len(), 3 * triangles(n));
    }

    /// A straight tube is the thesis's: corners at the radius, along the
    /// two perpendiculars, directions the fiber's.
    #[test]
    fn straight_tubes_are_square_prisms() {
        let points = tube(&[Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)]);
        for index in (0..12).chain(TUBE_END_CAP..TUBE_END_CAP + 4) {
            let (p, d) = vertex(&points, index, 0.5);
            let axis = Vec3::new(p.x, 0.0, 0.0);
            assert!((p.distance(axis) - 0.5).abs() < 1e-5, "{index}: {p}");
            assert!(d.distance(Vec3::X) < 1e-6);
        }
    }

    /// At a joint, the ring lies on the corner lines of both segments'
    /// prisms (no crack), in the plane bisecting the joint; and triangles
    /// face away from the fiber.
    #[test]
    fn joints_are_mitred_and_faces_point_out() {
        let fiber = [Vec3::ZERO, Vec3::X, Vec3::new(1.5, 0.8, 0.3), Vec3::new(1.2, 1.9, 0.9)];
        let points = tube(&fiber);
        let r = 0.1;
        for ring in 1..3usize {
            let p = fiber[ring];
            let (d0, d1) = ((p - fiber[ring - 1]).normalize(), (fiber[ring + 1] - p).normalize());
            for corner in 0..4 {
                let (q, _) = vertex(&points, 4 * ring as u32 + corner, r);
                assert!((q - p).dot(d0 + d1).abs() < 1e-5, "ring {ring} is in the bisecting plane");
                // Distance from each segment's axis line: the radius times sqrt(2)
                // at most for a square's corner, at least the radius.
                for d in [d0, d1] {
                    let off = (q - p) - d * (q - p).dot(d);
                    assert!(
                        (off.length() - r).abs() < 1e-4,
                        "ring {ring} corner {corner}: {} from the axis",
                        off.length()
                    );
                }
            }
        }
        for (i, t) in triangles_of(&points, r).iter().enumerate() {
            let normal = (t[1] - t[0]).cross(t[2] - t[0]);
            let centre = (t[0] + t[1] + t[2]) / 3.0;
            // Caps face along the fiber, sides away from their segment's axis.
            let outward = match i {
                0 | 1 => fiber[0] - fiber[1],
                2 | 3 => fiber[3] - fiber[2],
                _ => {
                    let s = (i - 4) / 8;
                    let d = (fiber[s + 1] - fiber[s]).normalize();
                    let off = centre - fiber[s];
                    off - d * off.dot(d)
                }
            };
            assert!(normal.dot(outward) > 0.0, "triangle {i} faces inward");
        }
    }

    /// Simplifying drops only points the tolerance allows: every dropped
    /// point is within it of the simplified polyline, the ends stay.
    #[test]
    fn simplification_stays_within_its_tolerance() {
        let fiber: Vec<Vec3> = (0..200)
            .map(|i| Vec3::new(i as f32 * 0.5, (i as f32 * 0.05).sin() * 8.0, (i as f32 * 0.013).cos()))
            .collect();
        let distance_to = |line: &[Vec3], p: Vec3| {
            line.windows(2)
                .map(|s| {
                    let ab = s[1] - s[0];
                    let t = ((p - s[0]).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                    (s[0] + ab * t).distance(p)
                })
                .fold(f32::INFINITY, f32::min)
        };
        let mut line = Vec::new();
        for tolerance in [0.01, 0.1, 0.5, 2.0] {
            polyline(&fiber, tolerance, &mut line);
            assert_eq!((line[0], *line.last().unwrap()), (fiber[0], fiber[199]));
            assert!(
                line.len() < fiber.len() && line.len() as u32 == tube_size(&fiber, tolerance, &Cut::default()).points
            );
            let worst = fiber.iter().map(|&p| distance_to(&line, p)).fold(0.0, f32::max);
            assert!(worst < tolerance, "{worst} mm off at a tolerance of {tolerance}");
        }
        polyline(&fiber, 0.0, &mut line);
        assert_eq!(line, fiber);
    }
}
