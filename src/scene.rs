//! A loaded model ready to draw: the fibers, their uncertainty, and the
//! levels the thresholds split them into, each with its style (colour,
//! random texture, shown or not). The scene is the one source of the level
//! count: everything per level is kept here, indexed like `levels`. The
//! tubes are built on the GPU from the fibers' points (src/fibers/tubes.rs),
//! so new thresholds move fibers between levels without a new upload.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::fibers::cut::Cut;
use crate::fibers::levels::{Palette, Thresholds};
use crate::fibers::selection::{Kept, LevelsFrom, Selection};
use crate::fibers::tubes::{self, TubeSize};
use crate::fibers::uncertainty::{self, Source};
use crate::fibers::Fibers;
use crate::texture::{self, TextureParams};

#[derive(Clone, Debug)]
pub struct SceneOptions {
    /// Scalar to take the uncertainty from (see `uncertainty::uncertainty`).
    pub scalar: Option<String>,
    /// Levels at the quantiles of the uncertainty; none: one per TRX group,
    /// else 2.
    pub levels: Option<usize>,
    /// Explicit thresholds between levels; else quantiles.
    pub thresholds: Option<Vec<f32>>,
    /// Tube radius in millimetres; None: from the fibers' density
    /// (`Fibers::density_radius`).
    pub radius: Option<f32>,
    /// The share of the random texture's columns that hold dots.
    pub texture_density: f32,
    /// The levels' default colours and grey ranges.
    pub palette: Palette,
    /// The streamlines kept (`--include`, `--exclude`) and which ones the
    /// levels are computed on (`--levels-from`); default: all.
    pub selection: Selection,
    /// The slab and clip planes the tubes are cut by; default: none.
    pub cut: Cut,
}

impl SceneOptions {
    /// The pencil style's: tubes as wide as the fibers' density asks,
    /// sparser dots, distinct colours and grey ranges.
    pub fn pencil() -> Self {
        SceneOptions { radius: None, texture_density: 0.1, palette: Palette::Distinct, ..Default::default() }
    }
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions {
            scalar: None,
            levels: None,
            thresholds: None,
            radius: Some(0.35),
            texture_density: 0.35,
            palette: Palette::Thesis,
            selection: Selection::default(),
            cut: Cut::default(),
        }
    }
}

/// A level a frame draws: its index in the scene and its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drawn {
    pub index: usize,
    pub color: [f32; 3],
}

/// One uncertainty level.
#[derive(Clone, Debug)]
pub struct Level {
    pub color: [f32; 3],
    /// Its random texture (its grey range, Fig. 5.6).
    pub texture: TextureParams,
    pub shown: bool,
    pub fibers: usize,
    /// Of its fibers' tubes: sided, and round (`Settings::tubes`).
    pub triangles: usize,
    pub round_triangles: usize,
}

pub struct Scene {
    /// What it is called: its file's path, or the model's name.
    pub name: String,
    /// The seed of its levels' random textures.
    pub seed: u64,
    /// A volume whose slices may be drawn with the fibers.
    pub volume: Option<Arc<crate::slices::Anatomy>>,
    /// Shared with the viewer's loading thread.
    pub fibers: Arc<Fibers>,
    /// What the selection kept of the file's streamlines (None: no
    /// selection, all of them); its note is for the front end to print.
    pub kept: Option<Kept>,
    /// Each fiber's tube's size (no points: too few for a tube): its
    /// distinct points, less those level of detail drops, in the pieces
    /// the cut leaves.
    pub tubes: Vec<TubeSize>,
    /// Level of detail: points within this many millimetres of the
    /// polyline without them are dropped (0: none; `set_lod`).
    pub lod_mm: f32,
    /// The slab and clip planes the tubes are cut by (`set_cut`).
    pub cut: Cut,
    pub uncertainty: Arc<Vec<f32>>,
    pub source: Source,
    pub thresholds: Thresholds,
    /// Least uncertain first.
    pub levels: Vec<Level>,
    pub aabb: (Vec3, Vec3),
    pub radius: f32,
    /// Where the levels' default colours and grey ranges come from.
    pub palette: Palette,
    /// The share of the random textures' columns that hold dots.
    pub texture_density: f32,
    /// Identifies the fibers and radius, so that a renderer knows when its
    /// points are stale.
    model: u64,
    /// Changes whenever the levels or their textures do, so that a
    /// renderer knows its draws are stale.
    revision: u64,
}

/// The span of a brain's fibers in millimetres, about: outside a tenth
/// to ten times it, the file's units are likely not millimetres.
const BRAIN_MM: f32 = 150.0;

