//! Uncertainty levels: intervals of the uncertainty range, each with its
//! own colour and grey range. Level 0 holds the least uncertain fibers.

use crate::error::{Error, Result};

pub use crate::shaders::interface::MAX_LEVELS;

/// The levels' default colours and grey ranges.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Palette {
    /// Colours after the thesis's figures; grey ranges that overlap from 3 levels on.
    Thesis,
    /// Colours apart in hue and lightness up to 4 levels, a grey range of its own per level.
    #[default]
    Distinct,
    /// Okabe and Ito's colour-blind-safe colours, a grey range of its own per level.
    OkabeIto,
    /// Black and white, for print: greys only, the levels told apart by
    /// lightness and hatching density (the more uncertain, the darker and
    /// the denser).
    Mono,
}

const BLUE: [f32; 3] = [0.16, 0.36, 0.85];
const ORANGE: [f32; 3] = [0.95, 0.55, 0.10];
const GREEN: [f32; 3] = [0.15, 0.65, 0.25];
const RED: [f32; 3] = [0.85, 0.15, 0.15];

impl Palette {
    /// Least uncertain level first.
    pub fn colors(self, levels: usize) -> Vec<[f32; 3]> {
        let hex = |c: u32| [(c >> 16) as f32 / 255.0, ((c >> 8) & 255) as f32 / 255.0, (c & 255) as f32 / 255.0];
        let pick: Vec<[f32; 3]> = match (self, levels) {
            // 2 levels orange and blue (blue = more uncertain), 3 levels green, red, blue.
            (Palette::Thesis, 1) => vec![BLUE],
            (Palette::Thesis, 2) => vec![ORANGE, BLUE],
            (Palette::Thesis, 3) => vec![GREEN, RED, BLUE],
            (Palette::Thesis, _) => vec![GREEN, ORANGE, RED, BLUE],
            (Palette::Distinct, 1) => vec![BLUE],
            (Palette::Distinct, 2) => vec![ORANGE, BLUE],
            (Palette::Distinct, 3) => vec![GREEN, RED, BLUE],
            (Palette::Distinct, _) => vec![hex(0xf0c800), hex(0x00a087), hex(0xe03010), hex(0x4030c0)],
            // Okabe and Ito: orange, blue; bluish green, vermillion, blue; then yellow.
            (Palette::OkabeIto, 1) => vec![hex(0x0072b2)],
            (Palette::OkabeIto, 2) => vec![hex(0xe69f00), hex(0x0072b2)],
            (Palette::OkabeIto, 3) => vec![hex(0x009e73), hex(0xd55e00), hex(0x0072b2)],
            (Palette::OkabeIto, _) => vec![hex(0xf0e442), hex(0x009e73), hex(0xd55e00), hex(0x0072b2)],
            (Palette::Mono, _) => {
                return (0..levels)
                    .map(|i| [MONO_GREY.0 + (MONO_GREY.1 - MONO_GREY.0) * Self::t(i, levels); 3])
                    .collect()
            }
        };
        pick.into_iter().cycle().take(levels).collect()
    }

    /// Each level's range of greys for its random texture (Fig. 5.6): the
    /// more uncertain, the darker and so the more prominent its strokes.
    pub fn grey_range(self, level: usize, levels: usize) -> (f32, f32) {
        match self {
            Palette::Thesis => {
                let t = if levels > 1 { level as f32 / (levels - 1) as f32 } else { 1.0 };
                let hi = 0.75 - 0.35 * t;
                (hi - 0.35, hi)
            }
            Palette::Mono => {
                let t = Self::t(level, levels);
                let hi = MONO_TEXTURE_HI.0 + (MONO_TEXTURE_HI.1 - MONO_TEXTURE_HI.0) * t;
                (hi * 0.5, hi)
            }
            _ if levels == 1 => (0.05, 0.4),
            // [0.05, 0.75] in equal parts with a gap between them.
            _ => {
                let width = 0.7 / levels as f32;
                let hi = 0.75 - width * level as f32;
                (hi - width + 0.03, hi)
            }
        }
    }
}

impl Palette {
    /// How much denser than the others' a level's hatching is: 1 but in
    /// black and white, where it grows with the uncertainty.
    pub fn density_scale(self, level: usize, levels: usize) -> f32 {
        match self {
            Palette::Mono => MONO_DENSITY.0 + (MONO_DENSITY.1 - MONO_DENSITY.0) * Self::t(level, levels),
            _ => 1.0,
        }
    }

    /// Where `level` lies from the least uncertain (0) to the most (1):
    /// evenly, but for 4 levels, whose middle two mono sets apart in
    /// CIEDE2000 lightness, and for 1, drawn halfway (mid greys, hatched
    /// and shaded, not black).
    fn t(level: usize, levels: usize) -> f32 {
        match levels {
            1 => 0.5,
            4 => [0.0, 0.36, 0.65, 1.0][level],
            _ => level as f32 / (levels - 1) as f32,
        }
    }
}

/// Mono's level greys, texture greys' tops and hatching densities, from
/// the least uncertain level to the most.
const MONO_GREY: (f32, f32) = (0.95, 0.0);
const MONO_TEXTURE_HI: (f32, f32) = (0.9, 0.15);
const MONO_DENSITY: (f32, f32) = (0.5, 10.0);

/// Thresholds `t` split values into levels: a value `v` is in level
/// `#{t_i <= v}`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Thresholds {
    pub values: Vec<f32>,
}

