//! An orbit camera about the model's centre, and the uniform block the
//! geometry pass reads.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};

/// The `Camera` uniform block of geometry.vert (std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct CameraUniform {
    pub model_view: [[f32; 4]; 4],
    pub model_view_projection: [[f32; 4]; 4],
    pub aabb_min: [f32; 4],
    pub aabb_max: [f32; 4],
    pub z_near: f32,
    pub z_far: f32,
    /// Multiplies the NDC direction: (1, 1) keeps NDC (the thesis), half
    /// the viewport gives pixels.
    pub direction_scale: [f32; 2],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Degrees about the superior (+z) axis; 0 looks from the right (+x).
    pub azimuth: f32,
    /// Degrees above the axial plane.
    pub elevation: f32,
    /// 1 fits the bounding box in the view; 2 is twice as close.
    pub zoom: f32,
    /// Vertical field of view in degrees.
    pub fov_y: f32,
    pub aabb_min: Vec3,
    pub aabb_max: Vec3,
}

impl Camera {
    /// A camera that frames the bounding box from the given direction.
    pub fn framing(aabb_min: Vec3, aabb_max: Vec3, azimuth: f32, elevation: f32, zoom: f32) -> Self {
        // A flat model would give a zero extent and infinite texture coordinates.
        let pad = Vec3::splat(1e-3).max((aabb_max - aabb_min) * 1e-3);
        Camera { azimuth, elevation, zoom, fov_y: 30.0, aabb_min: aabb_min - pad, aabb_max: aabb_max + pad }
    }

    pub fn center(&self) -> Vec3 {
        (self.aabb_min + self.aabb_max) * 0.5
    }

    pub fn radius(&self) -> f32 {
        (self.aabb_max - self.aabb_min).length() * 0.5
    }

    /// Unit vector from the centre toward the eye.
    pub fn toward_eye(&self) -> Vec3 {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.clamp(-89.0, 89.0).to_radians());
        Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin())
    }

    /// Distance from the centre at which the bounding box just fits the
    /// view at zoom 1, divided by the zoom.
    pub fn distance(&self, aspect: f32) -> f32 {
        let back = self.toward_eye();
        let right = Vec3::Z.cross(back).normalize();
        let up = back.cross(right);
        let tan_y = (self.fov_y.to_radians() * 0.5).tan();
        let tan_x = tan_y * aspect;
        let half = (self.aabb_max - self.aabb_min) * 0.5;
        let mut fit = 0.0f32;
        for corner in 0..8 {
            let sign = Vec3::new(
                if corner & 1 == 0 { -1.0 } else { 1.0 },
                if corner & 2 == 0 { -1.0 } else { 1.0 },
                if corner & 4 == 0 { -1.0 } else { 1.0 },
            );
            let c = half * sign;
            let z = c.dot(back);
            fit = fit.max(z + c.dot(right).abs() / tan_x).max(z + c.dot(up).abs() / tan_y);
        }
        fit / self.zoom.max(1e-3)
    }

    pub fn eye(&self, aspect: f32) -> Vec3 {
        self.center() + self.toward_eye() * self.distance(aspect)
    }

    pub fn uniform(&self, aspect: f32) -> CameraUniform {
        let radius = self.radius();
        let distance = self.distance(aspect);
        let z_near = (distance - radius).max(radius * 0.01);
        let z_far = distance + radius;
        let view = glam::camera::rh::view::look_at_mat4(self.eye(aspect), self.center(), Vec3::Z);
        let proj = glam::camera::rh::proj::vulkan::perspective(self.fov_y.to_radians(), aspect, z_near, z_far);
        CameraUniform {
            model_view: view.to_cols_array_2d(),
            model_view_projection: (proj * view).to_cols_array_2d(),
            aabb_min: Vec4::from((self.aabb_min, 0.0)).to_array(),
            aabb_max: Vec4::from((self.aabb_max, 0.0)).to_array(),
            z_near,
            z_far,
            direction_scale: [1.0, 1.0],
        }
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        Mat4::from_cols_array_2d(&self.uniform(aspect).model_view_projection)
    }
}