/// `radius`, at most a twentieth of the fibers' span, so that no tube is
/// wider than the model allows (a file in metres would otherwise be tube
/// interiors only); a warning where the span is not a brain's in
/// millimetres, or where the radius had to shrink.
fn scaled_radius(fibers: &mut Fibers, radius: f32) -> f32 {
    let (lo, hi) = fibers.bounds();
    let span = (hi - lo).length();
    if !(BRAIN_MM / 10.0..=BRAIN_MM * 10.0).contains(&span) {
        fibers.warnings.push(format!(
            "the fibers span {span:.3} mm, where a brain's fibers span about {BRAIN_MM} mm: are they in millimetres? (a file in metres or centimetres needs converting)"
        ));
    }
    let most = span / 20.0;
    if radius > most && span > 0.0 {
        fibers.warnings.push(format!(
            "tubes of radius {radius} mm would be wider than the fibers' span of {span:.3} mm allows: drawn {most:.3} mm"
        ));
        return most;
    }
    radius
}

/// The uncertainty of `fibers`, where it came from, and the thresholds
/// `options` ask for.
fn levels(fibers: &Fibers, options: &SceneOptions) -> Result<(Vec<f32>, Source, Thresholds)> {
    let (uncertainty, source) = uncertainty::uncertainty(fibers, options.scalar.as_deref())?;
    let thresholds = match (&options.thresholds, options.levels, &source) {
        (Some(t), _, _) => Thresholds::from_values(t.clone())?,
        (None, None, Source::Groups(_)) => {
            let groups = fibers.groups.len();
            Thresholds::groups(groups, uncertainty.iter().filter(|&&v| v as usize == groups).count())?
        }
        (None, n, _) => Thresholds::quantiles(&uncertainty, n.unwrap_or(2))?,
    };
    Ok((uncertainty, source, thresholds))
}

fn next_revision() -> u64 {
    static REVISION: AtomicU64 = AtomicU64::new(1);
    REVISION.fetch_add(1, Ordering::Relaxed)
}

impl Scene {
    /// The scene of `fibers`: those `options.selection` keeps, their
    /// uncertainty (QuickBundles' included, computed on the kept ones
    /// unless the levels are from all) and levels.
    pub fn new(fibers: Fibers, options: &SceneOptions) -> Result<Scene> {
        let kept = options.selection.keep(&fibers)?;
        let (mut fibers, uncertainty, source, thresholds) = match &kept {
            None => {
                let (uncertainty, source, thresholds) = levels(&fibers, options)?;
                (fibers, uncertainty, source, thresholds)
            }
            Some(kept) if kept.levels_from == LevelsFrom::All => {
                let (all, source, thresholds) = levels(&fibers, options)?;
                let uncertainty = kept.indices.iter().map(|&i| all[i]).collect();
                (fibers.subset(&kept.indices), uncertainty, source, thresholds)
            }
            Some(kept) => {
                let fibers = fibers.subset(&kept.indices);
                let (uncertainty, source, thresholds) = levels(&fibers, options)?;
                (fibers, uncertainty, source, thresholds)
            }
        };
        let cut = options.cut.clone();
        let tubes = (0..fibers.len()).map(|i| tubes::tube_size(fibers.fiber(i), 0.0, &cut)).collect();
        let radius = options.radius.unwrap_or_else(|| fibers.density_radius());
        let radius = scaled_radius(&mut fibers, radius);
        let mut scene = Scene {
            name: "the fibers".into(),
            seed: 1,
            volume: None,
            aabb: fibers.bounds(),
            tubes,
            lod_mm: 0.0,
            cut,
            fibers: Arc::new(fibers),
            kept,
            uncertainty: Arc::new(uncertainty),
            source,
            thresholds: Thresholds::default(),
            levels: Vec::new(),
            radius,
            palette: options.palette,
            texture_density: options.texture_density,
            model: next_revision(),
            revision: 0,
        };
        scene.set_levels(thresholds);
        Ok(scene)
    }

    /// Splits the fibers at `thresholds`. The levels keep their style
    /// where their number stays; else they get the default one for the
    /// new number.
    pub fn set_levels(&mut self, thresholds: Thresholds) {
        let count = thresholds.levels();
        if self.levels.len() != count {
            let colors = self.palette.colors(count);
            let textures = texture::level_textures(self.palette, self.texture_density, count);
            self.levels = (0..count)
                .map(|i| Level {
                    color: colors[i],
                    texture: textures[i],
                    shown: true,
                    fibers: 0,
                    triangles: 0,
                    round_triangles: 0,
                })
                .collect();
        }
        for level in &mut self.levels {
            (level.fibers, level.triangles, level.round_triangles) = (0, 0, 0);
        }
        for (&u, &size) in self.uncertainty.iter().zip(&self.tubes) {
            let level = &mut self.levels[thresholds.level_of(u)];
            level.fibers += 1;
            level.triangles += size.triangles();
            level.round_triangles += size.round_triangles();
        }
        self.thresholds = thresholds;
        self.revision = next_revision();
    }