impl Thresholds {
    /// The number of levels.
    pub fn levels(&self) -> usize {
        self.values.len() + 1
    }

    pub fn level_of(&self, v: f32) -> usize {
        self.values.iter().filter(|&&t| t <= v).count()
    }

    pub fn sizes(&self, values: &[f32]) -> Vec<usize> {
        let mut sizes = vec![0; self.levels()];
        for &v in values {
            sizes[self.level_of(v)] += 1;
        }
        sizes
    }

    /// User thresholds: strictly increasing, at most `MAX_LEVELS - 1`.
    pub fn from_values(thresholds: Vec<f32>) -> Result<Self> {
        if thresholds.len() >= MAX_LEVELS {
            return Err(Error::Usage(format!(
                "{} thresholds make {} levels, but at most {MAX_LEVELS} are supported",
                thresholds.len(),
                thresholds.len() + 1
            )));
        }
        if thresholds.iter().any(|t| !t.is_finite()) || thresholds.windows(2).any(|w| w[0] >= w[1]) {
            return Err(Error::Usage("the thresholds must be finite and strictly increasing".into()));
        }
        Ok(Thresholds { values: thresholds })
    }

    /// One level per group, for values that are group indices.
    pub fn groups(groups: usize, ungrouped: usize) -> Result<Self> {
        let levels = groups + (ungrouped > 0) as usize;
        if !(1..=MAX_LEVELS).contains(&levels) {
            let none = match ungrouped {
                0 => String::new(),
                n => format!(" and {n} fibers in none (a level of their own)"),
            };
            return Err(Error::Usage(format!(
                "the file has {groups} groups{none}, but at most {MAX_LEVELS} levels are supported: pass --scalar or --thresholds"
            )));
        }
        Ok(Thresholds { values: (1..levels).map(|g| g as f32 - 0.5).collect() })
    }

    /// Thresholds at the quantiles of `values`, moved to the nearest value
    /// boundary so that no level is empty even when values repeat.
    pub fn quantiles(values: &[f32], levels: usize) -> Result<Self> {
        if !(1..=MAX_LEVELS).contains(&levels) {
            return Err(Error::Usage(format!("the number of levels must be 1 to {MAX_LEVELS}, not {levels}")));
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f32::total_cmp);
        // Positions where a new distinct value starts: candidate cuts.
        let cuts: Vec<usize> = (1..sorted.len()).filter(|&i| sorted[i] > sorted[i - 1]).collect();
        if cuts.len() + 1 < levels {
            let distinct = cuts.len() + 1;
            let values = if distinct == 1 { "value" } else { "values" };
            return Err(Error::Usage(format!(
                "the uncertainty has only {distinct} distinct {values}, too few for {levels} levels: pass --levels {distinct} or choose another --scalar"
            )));
        }
        let mut thresholds = Vec::with_capacity(levels - 1);
        let mut next = 0; // first cut still free
        for k in 1..levels {
            let target = k * sorted.len() / levels;
            let remaining = levels - 1 - k; // cuts the later thresholds still need
            let last = cuts.len() - 1 - remaining;
            let best = (next..=last).min_by_key(|&c| cuts[c].abs_diff(target)).expect("enough cuts remain");
            thresholds.push(sorted[cuts[best]]);
            next = best + 1;
        }
        Ok(Thresholds { values: thresholds })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mono_is_grey_and_darker_and_denser_with_the_uncertainty() {
        for levels in 2..=4 {
            let colors = Palette::Mono.colors(levels);
            assert!(colors.iter().all(|c| c[0] == c[1] && c[1] == c[2]), "{colors:?}");
            for i in 1..levels {
                assert!(colors[i][0] < colors[i - 1][0]);
                assert!(Palette::Mono.grey_range(i, levels).1 < Palette::Mono.grey_range(i - 1, levels).1);
                assert!(Palette::Mono.density_scale(i, levels) > Palette::Mono.density_scale(i - 1, levels));
            }
            assert_eq!(Palette::Distinct.density_scale(levels - 1, levels), 1.0);
        }
        // One level is drawn halfway, between the least and the most uncertain looks.
        let one = Palette::Mono.colors(1)[0][0];
        assert!(one > Palette::Mono.colors(2)[1][0] && one < Palette::Mono.colors(2)[0][0], "{one}");
    }

    #[test]
    fn quantiles_split_evenly_and_never_leave_a_level_empty() {
        let values: Vec<f32> = (0..100).map(|i| i as f32).collect();
        let l = Thresholds::quantiles(&values, 4).unwrap();
        assert_eq!(l.sizes(&values), vec![25, 25, 25, 25]);
        // Many repeats of the smallest value: the first cut must still leave level 0 non-empty.
        let mut skewed = vec![0.0; 90];
        skewed.extend((1..=10).map(|i| i as f32));
        let l = Thresholds::quantiles(&skewed, 3).unwrap();
        assert!(l.sizes(&skewed).iter().all(|&n| n > 0), "{:?}", l.sizes(&skewed));
        assert!(Thresholds::quantiles(&[1.0, 1.0, 2.0], 3).is_err());
    }

    #[test]
    fn thresholds_must_increase() {
        assert!(Thresholds::from_values(vec![0.5, 0.2]).is_err());
        assert_eq!(Thresholds::from_values(vec![0.2, 0.5]).unwrap().level_of(0.3), 1);
    }
}
