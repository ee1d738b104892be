//! Anatomy behind the fibers: up to three orthogonal slices (sagittal,
//! coronal, axial: planes of constant x, y or z in world millimetres) of a
//! 3-D volume, each resampled here into a small image over the rectangle
//! where the plane meets the volume, coloured (window, colour map,
//! opacity), and drawn by the slice pass into the G-buffers before the
//! fibers (src/passes/slices.rs). The fibers are never resampled: a volume
//! and a tractogram in different spaces are drawn where their affines put
//! them.
//!
//! Voxels of value 0 (and NaN) are no data: the slice is transparent there
//! and shows the paper, as a skull-stripped template's background should.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use glam::{DMat4, DVec3, DVec4, Vec3};

use crate::error::{Error, Result as FpResult};
use crate::fibers::MAX_COORDINATE_MM;
use crate::volume::{self, Volume};

mod colour;
pub use colour::{parse_window, Colormap, SliceStyle};

/// A slice's plane: constant x (sagittal), y (coronal) or z (axial).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Axis {
    Sagittal,
    Coronal,
    Axial,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::Axial, Axis::Coronal, Axis::Sagittal];

    /// The world axis the plane is constant along (0: x, 1: y, 2: z).
    pub fn index(self) -> usize {
        match self {
            Axis::Sagittal => 0,
            Axis::Coronal => 1,
            Axis::Axial => 2,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Axis::Sagittal => "sagittal",
            Axis::Coronal => "coronal",
            Axis::Axial => "axial",
        }
    }

    /// The plane's two in-plane world axes.
    fn in_plane(self) -> (usize, usize) {
        match self {
            Axis::Sagittal => (1, 2),
            Axis::Coronal => (0, 2),
            Axis::Axial => (0, 1),
        }
    }
}

/// A slice to draw: its plane and where, in world millimetres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceAt {
    pub axis: Axis,
    pub mm: f32,
}

/// The slices of `--slices axial:Z,coronal:Y,sagittal:X` (any of the three, each once).
#[derive(Clone, Debug, PartialEq)]
pub struct SliceList(pub Vec<SliceAt>);

impl FromStr for SliceList {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let mut slices: Vec<SliceAt> = Vec::new();
        for part in s.split(',') {
            let (name, mm) = part
                .split_once(':')
                .ok_or_else(|| format!("'{part}' is not PLANE:MM (for example axial:10, coronal:-20 or sagittal:0)"))?;
            let axis = match name.trim() {
                "axial" => Axis::Axial,
                "coronal" => Axis::Coronal,
                "sagittal" => Axis::Sagittal,
                other => return Err(format!("'{other}' is not a plane: axial, coronal or sagittal")),
            };
            let mm: f32 = mm
                .trim()
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| format!("'{}' is not a position in millimetres", mm.trim()))?;
            if slices.iter().any(|s| s.axis == axis) {
                return Err(format!("the {} slice is given twice", axis.name()));
            }
            slices.push(SliceAt { axis, mm });
        }
        Ok(SliceList(slices))
    }
}

/// A slice ready to draw: the rectangle `origin + s * u + t * v` (s, t in
/// 0..1) in world millimetres and its image over it, `width` x `height`
/// RGBA8 texels, row `t` = 0 first, with alpha premultiplied (0: no data).
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    pub at: SliceAt,
    pub origin: Vec3,
    pub u: Vec3,
    pub v: Vec3,
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[u8; 4]>,
}

impl Slice {
    /// The rectangle's corners.
    pub fn corners(&self) -> [Vec3; 4] {
        [self.origin, self.origin + self.u, self.origin + self.u + self.v, self.origin + self.v]
    }
}

/// A 3-D volume ready to be sliced.
pub struct Anatomy {
    /// What it is called in a sentence: its path, or "the volume".
    pub name: String,
    /// Different for every volume made in this process (a session knows
    /// by it which one it has uploaded slices of).
    pub id: u64,
    pub volume: Volume,
    /// World to voxel.
    inverse: DMat4,
    /// The world bounding box of the voxels' extents (centres +- half a voxel).
    pub bounds: (Vec3, Vec3),
    /// The same box in f64, within which slices are cut.
    extent: (DVec3, DVec3),
    /// The 2nd and 98th percentiles of the voxels that hold data, or for
    /// a constant volume a window about its value.
    pub default_window: (f32, f32),
    /// The smallest voxel size, mm: the slices' texel spacing.
    spacing: f64,
}

