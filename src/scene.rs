//! A loaded model ready to draw: the fibers, their uncertainty, and the
//! levels the thresholds split them into, each with its style (colour,
//! random texture, shown or not) and its tube mesh. The scene is the one
//! source of the level count: everything per level is kept here, indexed
//! like `levels`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::fibers::levels::{self, Thresholds};
use crate::fibers::tubes::TubeMesh;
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
    /// Tube radius in millimetres.
    pub radius: f32,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions { scalar: None, levels: None, thresholds: None, radius: 0.35 }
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
    pub mesh: TubeMesh,
}

pub struct Scene {
    /// Shared, so that meshes can be rebuilt on another thread.
    pub fibers: Arc<Fibers>,
    pub uncertainty: Arc<Vec<f32>>,
    pub source: Source,
    pub thresholds: Thresholds,
    /// Least uncertain first.
    pub levels: Vec<Level>,
    pub aabb: (Vec3, Vec3),
    pub radius: f32,
    /// Changes whenever the meshes or textures do, so that a renderer
    /// knows its upload is stale.
    revision: u64,
}

fn next_revision() -> u64 {
    static REVISION: AtomicU64 = AtomicU64::new(1);
    REVISION.fetch_add(1, Ordering::Relaxed)
}

impl Scene {
    pub fn new(fibers: Fibers, options: &SceneOptions) -> Result<Scene> {
        let (uncertainty, source) = uncertainty::uncertainty(&fibers, options.scalar.as_deref())?;
        let thresholds = match (&options.thresholds, options.levels, &source) {
            (Some(t), _, _) => Thresholds::from_values(t.clone())?,
            (None, None, Source::Groups(names)) => Thresholds::groups(names.len())?,
            (None, n, _) => Thresholds::quantiles(&uncertainty, n.unwrap_or(2))?,
        };
        let mut scene = Scene {
            aabb: fibers.bounds(),
            fibers: Arc::new(fibers),
            uncertainty: Arc::new(uncertainty),
            source,
            thresholds: Thresholds::default(),
            levels: Vec::new(),
            radius: options.radius,
            revision: 0,
        };
        scene.set_levels(thresholds);
        Ok(scene)
    }

    /// Splits the fibers at `thresholds` and builds their tubes (thesis 5.3).
    pub fn set_levels(&mut self, thresholds: Thresholds) {
        let meshes = build_meshes(&self.fibers, &self.uncertainty, &thresholds, self.radius);
        self.set_meshes(thresholds, meshes);
    }

    /// Takes `meshes` built for `thresholds` (by `build_meshes`, perhaps on
    /// another thread). The levels keep their style where their number
    /// stays; else they get the default one for the new number.
    pub fn set_meshes(&mut self, thresholds: Thresholds, meshes: Vec<TubeMesh>) {
        let count = thresholds.levels();
        assert_eq!(meshes.len(), count, "one mesh per level");
        let sizes = thresholds.sizes(&self.uncertainty);
        if self.levels.len() != count {
            let colors = levels::default_colors(count);
            let textures = texture::level_textures(count);
            self.levels = (0..count)
                .map(|i| Level {
                    color: colors[i],
                    texture: textures[i],
                    shown: true,
                    fibers: 0,
                    mesh: TubeMesh::default(),
                })
                .collect();
        }
        for ((level, mesh), fibers) in self.levels.iter_mut().zip(meshes).zip(sizes) {
            level.mesh = mesh;
            level.fibers = fibers;
        }
        self.thresholds = thresholds;
        self.revision = next_revision();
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
            .filter(|(_, l)| l.shown && l.mesh.triangles() > 0)
            .map(|(index, l)| Drawn { index, color: l.color })
            .collect()
    }

    /// The levels without triangles (no fibers, or only degenerate ones), 0-based.
    pub fn empty_levels(&self) -> Vec<usize> {
        (0..self.levels.len()).filter(|&i| self.levels[i].mesh.triangles() == 0).collect()
    }

    pub fn triangles(&self) -> usize {
        self.levels.iter().map(|l| l.mesh.triangles()).sum()
    }

    pub fn revision(&self) -> u64 {
        self.revision
    }
}

/// One tube mesh per level: fiber `i` goes to the level of `uncertainty[i]`.
pub fn build_meshes(fibers: &Fibers, uncertainty: &[f32], thresholds: &Thresholds, radius: f32) -> Vec<TubeMesh> {
    let mut meshes = vec![TubeMesh::default(); thresholds.levels()];
    for (i, &u) in uncertainty.iter().enumerate() {
        meshes[thresholds.level_of(u)].add_fiber(fibers.fiber(i), radius);
    }
    meshes
}
