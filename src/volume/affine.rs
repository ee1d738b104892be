//! A volume's voxel-to-world affine, chosen as nibabel chooses it.

use glam::{DMat3, DMat4, DVec3, DVec4};

use super::{AffineSource, Fields};

/// The affine as nibabel's `get_best_affine` makes it.
pub(super) fn affine(f: &Fields, dims: &[usize]) -> std::result::Result<(DMat4, AffineSource), String> {
    let (m, source) = if f.sform_code != 0 {
        let r = f.srow;
        let m = DMat4::from_cols(
            DVec4::new(r[0][0], r[1][0], r[2][0], 0.0),
            DVec4::new(r[0][1], r[1][1], r[2][1], 0.0),
            DVec4::new(r[0][2], r[1][2], r[2][2], 0.0),
            DVec4::new(r[0][3], r[1][3], r[2][3], 1.0),
        );
        (m, AffineSource::Sform(f.sform_code as i32))
    } else if f.qform_code != 0 {
        let [b, c, d] = f.quatern;
        // fillpositive: w from the unit norm, within float32 rounding.
        let w2 = 1.0 - (b * b + c * c + d * d);
        let w = if w2 >= 0.0 {
            w2.sqrt()
        } else if w2 > -3.0 * f32::EPSILON as f64 {
            0.0
        } else {
            return Err(format!("its qform quaternion ({b}, {c}, {d}) has a norm above 1"));
        };
        let rotation = quaternion_matrix(w, b, c, d);
        let mut zooms = DVec3::new(f.pixdim[1], f.pixdim[2], f.pixdim[3]);
        if zooms.min_element() < 0.0 {
            return Err(format!("its voxel sizes {zooms} are negative"));
        }
        // nibabel reads a qfac other than -1 as 1.
        if f.pixdim[0] == -1.0 {
            zooms.z = -zooms.z;
        }
        let m = rotation * DMat3::from_diagonal(zooms);
        let mut out = DMat4::from_mat3(m);
        out.w_axis = DVec4::new(f.qoffset[0], f.qoffset[1], f.qoffset[2], 1.0);
        (out, AffineSource::Qform(f.qform_code as i32))
    } else {
        let shape = DVec3::from_array(std::array::from_fn(|k| dims.get(k).copied().unwrap_or(1) as f64));
        let zooms = DVec3::from_array(std::array::from_fn(|k| if k < dims.len() { f.pixdim[k + 1] } else { 1.0 }))
            * DVec3::new(-1.0, 1.0, 1.0);
        let mut out = DMat4::from_mat3(DMat3::from_diagonal(zooms));
        out.w_axis = (-(shape - 1.0) * 0.5 * zooms).extend(1.0);
        (out, AffineSource::Base)
    };
    if !m.is_finite() {
        return Err("its affine holds a number that is not finite".into());
    }
    if m.determinant().abs() < 1e-12 {
        return Err("its affine is singular: the voxels have no extent in some direction".into());
    }
    Ok((m, source))
}

/// nibabel's quat2mat for the quaternion (w, x, y, z).
fn quaternion_matrix(w: f64, x: f64, y: f64, z: f64) -> DMat3 {
    let n = w * w + x * x + y * y + z * z;
    if n < f64::EPSILON {
        return DMat3::IDENTITY;
    }
    let s = 2.0 / n;
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    let (xx, xy, xz) = (x * xs, x * ys, x * zs);
    let (yy, yz, zz) = (y * ys, y * zs, z * zs);
    // The columns of the matrix nibabel writes row by row.
    DMat3::from_cols(
        DVec3::new(1.0 - (yy + zz), xy + wz, xz - wy),
        DVec3::new(xy - wz, 1.0 - (xx + zz), yz + wx),
        DVec3::new(xz + wy, yz - wx, 1.0 - (xx + yy)),
    )
}