/// The slices' texels along a side at most.
const MAX_TEXELS: f64 = 2048.0;

/// How far past the border of the voxels' extent, in voxels, a point
/// still counts as on it, besides the rounding of its coordinates.
const EDGE: f64 = 1e-6;

/// What a volume holds at a point.
enum Sample {
    /// The point is outside the voxels' extent.
    Outside,
    /// The nearest voxel is 0 or not a number.
    NoData,
    Value(f32),
}

/// `lo` and `hi` (mm) as a sentence gives them: to one decimal, or to as
/// many as tell them apart.
fn span(lo: f64, hi: f64) -> (String, String) {
    let decimals = (1.0 - (hi - lo).log10()).ceil().clamp(1.0, 12.0) as usize;
    (format!("{lo:.decimals$}"), format!("{hi:.decimals$}"))
}

impl fmt::Debug for Anatomy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Anatomy").field("dims", &self.volume.dims).field("bounds", &self.bounds).finish()
    }
}

impl Anatomy {
    /// Fails, with the reason, where `volume` is not one 3-D volume with
    /// data, or its affine cannot place slices of it.
    pub fn new(volume: Volume) -> Result<Anatomy, String> {
        if volume.dims.len() < 3 || volume.dims.contains(&0) {
            return Err(format!("it has dimensions {:?}: slices need a 3-D volume", volume.dims));
        }
        if volume.dims[3..].iter().any(|&d| d > 1) {
            return Err(format!("it is {}-D ({:?}): slices need a 3-D volume", volume.dims.len(), volume.dims));
        }
        let with_data = || volume.voxels.iter().filter(|v| v.is_finite() && *v != 0.0);
        let [lo, hi] = volume::quantiles(with_data, &[0.02, 0.98])[..] else { unreachable!("two quantiles") };
        if lo.is_nan() {
            return Err("every voxel is 0 or not a number: there is nothing to show".into());
        }
        let a = volume.affine;
        if !a.is_finite() {
            return Err("its affine holds a number that is not finite".into());
        }
        // 1 where the voxel axes are perpendicular, 0 where they lie in one plane, whatever their sizes.
        let sides = [a.x_axis, a.y_axis, a.z_axis].map(|c| c.truncate().length());
        let squareness = a.determinant().abs() / sides.iter().product::<f64>();
        if squareness.is_nan() || squareness < 1e-6 {
            return Err(
                "its affine is nearly singular: its voxel axes lie almost in one plane, so the voxels have almost no extent in some direction"
                    .into(),
            );
        }
        let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let n = DVec3::new(volume.dims[0] as f64, volume.dims[1] as f64, volume.dims[2] as f64);
        for corner in 0..8 {
            let pick = |bit: usize, size: f64| if corner & bit == 0 { -0.5 } else { size - 0.5 };
            let voxel = DVec4::new(pick(1, n.x), pick(2, n.y), pick(4, n.z), 1.0);
            let w = (a * voxel).truncate();
            min = min.min(w);
            max = max.max(w);
        }
        let far = min.abs().max(max.abs()).max_element();
        if far > MAX_COORDINATE_MM as f64 {
            return Err(format!(
                "its affine puts voxels at {far:e} mm, beyond {MAX_COORDINATE_MM:e} mm from the origin: its units or affine are wrong"
            ));
        }
        static IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let id = IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(Anatomy {
            name: "the volume".into(),
            id,
            inverse: a.inverse(),
            bounds: (min.as_vec3(), max.as_vec3()),
            extent: (min, max),
            default_window: colour::default_window(lo, hi),
            spacing: sides.into_iter().fold(f64::INFINITY, f64::min),
            volume,
        })
    }

    /// The value at world point `p` (mm): trilinear among the eight voxels
    /// around it that hold data; None outside the volume or where the
    /// nearest voxel holds none.
    pub fn sample(&self, p: DVec3) -> Option<f32> {
        match self.lookup(p) {
            Sample::Value(value) => Some(value),
            Sample::Outside | Sample::NoData => None,
        }
    }

