//! A loaded model ready to draw: fibers, their uncertainty, the levels and
//! one tube mesh per level.

use std::sync::Arc;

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
    /// Shared, so that meshes can be rebuilt on another thread.
    pub fibers: Arc<Fibers>,
    pub uncertainty: Arc<Vec<f32>>,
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
        let mut scene = Scene {
            aabb: fibers.bounds(),
            fibers: Arc::new(fibers),
            uncertainty: Arc::new(uncertainty),
            source,
            levels,
            meshes: Vec::new(),
        };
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
        self.meshes = build_meshes(&self.fibers, &self.uncertainty, &self.levels, radius);
    }

    pub fn triangles(&self) -> usize {
        self.meshes.iter().map(TubeMesh::triangles).sum()
    }
}

/// One tube mesh per level: fiber `i` goes to the level of `uncertainty[i]`.
pub fn build_meshes(fibers: &Fibers, uncertainty: &[f32], levels: &Levels, radius: f32) -> Vec<TubeMesh> {
    let mut meshes = vec![TubeMesh::default(); levels.count()];
    for (i, &u) in uncertainty.iter().enumerate() {
        meshes[levels.level_of(u)].add_fiber(fibers.fiber(i), radius);
    }
    meshes
}
