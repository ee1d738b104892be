//! An orbit camera about the model's centre, and the uniform block it
//! gives the tube passes.

use glam::{Mat4, Quat, Vec2, Vec3, Vec4};

pub use crate::shaders::interface::CameraUniform;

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
    /// A rotation of the model about its centre in view space (x right,
    /// y up, z toward the eye), after azimuth and elevation: the viewer's
    /// arcball and roll.
    pub spin: Quat,
    /// Shift of the model in the view plane, in half view heights at the
    /// centre's depth: the viewer's pan.
    pub pan: Vec2,
    /// The radius about the centre that the depth range holds: the
    /// bounding box's, or more where slices reach beyond it (`holding`).
    pub reach: f32,
    /// A parallel (orthographic) projection instead of a perspective one:
    /// sizes on screen do not shrink with depth.
    pub parallel: bool,
}

impl Camera {
    /// A camera that frames the bounding box from the given direction.
    pub fn framing(aabb_min: Vec3, aabb_max: Vec3, azimuth: f32, elevation: f32, zoom: f32) -> Self {
        // A flat model would give a zero extent and infinite texture coordinates.
        let pad = Vec3::splat(1e-3).max((aabb_max - aabb_min) * 1e-3);
        Camera {
            azimuth,
            elevation,
            zoom,
            fov_y: 30.0,
            aabb_min: aabb_min - pad,
            aabb_max: aabb_max + pad,
            spin: Quat::IDENTITY,
            pan: Vec2::ZERO,
            reach: 0.0,
            parallel: false,
        }
    }

    /// The camera with a depth range that also holds `points` (the slices'
    /// corners), framed as before.
    pub fn holding(&self, points: &[Vec3]) -> Camera {
        let c = self.center();
        let reach = points.iter().map(|p| (*p - c).length()).fold(self.reach, f32::max);
        Camera { reach, ..*self }
    }

    pub fn center(&self) -> Vec3 {
        (self.aabb_min + self.aabb_max) * 0.5
    }

    pub fn radius(&self) -> f32 {
        (self.aabb_max - self.aabb_min).length() * 0.5
    }