    /// What the volume holds at world point `p` (mm). Its voxels' extent
    /// ends half a voxel past the outer centres, and a point on that
    /// border (within rounding) takes the outer voxels.
    fn lookup(&self, p: DVec3) -> Sample {
        let v = (self.inverse * p.extend(1.0)).truncate();
        let dims = &self.volume.dims;
        let n = [dims[0], dims[1], dims[2]];
        // The rounding of `v`: a few ulps of `p`, in voxels.
        let slack = EDGE + 64.0 * f64::EPSILON * p.abs().max_element() / self.spacing;
        if (0..3).any(|k| !(v[k] >= -0.5 - slack && v[k] <= n[k] as f64 - 0.5 + slack)) {
            return Sample::Outside;
        }
        let nearest = |k: usize| v[k].round().clamp(0.0, n[k] as f64 - 1.0) as usize;
        let at = |i: usize, j: usize, k: usize| self.volume.at(i, j, k);
        let centre = at(nearest(0), nearest(1), nearest(2));
        if !centre.is_finite() || centre == 0.0 {
            return Sample::NoData;
        }
        let base = v.floor();
        let f = v - base;
        let (mut sum, mut weights) = (0.0f64, 0.0f64);
        for corner in 0..8 {
            let mut index = [0usize; 3];
            let mut w = 1.0;
            for k in 0..3 {
                let up = corner & (1 << k) != 0;
                let i = base[k] as i64 + up as i64;
                index[k] = i.clamp(0, n[k] as i64 - 1) as usize;
                w *= if up { f[k] } else { 1.0 - f[k] };
            }
            let value = at(index[0], index[1], index[2]);
            if w > 0.0 && value.is_finite() && value != 0.0 {
                sum += w * value as f64;
                weights += w;
            }
        }
        Sample::Value((sum / weights) as f32)
    }

    /// The `w` x `h` texels whose centres `centre` gives, coloured in
    /// `style` over `background`; the first and last texel with data
    /// (each way), and whether any texel fell inside the volume.
    fn texels(
        &self,
        w: usize,
        h: usize,
        centre: impl Fn(usize, usize) -> DVec3,
        style: &SliceStyle,
        background: [f32; 3],
    ) -> (Vec<[u8; 4]>, [usize; 2], [usize; 2], bool) {
        let window = style.window.unwrap_or(self.default_window);
        let opacity = style.opacity.clamp(0.0, 1.0);
        let mut texels = vec![[0u8; 4]; w * h];
        let (mut first, mut last) = ([usize::MAX; 2], [0usize; 2]);
        let mut inside = false;
        for t in 0..h {
            for s in 0..w {
                let value = match self.lookup(centre(s, t)) {
                    Sample::Outside => continue,
                    Sample::NoData => {
                        inside = true;
                        continue;
                    }
                    Sample::Value(value) => value,
                };
                inside = true;
                let c = style.colormap.color(colour::level(value, window));
                let rgb: [u8; 3] =
                    std::array::from_fn(|k| ((background[k] + (c[k] - background[k]) * opacity) * 255.0).round() as u8);
                texels[t * w + s] = [rgb[0], rgb[1], rgb[2], 255];
                first = [first[0].min(s), first[1].min(t)];
                last = [last[0].max(s), last[1].max(t)];
            }
        }
        (texels, first, last, inside)
    }

