//! How a slice's voxel values become colours: the colour maps, the
//! window (given, or the volume's percentiles) and the slices' style.

/// How voxel values become colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Colormap {
    /// Black to white.
    #[default]
    Grey,
    /// Black, red, yellow, white.
    Hot,
    /// matplotlib's viridis (perceptually uniform, colour-blind safe).
    Viridis,
}

/// matplotlib's viridis at 0, 1/8, ..., 1.
pub(super) const VIRIDIS: [[f32; 3]; 9] = [
    [0.2670, 0.0049, 0.3294],
    [0.2788, 0.1755, 0.4834],
    [0.2297, 0.3224, 0.5457],
    [0.1727, 0.4488, 0.5579],
    [0.1276, 0.5669, 0.5506],
    [0.1539, 0.6802, 0.5042],
    [0.3607, 0.7860, 0.3878],
    [0.6681, 0.8620, 0.1963],
    [0.9932, 0.9062, 0.1439],
];

impl Colormap {
    /// The colour of `t` in 0..1.
    pub fn color(self, t: f32) -> [f32; 3] {
        let t = t.clamp(0.0, 1.0);
        match self {
            Colormap::Grey => [t; 3],
            Colormap::Hot => [(3.0 * t).min(1.0), (3.0 * t - 1.0).clamp(0.0, 1.0), (3.0 * t - 2.0).max(0.0)],
            Colormap::Viridis => {
                let x = t * 8.0;
                let i = (x.floor() as usize).min(7);
                let f = x - i as f32;
                std::array::from_fn(|c| VIRIDIS[i][c] * (1.0 - f) + VIRIDIS[i + 1][c] * f)
            }
        }
    }
}

/// How the slices look.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceStyle {
    /// The values shown black and white (the colour map's ends); None: the
    /// 2nd and 98th percentiles of the volume's voxels that hold data.
    pub window: Option<(f32, f32)>,
    pub colormap: Colormap,
    /// 1: the slice hides the fibers behind it; less: its colours are
    /// mixed by this over what is behind it, fibers or background.
    pub opacity: f32,
}

impl Default for SliceStyle {
    fn default() -> Self {
        SliceStyle { window: None, colormap: Colormap::Grey, opacity: 1.0 }
    }
}

/// A window as `LOW:HIGH`.
pub fn parse_window(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("'{s}' is not a window LOW:HIGH of two numbers, LOW below HIGH");
    let (lo, hi) = s.split_once(':').ok_or_else(bad)?;
    let (lo, hi): (f32, f32) = (lo.trim().parse().map_err(|_| bad())?, hi.trim().parse().map_err(|_| bad())?);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(bad());
    }
    Ok((lo, hi))
}

/// The window of a volume whose 2nd and 98th percentiles of the voxels
/// that hold data are `lo` and `hi`. Where they are equal (a constant
/// volume), a window about that value, as wide as a thousandth of it
/// (at least 1), so that its ends stay apart in f32 at any magnitude and
/// the value shows as the colour map's middle.
pub(super) fn default_window(lo: f32, hi: f32) -> (f32, f32) {
    if lo < hi {
        return (lo, hi);
    }
    let half = (lo.abs() as f64 * 1e-3).max(0.5);
    let end = |x: f64| x.clamp(-f32::MAX as f64, f32::MAX as f64) as f32;
    (end(lo as f64 - half), end(lo as f64 + half))
}

/// Where `value` falls in `window`: 0 at its low end, 1 at its high end,
/// worked out in f64 so that a narrow window of large values keeps its
/// steps; a window without width puts its own value at the middle.
pub(super) fn level(value: f32, (lo, hi): (f32, f32)) -> f32 {
    let (v, lo, hi) = (value as f64, lo as f64, hi as f64);
    if hi > lo {
        ((v - lo) / (hi - lo)) as f32
    } else if v < lo {
        0.0
    } else if v > lo {
        1.0
    } else {
        0.5
    }
}