    /// The view's right, up and toward-the-eye axes in model space.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.clamp(-90.0, 90.0).to_radians());
        let back = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
        // Straight from above or below, right is where it is at any other
        // elevation of this azimuth.
        let right = match Vec3::Z.cross(back).try_normalize() {
            Some(r) if el.cos() > 1e-3 => r,
            _ => Vec3::new(-az.sin(), az.cos(), 0.0),
        };
        let up = back.cross(right);
        // Spinning the model by q in view space turns the view axes by q⁻¹.
        let inverse = self.spin.normalize().inverse();
        let axis = |v: Vec3| {
            let w = inverse * v;
            right * w.x + up * w.y + back * w.z
        };
        (axis(Vec3::X), axis(Vec3::Y), axis(Vec3::Z))
    }

    /// Unit vector from the centre toward the eye.
    pub fn toward_eye(&self) -> Vec3 {
        self.basis().2
    }

    /// Turns the model as an arcball dragged from `from` to `to`, both in
    /// view coordinates (x right, y up) scaled so that the unit circle is
    /// the ball.
    pub fn arcball(&mut self, from: Vec2, to: Vec2) {
        let on_ball = |p: Vec2| {
            let d = p.length_squared();
            if d <= 1.0 {
                Vec3::new(p.x, p.y, (1.0 - d).sqrt())
            } else {
                (p / d.sqrt()).extend(0.0)
            }
        };
        let (a, b) = (on_ball(from), on_ball(to));
        if a.distance_squared(b) > 1e-12 {
            self.spin = (Quat::from_rotation_arc(a, b) * self.spin).normalize();
        }
    }

    /// Turns the model about the viewing axis, counter-clockwise on screen.
    pub fn roll(&mut self, radians: f32) {
        self.spin = (Quat::from_rotation_z(radians) * self.spin).normalize();
    }

    /// Distance from the centre at which the bounding box just fits the
    /// view at zoom 1, divided by the zoom.
    pub fn distance(&self, aspect: f32) -> f32 {
        let (right, up, back) = self.basis();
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

    /// Half the view's height in millimetres at the centre's depth: what
    /// the perspective sees there, or in parallel the least half height
    /// that holds the bounding box (divided by the zoom).
    pub fn half_height(&self, aspect: f32) -> f32 {
        if !self.parallel {
            return self.distance(aspect) * (self.fov_y.to_radians() * 0.5).tan();
        }
        let (right, up, _) = self.basis();
        let half = (self.aabb_max - self.aabb_min) * 0.5;
        let extent = |axis: Vec3| half.x * axis.x.abs() + half.y * axis.y.abs() + half.z * axis.z.abs();
        extent(up).max(extent(right) / aspect) / self.zoom.max(1e-3)
    }

    /// Millimetres a pixel of a `width` x `height` view spans at the
    /// nearest the model can be (the front of its bounding sphere): what
    /// level of detail may move the fibers by to stay within a pixel.
    pub fn pixel_mm(&self, width: u32, height: u32) -> f32 {
        if self.parallel {
            return self.centre_pixel_mm(width, height);
        }
        let aspect = width as f32 / height.max(1) as f32;
        let depth = (self.distance(aspect) - self.radius()).max(self.radius() * 0.01);
        2.0 * depth * (self.fov_y.to_radians() * 0.5).tan() / height.max(1) as f32
    }

    /// Millimetres a pixel spans at the model's centre.
    pub fn centre_pixel_mm(&self, width: u32, height: u32) -> f32 {
        let aspect = width as f32 / height.max(1) as f32;
        2.0 * self.half_height(aspect) / height.max(1) as f32
    }

    pub fn eye(&self, aspect: f32) -> Vec3 {
        self.center() + self.toward_eye() * self.distance(aspect)
    }

    pub fn uniform(&self, aspect: f32) -> CameraUniform {
        let radius = self.radius().max(self.reach);
        let distance = self.distance(aspect);
        let z_near = (distance - radius).max(radius * 0.01);
        let z_far = distance + radius;
        let up = self.basis().1;
        let look = glam::camera::rh::view::look_at_mat4(self.eye(aspect), self.center(), up);
        let half_height = self.half_height(aspect);
        let view = Mat4::from_translation((self.pan * half_height).extend(0.0)) * look;
        let proj = if self.parallel {
            let (h, w) = (half_height, half_height * aspect);
            glam::camera::rh::proj::vulkan::orthographic(-w, w, -h, h, z_near, z_far)
        } else {
            glam::camera::rh::proj::vulkan::perspective(self.fov_y.to_radians(), aspect, z_near, z_far)
        };
        CameraUniform {
            model_view: view.to_cols_array_2d(),
            model_view_projection: (proj * view).to_cols_array_2d(),
            aabb_min: Vec4::from((self.aabb_min, 0.0)).to_array(),
            aabb_max: Vec4::from((self.aabb_max, 0.0)).to_array(),
            z_near,
            z_far,
            direction_scale: [1.0, 1.0],
            // The scene's (the renderer sets it).
            tube_radius: 0.0,
            texture_scale: 1.0,
            parallel: self.parallel as u8 as f32,
            _pad: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn project(camera: &Camera, p: Vec3) -> Vec2 {
        let clip = Mat4::from_cols_array_2d(&camera.uniform(1.5).model_view_projection) * p.extend(1.0);
        // Vulkan NDC has y down; return y up like the view.
        Vec2::new(clip.x / clip.w, -clip.y / clip.w)
    }

    #[test]
    fn arcball_roll_and_pan_move_the_model_with_the_mouse() {
        let camera = Camera::framing(Vec3::splat(-10.0), Vec3::splat(10.0), 30.0, 20.0, 1.0);
        let (right, up, _) = camera.basis();
        let centre = camera.center();
        let on_right = centre + right * 5.0;
        let base = project(&camera, on_right);
        assert!(base.x > 0.0 && base.y.abs() < 1e-5, "{base}");

        // Pan by half a view height to the right: the centre moves by 0.5 / aspect in NDC x.
        let mut panned = camera;
        panned.pan = Vec2::new(0.5, 0.0);
        assert!((project(&panned, centre) - Vec2::new(0.5 / 1.5, 0.0)).length() < 1e-5);

        // Roll a quarter turn counter-clockwise: the point on the right goes up.
        let mut rolled = camera;
        rolled.roll(std::f32::consts::FRAC_PI_2);
        let p = project(&rolled, on_right);
        assert!(p.x.abs() < 1e-5 && p.y > 0.0, "{p}");

        // Dragging the ball upward turns the front of the model up: a point
        // in front of the centre (toward the eye) moves up on screen, one
        // above the centre stays on the vertical axis.
        let mut turned = camera;
        turned.arcball(Vec2::new(0.0, 0.0), Vec2::new(0.0, 0.3));
        let front = centre + camera.toward_eye() * 5.0;
        assert!(project(&turned, front).y > 0.05);
        assert!(project(&turned, centre + up * 5.0).x.abs() < 1e-5);
        // The camera's distance keeps the whole box in view whatever the spin.
        let (lo, hi) = (camera.aabb_min, camera.aabb_max);
        for corner in 0..8 {
            let c = Vec3::new(
                if corner & 1 == 0 { lo.x } else { hi.x },
                if corner & 2 == 0 { lo.y } else { hi.y },
                if corner & 4 == 0 { lo.z } else { hi.z },
            );
            let p = project(&turned, c);
            assert!(p.x.abs() <= 1.0 + 1e-4 && p.y.abs() <= 1.0 + 1e-4, "{p}");
        }
    }
}