    /// The slice `at` in `style` over `background`, cropped to where it
    /// holds data; an error where its plane misses the volume (the edges
    /// of the voxels' extent are in it), only grazes it, or finds no data
    /// there.
    pub fn slice(&self, at: SliceAt, style: &SliceStyle, background: [f32; 3]) -> Result<Slice, String> {
        let a = at.axis.index();
        let (min, max) = self.extent;
        let axis_name = ["x", "y", "z"][a];
        let (lo, hi) = span(min[a], max[a]);
        // The volume's edges are in it, and so is a position within the f32 rounding of them.
        let slack = min[a].abs().max(max[a].abs()) * f32::EPSILON as f64;
        let mm = at.mm as f64;
        if !(mm >= min[a] - slack && mm <= max[a] + slack) {
            return Err(format!(
                "the {} slice at {axis_name} = {} mm misses the volume, which spans {axis_name} = {lo} to {hi} mm",
                at.axis.name(),
                at.mm
            ));
        }
        let mm = mm.clamp(min[a], max[a]);
        let (ua, va) = at.axis.in_plane();
        // The texel spacing: the smallest voxel size, or what keeps the plane's longer side within MAX_TEXELS.
        let step = self.spacing.max((max[ua] - min[ua]).max(max[va] - min[va]) / MAX_TEXELS);
        let (w, h) = (
            ((max[ua] - min[ua]) / step).ceil().max(1.0) as usize,
            ((max[va] - min[va]) / step).ceil().max(1.0) as usize,
        );
        let point = |s: f64, t: f64| {
            let mut p = DVec3::ZERO;
            p[a] = mm;
            p[ua] = min[ua] + s * step;
            p[va] = min[va] + t * step;
            p
        };
        // A texel's centre, kept within the volume's extent where the last texel runs past it.
        let centre = |s: usize, t: usize| {
            let mut p = point(s as f64 + 0.5, t as f64 + 0.5);
            p[ua] = p[ua].min(max[ua]);
            p[va] = p[va].min(max[va]);
            p
        };
        let (texels, first, last, inside) = self.texels(w, h, centre, style, background);
        if !inside {
            return Err(format!(
                "the {} slice at {axis_name} = {} mm only grazes the volume, which spans {axis_name} = {lo} to {hi} mm: no texel of it falls inside",
                at.axis.name(),
                at.mm
            ));
        }
        if first[0] == usize::MAX {
            return Err(format!(
                "the {} slice at {axis_name} = {} mm holds no data (every voxel there is 0 or not a number)",
                at.axis.name(),
                at.mm
            ));
        }
        // Cropped to its data, with one transparent texel around it so that
        // filtering fades its edge instead of clamping to it.
        let (s0, t0) = (first[0].saturating_sub(1), first[1].saturating_sub(1));
        let (s1, t1) = ((last[0] + 2).min(w), (last[1] + 2).min(h));
        let cropped = (t0..t1).flat_map(|t| texels[t * w + s0..t * w + s1].iter().copied()).collect();
        let origin = point(s0 as f64, t0 as f64);
        let mut u = DVec3::ZERO;
        u[ua] = (s1 - s0) as f64 * step;
        let mut v = DVec3::ZERO;
        v[va] = (t1 - t0) as f64 * step;
        Ok(Slice {
            at,
            origin: origin.as_vec3(),
            u: u.as_vec3(),
            v: v.as_vec3(),
            width: (s1 - s0) as u32,
            height: (t1 - t0) as u32,
            texels: cropped,
        })
    }

    /// The slices of `list` in `style`; the first failure's reason.
    pub fn slices(&self, list: &[SliceAt], style: &SliceStyle, background: [f32; 3]) -> Result<Vec<Slice>, String> {
        list.iter().map(|&at| self.slice(at, style, background)).collect()
    }
}

impl Anatomy {
    /// The volume at `path`, ready to slice; one sentence where it cannot be.
    pub fn load(path: &Path) -> FpResult<Anatomy> {
        let anatomy = Anatomy::new(volume::load(path)?).map_err(|problem| Error::volume(path, problem))?;
        Ok(Anatomy { name: path.display().to_string(), ..anatomy })
    }

