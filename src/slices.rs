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
//!
//! Of a 4-D to 7-D volume (a series) one 3-D volume is sliced, volume 0
//! unless its index is given, and only its voxels are kept.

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
    /// 1: the slice hides the fibers behind it; below: they show through
    /// it, its colour mixed over them (and over the background) by this.
    pub opacity: f32,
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
    /// The volume, its `dims` its whole shape, its voxels those of the
    /// 3-D volume shown.
    pub volume: Volume,
    /// Which 3-D volume of a 4-D to 7-D volume it shows (the dimensions
    /// past the third counted as one, the fourth fastest); 0 for a 3-D one.
    pub index: usize,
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
        let dims = &self.volume.dims;
        f.debug_struct("Anatomy").field("dims", dims).field("index", &self.index).field("bounds", &self.bounds).finish()
    }
}

impl Anatomy {
    /// Fails, with the reason, where `volume` is not a 3-D (or 4-D to
    /// 7-D) volume with data, or its affine cannot place slices of it. Of
    /// a 4-D to 7-D volume it shows volume 0 (`with_index`).
    pub fn new(volume: Volume) -> Result<Anatomy, String> {
        Anatomy::with_index(volume, 0)
    }

    /// As `new`, showing 3-D volume `index` of a 4-D to 7-D `volume`:
    /// its voxels are that volume's alone (as `volume::load_index` reads
    /// them), or every volume's, of which that one's are kept.
    pub fn with_index(mut volume: Volume, index: usize) -> Result<Anatomy, String> {
        hold(&mut volume, index)?;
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
            index,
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

    /// The `w` x `h` texels whose centres `centre` gives, in `style`'s
    /// colour map and window (its opacity is the GPU's); the first and
    /// last texel with data (each way), and whether any texel fell inside
    /// the volume.
    fn texels(
        &self,
        w: usize,
        h: usize,
        centre: impl Fn(usize, usize) -> DVec3,
        style: &SliceStyle,
    ) -> (Vec<[u8; 4]>, [usize; 2], [usize; 2], bool) {
        let window = style.window.unwrap_or(self.default_window);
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
                let rgb: [u8; 3] = std::array::from_fn(|k| (c[k] * 255.0).round() as u8);
                texels[t * w + s] = [rgb[0], rgb[1], rgb[2], 255];
                first = [first[0].min(s), first[1].min(t)];
                last = [last[0].max(s), last[1].max(t)];
            }
        }
        (texels, first, last, inside)
    }

    /// The slice `at` in `style`, cropped to where it
    /// holds data; an error where its plane misses the volume (the edges
    /// of the voxels' extent are in it), only grazes it, or finds no data
    /// there.
    pub fn slice(&self, at: SliceAt, style: &SliceStyle) -> Result<Slice, String> {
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
        let (texels, first, last, inside) = self.texels(w, h, centre, style);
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
            opacity: style.opacity.clamp(0.0, 1.0),
        })
    }

    /// The slices of `list` in `style`; the first failure's reason.
    pub fn slices(&self, list: &[SliceAt], style: &SliceStyle) -> Result<Vec<Slice>, String> {
        list.iter().map(|&at| self.slice(at, style)).collect()
    }
}

/// Keeps only the voxels of 3-D volume `index` of `volume`, where it
/// holds more; refuses what cannot be sliced or has no such volume.
fn hold(volume: &mut Volume, index: usize) -> Result<(), String> {
    let dims = &volume.dims;
    if dims.len() < 3 || dims.contains(&0) {
        return Err(format!("it has dimensions {dims:?}: slices need a 3-D volume"));
    }
    let count = volume.volume_count();
    if index >= count {
        return Err(format!("it holds {}, so it has no volume {index}", volume::volumes(count)));
    }
    let per_volume: usize = dims[..3].iter().product();
    match volume.voxels.len() {
        n if n == per_volume => Ok(()),
        n if n == per_volume * count => {
            volume.voxels.keep(index * per_volume..(index + 1) * per_volume);
            Ok(())
        }
        n => Err(format!("its {n} voxels are neither one 3-D volume of {dims:?} nor all of them")),
    }
}

impl Anatomy {
    /// The volume at `path`, ready to slice (volume 0 of a 4-D to 7-D
    /// one); one sentence where it cannot be.
    pub fn load(path: &Path) -> FpResult<Anatomy> {
        Anatomy::load_index(path, 0)
    }

    /// 3-D volume `index` of the volume at `path`, ready to slice, read
    /// holding that volume's voxels only (`volume::load_index`); one
    /// sentence where it cannot be.
    pub fn load_index(path: &Path, index: usize) -> FpResult<Anatomy> {
        let volume = volume::load_index(path, index)?;
        let anatomy = Anatomy::with_index(volume, index).map_err(|problem| Error::volume(path, problem))?;
        Ok(Anatomy { name: path.display().to_string(), ..anatomy })
    }

    /// How many 3-D volumes its volume holds (1 for a 3-D one).
    pub fn volume_count(&self) -> usize {
        self.volume.volume_count()
    }

    /// Where it holds several 3-D volumes, which it shows: "NAME holds 5
    /// volumes (4-D, 64x64x10x5): showing volume 0".
    pub fn note(&self) -> Option<String> {
        let count = self.volume_count();
        let dims: Vec<String> = self.volume.dims.iter().map(|d| d.to_string()).collect();
        let shape = format!("{}-D, {}", dims.len(), dims.join("x"));
        (count > 1).then(|| format!("{} holds {count} volumes ({shape}): showing volume {}", self.name, self.index))
    }

    /// The three slices through the centre of the volume's bounds.
    pub fn centre_slices(&self) -> Vec<SliceAt> {
        let centre = (self.extent.0 + self.extent.1) * 0.5;
        Axis::ALL.iter().map(|&axis| SliceAt { axis, mm: centre[axis.index()] as f32 }).collect()
    }
}

#[cfg(test)]
mod tests;