    /// Drops the points within `tolerance` millimetres of the polyline
    /// without them (0: none), for every fiber; its points are then
    /// another model (uploaded again).
    pub fn set_lod(&mut self, tolerance: f32) {
        self.set_tubes(tolerance, self.cut.clone());
    }

    /// Cuts the tubes by `cut`'s slab and clip planes (none: whole); its
    /// points are then another model (uploaded again).
    pub fn set_cut(&mut self, cut: Cut) {
        self.set_tubes(self.lod_mm, cut);
    }

    /// `set_lod` and `set_cut` at once; nothing changes where both are as
    /// they were.
    pub fn set_tubes(&mut self, tolerance: f32, cut: Cut) {
        if (tolerance, &cut) != (self.lod_mm, &self.cut) {
            (self.lod_mm, self.cut) = (tolerance, cut);
            self.measure_tubes();
        }
    }

    /// The tubes' sizes for the level of detail and the cut.
    fn measure_tubes(&mut self) {
        use rayon::prelude::*;
        let (fibers, tolerance, cut) = (&self.fibers, self.lod_mm, &self.cut);
        self.tubes =
            (0..fibers.len()).into_par_iter().map(|i| tubes::tube_size(fibers.fiber(i), tolerance, cut)).collect();
        self.model = next_revision();
        self.set_levels(self.thresholds.clone());
    }

    /// What the cut left, for a front end to print (None: no cut): "slab
    /// axial:-30:6: 1,234 of 36,763 streamlines drawn, in 2,345 pieces".
    pub fn cut_note(&self) -> Option<String> {
        if self.cut.is_empty() {
            return None;
        }
        let drawn = self.tubes.iter().filter(|t| t.pieces > 0).count();
        let pieces: u64 = self.tubes.iter().map(|t| t.pieces as u64).sum();
        let n = |v: u64| crate::fibers::selection::thousands(v as usize);
        Some(format!(
            "{}: {} of {} streamlines drawn, in {} pieces",
            self.cut,
            n(drawn as u64),
            n(self.tubes.len() as u64),
            n(pieces)
        ))
    }

    /// The level fiber `i` is in.
    pub fn level_of(&self, i: usize) -> usize {
        self.thresholds.level_of(self.uncertainty[i])
    }

    /// Gives the levels `colors` (one per level, if any are given) and
    /// hides the levels in `hidden` (1-based), as the command line asks.
    pub fn style(&mut self, colors: &[[f32; 3]], hidden: &[usize]) -> Result<()> {
        let n = self.levels.len();
        if !colors.is_empty() {
            if colors.len() != n {
                return Err(Error::Usage(format!("{} --color given for {n} levels: give one per level", colors.len())));
            }
            for (level, &c) in self.levels.iter_mut().zip(colors) {
                level.color = c;
            }
        }
        for &i in hidden {
            if !(1..=n).contains(&i) {
                return Err(Error::Usage(format!("--disable-level {i}: the levels are 1 to {n}")));
            }
            self.levels[i - 1].shown = false;
        }
        Ok(())
    }

    /// The levels a frame draws: shown and with triangles.
    pub fn drawn(&self) -> Vec<Drawn> {
        self.levels
            .iter()
            .enumerate()
            .filter(|(_, l)| l.shown && l.triangles > 0)
            .map(|(index, l)| Drawn { index, color: l.color })
            .collect()
    }

    /// The levels without triangles (no fibers, or only degenerate ones), 0-based.
    pub fn empty_levels(&self) -> Vec<usize> {
        (0..self.levels.len()).filter(|&i| self.levels[i].triangles == 0).collect()
    }

    /// Its sided tubes' triangles.
    pub fn triangles(&self) -> usize {
        self.levels.iter().map(|l| l.triangles).sum()
    }

    /// Its triangles as `tubes`.
    pub fn triangles_for(&self, tubes: crate::settings::Tubes) -> usize {
        match tubes {
            crate::settings::Tubes::Sided => self.triangles(),
            crate::settings::Tubes::Round => self.levels.iter().map(|l| l.round_triangles).sum(),
        }
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }

    pub fn model(&self) -> u64 {
        self.model
    }
}