    /// The three slices through the centre of the volume's bounds.
    pub fn centre_slices(&self) -> Vec<SliceAt> {
        let centre = (self.extent.0 + self.extent.1) * 0.5;
        Axis::ALL.iter().map(|&axis| SliceAt { axis, mm: centre[axis.index()] as f32 }).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{AffineSource, Voxels};

    fn volume(dims: [usize; 3], affine: DMat4, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
        let mut data = Vec::new();
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    data.push(f(i, j, k));
                }
            }
        }
        Volume {
            version: 1,
            dims: dims.to_vec(),
            affine,
            affine_source: AffineSource::Sform(1),
            datatype: "float32",
            voxels: Voxels::F32(data),
        }
    }

    #[test]
    fn slices_are_parsed_with_reasons() {
        let list: SliceList = "axial:10,coronal:-20.5, sagittal : 0".parse().unwrap();
        assert_eq!(list.0[1], SliceAt { axis: Axis::Coronal, mm: -20.5 });
        assert_eq!("axial:1,axial:2".parse::<SliceList>().unwrap_err(), "the axial slice is given twice");
        assert!("oblique:3".parse::<SliceList>().unwrap_err().contains("not a plane"));
        assert!("axial".parse::<SliceList>().unwrap_err().contains("PLANE:MM"));
        assert!("axial:nan".parse::<SliceList>().unwrap_err().contains("not a position"));
        assert_eq!(parse_window("10:20.5"), Ok((10.0, 20.5)));
        assert!(parse_window("20:10").is_err());
    }

    #[test]
    fn a_slice_samples_the_voxels_where_the_affine_puts_them() {
        // 2 mm voxels, origin (-10, 20, 5), values linear in i, j, k, a zero border.
        let affine = DMat4::from_cols(
            DVec4::new(2.0, 0.0, 0.0, 0.0),
            DVec4::new(0.0, 2.0, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 2.0, 0.0),
            DVec4::new(-10.0, 20.0, 5.0, 1.0),
        );
        let inside = |i: usize, j: usize, k: usize| (1..9).contains(&i) && (1..7).contains(&j) && (1..5).contains(&k);
        let v = volume([10, 8, 6], affine, |i, j, k| {
            if inside(i, j, k) {
                1.0 + i as f32 + 10.0 * j as f32 + 100.0 * k as f32
            } else {
                0.0
            }
        });
        let anatomy = Anatomy::new(v).unwrap();
        assert_eq!(anatomy.bounds, (Vec3::new(-11.0, 19.0, 4.0), Vec3::new(9.0, 35.0, 16.0)));
        // At a voxel centre, the voxel; between two, their mean; outside the data, none.
        assert_eq!(anatomy.sample(DVec3::new(-10.0 + 2.0 * 3.0, 20.0 + 2.0 * 2.0, 5.0 + 2.0 * 1.0)), Some(124.0));
        assert_eq!(anatomy.sample(DVec3::new(-3.0, 24.0, 7.0)), Some(124.5));
        assert_eq!(anatomy.sample(DVec3::new(-10.0, 20.0, 5.0)), None);
        assert_eq!(anatomy.sample(DVec3::new(100.0, 20.0, 5.0)), None);
        // Next to the zero border the zeros do not darken the value.
        assert_eq!(anatomy.sample(DVec3::new(-8.5, 22.0, 7.0)), Some(112.0));
        // An axial slice through k = 2 (z = 9 mm), windowed 100..900 in grey.
        let style = SliceStyle { window: Some((100.0, 900.0)), ..Default::default() };
        let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 9.0 }, &style, [1.0; 3]).unwrap();
        // Cropped to voxels 1..8 x 1..6 plus a transparent texel each side.
        assert_eq!((slice.width, slice.height), (10, 8));
        assert_eq!(slice.origin, Vec3::new(-11.0, 19.0, 9.0));
        for (s, t) in [(1usize, 1usize), (4, 3), (8, 6)] {
            let expected = 1.0 + s as f32 + 10.0 * t as f32 + 200.0;
            let grey = ((expected - 100.0) / 800.0 * 255.0).round() as u8;
            assert_eq!(slice.texels[t * 10 + s], [grey, grey, grey, 255], "texel ({s}, {t})");
        }
        assert_eq!(slice.texels[0], [0; 4]);
        assert!(anatomy
            .slice(SliceAt { axis: Axis::Sagittal, mm: 30.0 }, &style, [1.0; 3])
            .unwrap_err()
            .contains("misses the volume"));
        assert!(anatomy
            .slice(SliceAt { axis: Axis::Axial, mm: 4.5 }, &style, [1.0; 3])
            .unwrap_err()
            .contains("holds no data"));
        // Opacity mixes toward the background.
        let faded = SliceStyle { opacity: 0.5, ..style };
        let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 9.0 }, &faded, [1.0; 3]).unwrap();
        let grey = ((1.0 + 4.0 + 30.0 + 200.0 - 100.0) / 800.0f32 * 255.0 * 0.5 + 127.5).round() as u8;
        assert_eq!(slice.texels[3 * 10 + 4][0], grey);
    }

    /// An oblique volume (30 degrees about z, 1.5 mm voxels, shifted) whose
    /// values are linear in the voxel indices, which trilinear sampling
    /// keeps exactly: every texel of an axial slice holds the value at its
    /// centre's voxel coordinates, worked out here by hand.
    #[test]
    fn an_oblique_volume_is_sliced_where_its_affine_puts_it() {
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let h = 1.5;
        let affine = DMat4::from_cols(
            DVec4::new(h * c, h * s, 0.0, 0.0),
            DVec4::new(-h * s, h * c, 0.0, 0.0),
            DVec4::new(0.0, 0.0, h, 0.0),
            DVec4::new(5.0, -3.0, 2.0, 1.0),
        );
        let f = |i: f64, j: f64, k: f64| 100.0 + 3.0 * i + 5.0 * j + 7.0 * k;
        let v = volume([20, 16, 6], affine, |i, j, k| f(i as f64, j as f64, k as f64) as f32);
        let anatomy = Anatomy::new(v).unwrap();
        let style = SliceStyle { window: Some((0.0, 400.0)), ..Default::default() };
        let z = 2.0 + h * 2.0;
        let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: z as f32 }, &style, [1.0; 3]).unwrap();
        let (mut checked, mut inside) = (0, 0);
        for t in 0..slice.height as usize {
            for s_ in 0..slice.width as usize {
                let texel = slice.texels[t * slice.width as usize + s_];
                let p = slice.origin.as_dvec3()
                    + slice.u.as_dvec3() * ((s_ as f64 + 0.5) / slice.width as f64)
                    + slice.v.as_dvec3() * ((t as f64 + 0.5) / slice.height as f64);
                // World to voxel by hand: undo the shift, the rotation, the size.
                let (x, y) = (p.x - 5.0, p.y + 3.0);
                let (i, j, k) = ((c * x + s * y) / h, (-s * x + c * y) / h, (p.z - 2.0) / h);
                let held = [i, j, k].iter().zip([20.0, 16.0, 6.0]).all(|(v, n)| v.round() >= 0.0 && v.round() < n);
                if !held {
                    assert_eq!(texel[3], 0, "texel ({s_}, {t}) outside the volume holds data");
                    continue;
                }
                inside += 1;
                // Clamped at the edges as sampling does; inside, exact.
                if [i, j].iter().zip([19.0, 15.0]).all(|(v, n)| *v >= 0.0 && *v <= n) {
                    let grey = (f(i, j, k) / 400.0 * 255.0).round() as i32;
                    assert!((texel[0] as i32 - grey).abs() <= 1, "texel ({s_}, {t}): {} for {grey}", texel[0]);
                    checked += 1;
                }
            }
        }
        assert!(checked > 250 && inside >= checked, "{checked} of {inside} texels checked");
    }

    #[test]
    fn volumes_that_cannot_be_sliced_say_why() {
        let v = volume([4, 4, 4], DMat4::IDENTITY, |_, _, _| 0.0);
        assert!(Anatomy::new(v.clone()).unwrap_err().contains("every voxel is 0"));
        let four = Volume { dims: vec![4, 4, 2, 2], ..v.clone() };
        assert!(Anatomy::new(four).unwrap_err().contains("is 4-D"));
        let flat = Volume { dims: vec![16, 4], ..v };
        assert!(Anatomy::new(flat).unwrap_err().contains("need a 3-D volume"));
    }

    /// A volume turned 45 degrees about z meets the sagittal plane at its
    /// bounds' edge along one line only, between the texels' centres; a
    /// constant volume of 1e8 is its colour map's middle.
    #[test]
    fn grazing_slices_and_constant_volumes_say_what_they_are() {
        let (c, s) = (45f64.to_radians().cos(), 45f64.to_radians().sin());
        let turned = DMat4::from_cols(
            DVec4::new(c, s, 0.0, 0.0),
            DVec4::new(-s, c, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 1.0, 0.0),
            DVec4::W,
        );
        let anatomy = Anatomy::new(volume([10, 10, 4], turned, |_, _, _| 5.0)).unwrap();
        let at = SliceAt { axis: Axis::Sagittal, mm: anatomy.bounds.1.x };
        let err = anatomy.slice(at, &SliceStyle::default(), [1.0; 3]).unwrap_err();
        assert!(err.contains("only grazes the volume, which spans x = "), "{err}");
        let anatomy = Anatomy::new(volume([4, 4, 4], DMat4::IDENTITY, |_, _, _| 1e8)).unwrap();
        assert_eq!(colour::level(1e8, anatomy.default_window), 0.5);
        assert_eq!(colour::level(1e8, (1e8, 1e8)), 0.5);
        let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 3.5 }, &SliceStyle::default(), [1.0; 3]).unwrap();
        assert!(slice.texels.iter().all(|t| t[3] == 0 || *t == [128, 128, 128, 255]));
    }

    #[test]
    fn colour_maps_run_from_dark_to_light() {
        for map in [Colormap::Grey, Colormap::Hot, Colormap::Viridis] {
            let luma = |t: f32| {
                let c = map.color(t);
                0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
            };
            for i in 0..16 {
                assert!(luma(i as f32 / 16.0) < luma((i + 1) as f32 / 16.0), "{map:?} at {i}");
            }
        }
        assert_eq!(Colormap::Viridis.color(1.0), colour::VIRIDIS[8]);
    }
}
