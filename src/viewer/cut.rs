//! The panel's slab and clip planes (`--slab`, `--clip`): a checkbox, a
//! plane and a slider each. The fibers are cut again, and their points
//! uploaded again, once a control is let go.

use egui::Ui;
use glam::Vec3;

use super::panel::{Action, WIDTH};
use crate::fibers::cut::{Clip, Cut, Side, Slab, MOST_CLIPS};
use crate::slices::Axis;

/// The controls: the slab and each clip, on or off, as they are set.
#[derive(Clone, Debug)]
pub struct CutState {
    pub slab: (bool, Slab),
    pub clips: [(bool, Clip); MOST_CLIPS],
}

impl CutState {
    /// The controls of `cut`; what it leaves off starts at `centre`, off.
    pub fn new(cut: &Cut, centre: Vec3) -> Self {
        let slab = Slab { axis: Axis::Axial, mm: centre.z, thickness: 10.0 };
        let axes = [Axis::Sagittal, Axis::Coronal, Axis::Axial];
        let clips = std::array::from_fn(|i| match cut.clips.get(i) {
            Some(&c) => (true, c),
            None => (false, Clip { axis: axes[i], mm: centre[axes[i].index()], keep: Side::Below }),
        });
        CutState { slab: cut.slab.map_or((false, slab), |s| (true, s)), clips }
    }

    /// The cut of the checked controls.
    pub fn cut(&self) -> Result<Cut, String> {
        let slab = self.slab.0.then_some(self.slab.1);
        Cut::new(slab, self.clips.iter().filter(|c| c.0).map(|c| c.1).collect())
    }

    /// Sets the slab (None: off).
    pub fn set_slab(&mut self, slab: Option<Slab>) {
        match slab {
            Some(s) => self.slab = (true, s),
            None => self.slab.0 = false,
        }
    }

    /// Turns on the first clip that is off, as `clip`; or every clip off
    /// (None). More than `MOST_CLIPS` are refused.
    pub fn add_clip(&mut self, clip: Option<Clip>) -> Result<(), String> {
        let Some(clip) = clip else {
            self.clips.iter_mut().for_each(|c| c.0 = false);
            return Ok(());
        };
        let free =
            self.clips.iter_mut().find(|c| !c.0).ok_or(format!("{MOST_CLIPS} clips are on: at most {MOST_CLIPS}"))?;
        *free = (true, clip);
        Ok(())
    }
}

/// A plane's choice; whether it changed.
fn plane(ui: &mut Ui, id: impl std::hash::Hash + std::fmt::Debug, axis: &mut Axis) -> bool {
    let was = *axis;
    egui::ComboBox::from_id_salt(id).width(80.0).selected_text(axis.name()).show_ui(ui, |ui| {
        for a in Axis::ALL {
            ui.selectable_value(axis, a, a.name());
        }
    });
    *axis != was
}

/// Whether a control was let go (or changed without a drag): the time to
/// act on it, not at every step of a drag.
pub(super) fn settled(r: &egui::Response) -> bool {
    r.drag_stopped() || (r.changed() && !r.dragged())
}

/// The slab's and clips' controls, within `bounds` (the model's); pushes
/// `Action::Cut` once one is let go.
pub fn show(ui: &mut Ui, c: &mut CutState, bounds: (Vec3, Vec3), actions: &mut Vec<Action>) {
    ui.separator();
    ui.label("Slab and clip planes");
    let mut settle = false;
    let range = |axis: Axis| bounds.0[axis.index()]..=bounds.1[axis.index()];
    let slider_width = WIDTH - 190.0;
    ui.horizontal(|ui| {
        settle |= settled(&ui.checkbox(&mut c.slab.0, "slab"));
        settle |= plane(ui, "slab plane", &mut c.slab.1.axis);
        ui.spacing_mut().slider_width = slider_width;
        let s = &mut c.slab.1;
        settle |= settled(&ui.add_enabled(c.slab.0, egui::Slider::new(&mut s.mm, range(s.axis)).suffix(" mm")));
    });
    ui.horizontal(|ui| {
        ui.spacing_mut().slider_width = WIDTH - 110.0;
        let thick = egui::Slider::new(&mut c.slab.1.thickness, 0.5..=60.0).text("thick").suffix(" mm");
        settle |= settled(&ui.add_enabled(c.slab.0, thick));
    });
    for (i, (on, clip)) in c.clips.iter_mut().enumerate() {
        ui.horizontal(|ui| {
            settle |= settled(&ui.checkbox(on, "clip"));
            settle |= plane(ui, ("clip plane", i), &mut clip.axis);
            let sign = if clip.keep == Side::Above { "+" } else { "-" };
            if ui.add_enabled(*on, egui::Button::new(sign)).on_hover_text("the side kept").clicked() {
                clip.keep = if clip.keep == Side::Above { Side::Below } else { Side::Above };
                settle = true;
            }
            ui.spacing_mut().slider_width = slider_width - 20.0;
            let slider = egui::Slider::new(&mut clip.mm, range(clip.axis)).suffix(" mm");
            settle |= settled(&ui.add_enabled(*on, slider));
        });
    }
    if settle {
        actions.push(Action::Cut);
    }
}
