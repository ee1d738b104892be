//! The viewer's selection by a sphere (`--include sphere:...` and
//! `--exclude sphere:...` placed by hand): with placing on, a click on a
//! shown slice puts the sphere's centre where the click's ray meets the
//! slice; the sphere keeps (or drops) the streamlines through it, beside
//! the command line's own regions. The model is loaded again with the new
//! selection on a worker thread; the view stays.

use egui::Ui;
use glam::{Mat4, Vec2, Vec3, Vec4};

use super::model::Job;
use super::panel::{Action, WIDTH};
use super::{load_model, Viewer};
use crate::camera::Camera;
use crate::fibers::selection::{Region, Selection};
use crate::slices::SliceAt;

/// Whether the sphere keeps or drops what passes through it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Include,
    Exclude,
}

/// The sphere's controls.
#[derive(Clone, Debug)]
pub struct SphereState {
    /// A click on a slice places the sphere.
    pub placing: bool,
    pub kind: Kind,
    pub radius: f32,
    /// Where it is; none until a click placed it.
    pub centre: Option<Vec3>,
}

impl Default for SphereState {
    fn default() -> Self {
        SphereState { placing: false, kind: Kind::Include, radius: 10.0, centre: None }
    }
}

impl SphereState {
    /// The sphere as a region, once placed.
    pub fn region(&self) -> Option<Region> {
        self.centre.map(|c| Region::Sphere { centre: c.as_dvec3(), radius: self.radius as f64 })
    }

    /// `base` (the command line's regions) with the sphere.
    pub fn selection(&self, base: &Selection) -> Selection {
        let mut selection = base.clone();
        match (self.region(), self.kind) {
            (Some(r), Kind::Include) => selection.include.push(r),
            (Some(r), Kind::Exclude) => selection.exclude.push(r),
            (None, _) => {}
        }
        selection
    }
}

/// Where the ray through `pixel` (window pixels of a `size` view) first
/// meets one of `slices` within `bounds` (the volume's), seen by `camera`.
pub fn pick(camera: &Camera, size: Vec2, pixel: Vec2, slices: &[SliceAt], bounds: (Vec3, Vec3)) -> Option<Vec3> {
    let mvp = Mat4::from_cols_array_2d(&camera.uniform(size.x / size.y).model_view_projection);
    let back = mvp.inverse();
    let ndc = (pixel + 0.5) / size * 2.0 - 1.0;
    let at = |z: f32| {
        let p = back * Vec4::new(ndc.x, ndc.y, z, 1.0);
        p.truncate() / p.w
    };
    let (near, far) = (at(0.0), at(1.0));
    let direction = far - near;
    let slack = 1e-3;
    slices
        .iter()
        .filter_map(|s| {
            let k = s.axis.index();
            let t = (s.mm - near[k]) / direction[k];
            let p = near + direction * t;
            let inside = (0..3).all(|a| a == k || (bounds.0[a] - slack..=bounds.1[a] + slack).contains(&p[a]));
            (t.is_finite() && t >= 0.0 && inside).then_some((t, p))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| p)
}

/// The sphere's controls; pushes `Action::Select` where the selection changes.
pub fn show(ui: &mut Ui, s: &mut SphereState, kept: &str, actions: &mut Vec<Action>) {
    ui.separator();
    ui.label("Selection by a sphere");
    ui.horizontal(|ui| {
        ui.checkbox(&mut s.placing, "place by clicking a slice");
    });
    let was = s.kind;
    ui.horizontal(|ui| {
        ui.radio_value(&mut s.kind, Kind::Include, "include");
        ui.radio_value(&mut s.kind, Kind::Exclude, "exclude");
    });
    ui.spacing_mut().slider_width = WIDTH - 110.0;
    let radius = ui.add(egui::Slider::new(&mut s.radius, 1.0..=40.0).text("radius").suffix(" mm"));
    if s.centre.is_some() && (super::cut::settled(&radius) || s.kind != was) {
        actions.push(Action::Select);
    }
    match s.centre {
        Some(c) => {
            ui.horizontal(|ui| {
                ui.small(format!("at ({:.1}, {:.1}, {:.1}) mm", c.x, c.y, c.z));
                if ui.button("Clear").clicked() {
                    s.centre = None;
                    actions.push(Action::Select);
                }
            });
        }
        None => {
            ui.small("not placed");
        }
    }
    if !kept.is_empty() {
        ui.small(kept);
    }
}

impl Viewer {
    /// A click at `pixel` in the view: places the sphere on the slice it
    /// meets, when placing is on.
    pub(super) fn click(&mut self, pixel: Vec2) {
        if !self.state.sphere.placing {
            return;
        }
        let e = self.view_extent();
        let slices = self.state.anatomy.wanted();
        let hit = self.anatomy.as_ref().and_then(|a| {
            let bounds = (a.bounds.0, a.bounds.1);
            pick(&self.camera, Vec2::new(e.width as f32, e.height as f32), pixel, &slices, bounds)
        });
        match hit {
            Some(centre) => {
                self.state.sphere.centre = Some(centre);
                self.select();
            }
            None => {
                self.state.error =
                    Some("the click met no slice: show a slice of a volume to place the sphere on".into())
            }
        }
    }

    /// Loads the model again with the command line's regions and the
    /// sphere, on a worker thread.
    pub(super) fn select(&mut self) {
        if self.loading {
            self.state.error = Some("a model is already loading".into());
            return;
        }
        let mut options = self.scene_options.clone();
        options.selection = self.state.sphere.selection(&self.base_selection);
        options.levels = Some(self.state.thresholds.levels());
        options.thresholds = None;
        self.state.busy = Some("selecting".into());
        self.loading = true;
        let (source, tx) = (self.source.clone(), self.jobs_tx.clone());
        std::thread::spawn(move || {
            let (file, tsf, model) = source;
            let loaded = load_model(file.as_deref(), tsf.as_deref(), model, &options).map(|(scene, _)| scene);
            let _ = tx.send(Job::Selected(loaded));
        });
    }
}

/// The sphere for the report: its centre (None: not placed), radius and kind.
pub fn report(s: &SphereState) -> serde_json::Value {
    let centre = s.centre.map(|c| [c.x, c.y, c.z]);
    let kind = if s.kind == Kind::Include { "include" } else { "exclude" };
    serde_json::json!({ "centre": centre, "radius": s.radius, "kind": kind, "placing": s.placing })
}
