//! A loaded model ready to draw: fibers, their uncertainty, the levels and
//! one tube mesh per level.

use glam::Vec3;

use crate::error::Result;
use crate::fibers::levels::Levels;
use crate::fibers::tubes::TubeMesh;
use crate::fibers::uncertainty::{self, Source};
use crate::fibers::Fibers;

#[derive(Clone, Debug)]
pub struct SceneOptions {
    /// Scalar to take the uncertainty from (see `uncertainty::uncertainty`).
    pub scalar: Option<String>,
    pub levels: usize,
    /// Explicit thresholds between levels; else quantiles.
    pub thresholds: Option<Vec<f32>>,
    /// Tube radius in millimetres.
    pub radius: f32,
}

impl Default for SceneOptions {
    fn default() -> Self {
        SceneOptions { scalar: None, levels: 2, thresholds: None, radius: 0.35 }
    }
}

pub struct Scene {
    pub fibers: Fibers,
    pub uncertainty: Vec<f32>,
    pub source: Source,
    pub levels: Levels,
    pub meshes: Vec<TubeMesh>,
    pub aabb: (Vec3, Vec3),
}

impl Scene {
    pub fn new(fibers: Fibers, options: &SceneOptions) -> Result<Scene> {
        let (uncertainty, source) = uncertainty::uncertainty(&fibers, options.scalar.as_deref())?;
        let levels = match (&options.thresholds, &source) {
            (Some(t), _) => Levels::from_thresholds(t.clone())?,
            (None, Source::Groups(names)) => Levels::groups(names.len())?,
            (None, _) => Levels::quantiles(&uncertainty, options.levels)?,
        };
        let mut scene = Scene { aabb: fibers.bounds(), fibers, uncertainty, source, levels, meshes: Vec::new() };
        scene.rebuild_meshes(options.radius);
        Ok(scene)
    }

    /// Replaces the levels and rebuilds the meshes.
    pub fn set_levels(&mut self, levels: Levels, radius: f32) {
        self.levels = levels;
        self.rebuild_meshes(radius);
    }

    /// Distributes the fibers into one tube mesh per level (thesis 5.3).
    pub fn rebuild_meshes(&mut self, radius: f32) {
        self.meshes = vec![TubeMesh::default(); self.levels.count()];
        for (i, &u) in self.uncertainty.iter().enumerate() {
            self.meshes[self.levels.level_of(u)].add_fiber(self.fibers.fiber(i), radius);
        }
    }

    pub fn triangles(&self) -> usize {
        self.meshes.iter().map(TubeMesh::triangles).sum()
    }
}
