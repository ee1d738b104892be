//! The compressed random 3D texture of thesis 5.4: a 2D texture over
//! (x, z) whose texels each describe a whole column along y.
//! r = grey of the dots in the column (>= 0.999: no dots, white),
//! b = spacing between dots and g = size of a dot, both in units of the
//! model's bounding box along y.

use crate::fibers::levels::Palette;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

pub const TEXTURE_SIZE: u32 = 256;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureParams {
    /// Range of greys the level's dots take (Fig. 5.6).
    pub grey: (f32, f32),
    /// Fraction of columns that get dots.
    pub density: f32,
    /// Range of the spacing between dots.
    pub spacing: (f32, f32),
    /// Range of a dot's size as a fraction of the spacing.
    pub fill: (f32, f32),
}

impl TextureParams {
    pub fn for_grey(grey: (f32, f32)) -> Self {
        TextureParams { grey, density: 0.35, spacing: (0.01, 0.04), fill: (0.3, 0.8) }
    }
}

/// The texture of each of `levels` levels: its grey range from `palette`,
/// dots in `density` of the columns (more for some palettes' uncertain levels).
pub fn level_textures(palette: Palette, density: f32, levels: usize) -> Vec<TextureParams> {
    (0..levels)
        .map(|i| TextureParams {
            density: (density * palette.density_scale(i, levels)).min(1.0),
            ..TextureParams::for_grey(palette.grey_range(i, levels))
        })
        .collect()
}

/// `TEXTURE_SIZE`² RGBA texels, the same for the same seed.
pub fn random_texture(params: &TextureParams, seed: u64) -> Vec<[f32; 4]> {
    let n = (TEXTURE_SIZE * TEXTURE_SIZE) as usize;
    let mut texels = vec![[1.0, 1.0, 1.0, 1.0]; n];
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..(params.density * n as f32) as usize {
        let texel = rng.random_range(0..n);
        let spacing = rng.random_range(params.spacing.0..=params.spacing.1);
        let fill = rng.random_range(params.fill.0..=params.fill.1);
        let grey = rng.random_range(params.grey.0..=params.grey.1);
        texels[texel] = [grey, spacing * fill, spacing, 1.0];
    }
    texels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_texture_and_greys_in_range() {
        let p = TextureParams::for_grey((0.2, 0.5));
        let a = random_texture(&p, 7);
        assert_eq!(a, random_texture(&p, 7));
        assert_ne!(a, random_texture(&p, 8));
        let dotted: Vec<_> = a.iter().filter(|t| t[0] < 0.999).collect();
        let fraction = dotted.len() as f32 / a.len() as f32;
        assert!((0.2..0.35).contains(&fraction), "{fraction}");
        assert!(dotted.iter().all(|t| (0.2..=0.5).contains(&t[0]) && t[1] < t[2]));
    }
}
