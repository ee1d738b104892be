//! A volume's voxels as kept in memory.

/// A volume's voxels: 8- and 16-bit integers kept as the file holds them
/// (a byte or two a voxel, scaled as each is read), any other type as
/// 32-bit floats after the header's scaling.
#[derive(Clone, Debug)]
pub enum Voxels {
    U8(Vec<u8>, Scale),
    I8(Vec<i8>, Scale),
    U16(Vec<u16>, Scale),
    I16(Vec<i16>, Scale),
    F32(Vec<f32>),
}

/// The header's scl_slope and scl_inter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    pub slope: f64,
    pub inter: f64,
}

impl Scale {
    pub(super) fn apply(self, raw: f64) -> f32 {
        (raw * self.slope + self.inter) as f32
    }
}

impl Voxels {
    /// Room for `n` voxels of the NIfTI data type `name`.
    pub(super) fn with_capacity(name: &str, n: usize, scale: Scale) -> Voxels {
        match name {
            "uint8" => Voxels::U8(Vec::with_capacity(n), scale),
            "int8" => Voxels::I8(Vec::with_capacity(n), scale),
            "uint16" => Voxels::U16(Vec::with_capacity(n), scale),
            "int16" => Voxels::I16(Vec::with_capacity(n), scale),
            _ => Voxels::F32(Vec::with_capacity(n)),
        }
    }

    /// Bytes a voxel of the NIfTI data type `name` is kept in.
    pub(super) fn width(name: &str) -> u64 {
        match name {
            "uint8" | "int8" => 1,
            "uint16" | "int16" => 2,
            _ => 4,
        }
    }

    /// Appends a voxel read as `raw` (exact in f64 for the integer types kept).
    pub(super) fn push(&mut self, raw: f64, scale: Scale) {
        match self {
            Voxels::U8(v, _) => v.push(raw as u8),
            Voxels::I8(v, _) => v.push(raw as i8),
            Voxels::U16(v, _) => v.push(raw as u16),
            Voxels::I16(v, _) => v.push(raw as i16),
            Voxels::F32(v) => v.push(scale.apply(raw)),
        }
    }

    /// Keeps voxels `range` only, freeing the others' memory.
    pub(crate) fn keep(&mut self, range: std::ops::Range<usize>) {
        fn keep<T>(v: &mut Vec<T>, range: std::ops::Range<usize>) {
            v.truncate(range.end);
            v.drain(..range.start);
            v.shrink_to_fit();
        }
        match self {
            Voxels::U8(v, _) => keep(v, range),
            Voxels::I8(v, _) => keep(v, range),
            Voxels::U16(v, _) => keep(v, range),
            Voxels::I16(v, _) => keep(v, range),
            Voxels::F32(v) => keep(v, range),
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Voxels::U8(v, _) => v.len(),
            Voxels::I8(v, _) => v.len(),
            Voxels::U16(v, _) => v.len(),
            Voxels::I16(v, _) => v.len(),
            Voxels::F32(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Voxel `i`'s value after the header's scaling.
    pub fn get(&self, i: usize) -> f32 {
        match self {
            Voxels::U8(v, s) => s.apply(v[i] as f64),
            Voxels::I8(v, s) => s.apply(v[i] as f64),
            Voxels::U16(v, s) => s.apply(v[i] as f64),
            Voxels::I16(v, s) => s.apply(v[i] as f64),
            Voxels::F32(v) => v[i],
        }
    }

    /// Every voxel's value, i fastest.
    pub fn iter(&self) -> impl Iterator<Item = f32> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}
