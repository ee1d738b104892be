//! The tube model of thesis 5.3: per segment four quads around it, offset
//! along two vectors perpendicular to each other and to the segment, one
//! cap quad at each end of a fiber; every vertex carries its segment's
//! direction, which orients the strokes later.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub direction: [f32; 3],
}

#[derive(Clone, Debug, Default)]
pub struct TubeMesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl TubeMesh {
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }

    /// Appends the tube of one polyline. Repeated points are skipped; a
    /// fiber with fewer than two distinct points adds nothing.
    pub fn add_fiber(&mut self, fiber: &[Vec3], radius: f32) {
        let mut points: Vec<Vec3> = Vec::with_capacity(fiber.len());
        for &p in fiber {
            if points.last().is_none_or(|q| q.distance_squared(p) > 1e-12) {
                points.push(p);
            }
        }
        if points.len() < 2 {
            return;
        }
        let mut normal = Vec3::ZERO;
        let first = self.vertices.len() as u32;
        for seg in points.windows(2) {
            let dir = (seg[1] - seg[0]).normalize();
            // Carry the previous normal along (no twist between segments).
            normal = (normal - dir * normal.dot(dir)).try_normalize().unwrap_or_else(|| dir.any_orthonormal_vector());
            let binormal = dir.cross(normal);
            let base = self.vertices.len() as u32;
            let around = [normal, binormal, -normal, -binormal];
            for end in seg {
                for offset in around {
                    self.vertices
                        .push(Vertex { position: (*end + offset * radius).to_array(), direction: dir.to_array() });
                }
            }
            for k in 0..4u32 {
                let (s0, s1) = (base + k, base + (k + 1) % 4);
                let (e0, e1) = (s0 + 4, s1 + 4);
                self.indices.extend_from_slice(&[s0, s1, e1, s0, e1, e0]);
            }
        }
        let last = self.vertices.len() as u32 - 4;
        for cap in [first, last] {
            self.indices.extend_from_slice(&[cap, cap + 1, cap + 2, cap, cap + 2, cap + 3]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_degenerate_input() {
        let mut m = TubeMesh::default();
        let fiber = [Vec3::ZERO, Vec3::X, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        m.add_fiber(&fiber, 0.5);
        // Two distinct segments: 8 triangles each, plus two caps of 2.
        assert_eq!(m.triangles(), 2 * 8 + 4);
        m.add_fiber(&[Vec3::ONE], 0.5);
        m.add_fiber(&[Vec3::ONE, Vec3::ONE], 0.5);
        assert_eq!(m.triangles(), 20);
        for v in &m.vertices {
            assert!(v.position.iter().chain(&v.direction).all(|c| c.is_finite()));
        }
        // Offsets are perpendicular to the segment and of the radius.
        for v in &m.vertices[..8] {
            let p = Vec3::from(v.position);
            let on_axis = Vec3::new(p.x, 0.0, 0.0);
            assert!((p.distance(on_axis) - 0.5).abs() < 1e-6);
            assert_eq!(Vec3::from(v.direction), Vec3::X);
        }
    }
}
