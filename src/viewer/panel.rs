//! The plugin's panel (thesis Appendix A) in egui: the model, shaders,
//! timings, the confidence histogram with its thresholds, the levels and
//! their colours, the passes' settings, the background and screenshots.

use std::path::PathBuf;

use egui::{Color32, RichText, Sense, Stroke, Ui};

use crate::fibers::levels::{Palette, Thresholds};
use crate::gpu::PassTime;
use crate::scene::{Level, Scene};
use crate::settings::{ColorBy, Mode, Settings};
use crate::slices::{Anatomy, Axis, Colormap, SliceAt, SliceStyle};

/// The panel's width in points.
pub const WIDTH: f32 = 320.0;
const HISTOGRAM_BINS: usize = 48;

/// The keyboard, as the panel and `--help` list it.
pub const KEYS: &str = "\
R          reset the view
S          SSAO on/off
K          kernel 5x5 / 7x7
M          mode thesis / fused
1 to 4     show/hide level 1 to 4
+ / -      one level more / fewer
F5         reload shaders
F12        screenshot
H          hide/show the panel
Q, Esc     quit";

/// The mouse, as in DTITool.
pub const MOUSE: &str = "\
left drag          rotate (arcball)
shift + left drag  pan
ctrl + left drag   rotate about the view axis
wheel              zoom";

/// The controls for `view --help`.
pub fn help() -> String {
    let indent = |text: &str| text.lines().map(|l| format!("  {l}\n")).collect::<String>();
    format!("Mouse:\n{}Keys:\n{}Drop a fiber file onto the window to open it.", indent(MOUSE), indent(KEYS))
}

/// What the panel asks for that takes more than changing a setting.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    Load(PathBuf),
    LoadVolume(PathBuf),
    /// Shows another 3-D volume of the loaded 4-D (to 7-D) volume.
    VolumeIndex(usize),
    /// Cuts the fibers by the slab and clips the panel has on.
    Cut,
    /// Loads the model again with the sphere's selection.
    Select,
    ReloadShaders,
    LevelCount(usize),
    Thresholds(Vec<f32>),
    Screenshot,
    ResetView,
}

/// The uncertainty values binned over their range.
#[derive(Clone, Debug, Default)]
pub struct Histogram {
    pub bins: Vec<usize>,
    pub lo: f32,
    pub hi: f32,
}

impl Histogram {
    pub fn new(values: &[f32]) -> Self {
        let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let (lo, hi) = if lo.is_finite() && hi > lo { (lo, hi) } else { (0.0, 1.0) };
        let mut bins = vec![0; HISTOGRAM_BINS];
        for &v in values {
            let b = ((v - lo) / (hi - lo) * HISTOGRAM_BINS as f32) as usize;
            bins[b.min(HISTOGRAM_BINS - 1)] += 1;
        }
        Histogram { bins, lo, hi }
    }
}

/// Everything the panel shows and edits besides the scene's levels.
pub struct State {
    pub settings: Settings,
    /// The thresholds asked for: the scene's, or ones whose tubes are being built.
    pub thresholds: Thresholds,
    /// Fibers per level under `thresholds` (updated as soon as a threshold moves).
    pub level_counts: Vec<usize>,
    pub histogram: Histogram,
    /// The scene's palette: the colours of a new number of levels.
    pub palette: Palette,
    pub model: String,
    pub fibers: usize,
    /// Triangles of the meshes on the GPU.
    pub triangles: usize,
    pub load_path: String,
    /// The last failure to load a model, change the levels or reload the shaders.
    pub error: Option<String>,
    /// A line about the last thing done (screenshot written, shaders reloaded).
    pub note: String,
    /// Work running in the background (loading a model).
    pub busy: Option<String>,
    pub device: String,
    pub present_mode: String,
    /// Frames per second over the last second, and the last measured frame.
    pub fps: f64,
    pub gpu_ms: Option<f64>,
    pub passes: Vec<PassTime>,
    pub screenshot_path: String,
    pub screenshot_size: [u32; 2],
    /// Render the screenshot offscreen at `screenshot_size` instead of the view's size.
    pub screenshot_offscreen: bool,
    /// Take the whole window, panel included, instead of the view.
    pub screenshot_window: bool,
    pub overwrite: bool,
    /// Redraw all the time (for the FPS) or only when something changes.
    pub continuous: bool,
    pub visible: bool,
    pub anatomy: AnatomyState,
    pub cut: super::cut::CutState,
    pub sphere: super::select::SphereState,
    /// What the selection kept ("kept 12 of 98 streamlines"), or nothing.
    pub kept: String,
    /// The model's bounds, the cut's sliders' ranges.
    pub bounds: (glam::Vec3, glam::Vec3),
}

/// A loaded volume as the panel shows it: its name, its world bounds and
/// its values' range.
pub type LoadedVolume = (String, (glam::Vec3, glam::Vec3), (f32, f32));

/// The anatomy controls: the volume, which 3-D volume of a 4-D one, a
/// checkbox and a position per slice (in `Axis::ALL`'s order), the
/// window, colour map and opacity.
#[derive(Clone, Debug, Default)]
pub struct AnatomyState {
    pub path: String,
    pub loaded: Option<LoadedVolume>,
    /// The loaded volume's file.
    pub file: PathBuf,
    /// The 3-D volume shown (the slider's while it is dragged), and how
    /// many the file holds.
    pub index: usize,
    pub volume_count: usize,
    pub shown: [bool; 3],
    pub mm: [f32; 3],
    pub style: SliceStyle,
}

impl AnatomyState {
    /// The controls for a newly loaded `anatomy` named `name`: the slices
    /// of `list` shown (the three through its centre where empty), the
    /// style's window or the volume's default.
    pub fn loaded(&mut self, name: String, anatomy: &Anatomy, list: &[SliceAt], style: SliceStyle) {
        let values = anatomy.volume.voxels.iter().filter(|v| v.is_finite());
        let range = values.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let centre = anatomy.centre_slices();
        let list = if list.is_empty() { &centre[..] } else { list };
        for (i, axis) in Axis::ALL.iter().enumerate() {
            let at = list.iter().find(|s| s.axis == *axis);
            self.shown[i] = at.is_some();
            self.mm[i] = at.map_or(centre[i].mm, |s| s.mm);
        }
        let window = style.window.unwrap_or(anatomy.default_window);
        self.style = SliceStyle { window: Some(window), ..style };
        // The window's controls reach the window kept from another 3-D volume.
        let range = (range.0.min(window.0), range.1.max(window.1));
        self.loaded = Some((name, anatomy.bounds, range));
        (self.index, self.volume_count) = (anatomy.index, anatomy.volume_count());
    }

    /// The slices asked for.
    pub fn wanted(&self) -> Vec<SliceAt> {
        Axis::ALL
            .iter()
            .enumerate()
            .filter(|(i, _)| self.shown[*i])
            .map(|(i, &axis)| SliceAt { axis, mm: self.mm[i] })
            .collect()
    }
}

impl State {
    pub fn new(
        scene: &Scene,
        model: String,
        options: &super::Options,
        device: &str,
        present_mode: ash::vk::PresentModeKHR,
    ) -> Self {
        State {
            level_counts: scene.thresholds.sizes(&scene.uncertainty),
            histogram: Histogram::new(&scene.uncertainty),
            thresholds: scene.thresholds.clone(),
            palette: scene.palette,
            model,
            fibers: scene.fibers.len(),
            triangles: scene.triangles_for(options.settings.tubes),
            settings: options.settings.clone(),
            load_path: options.file.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
            error: None,
            note: String::new(),
            busy: None,
            device: device.to_string(),
            present_mode: format!("{present_mode:?}"),
            fps: 0.0,
            gpu_ms: None,
            passes: Vec::new(),
            screenshot_path: super::free_screenshot_name(),
            screenshot_size: [1920, 1080],
            screenshot_offscreen: false,
            screenshot_window: false,
            overwrite: false,
            continuous: true,
            visible: true,
            anatomy: AnatomyState {
                path: options.volume.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
                ..Default::default()
            },
            cut: super::cut::CutState::new(&scene.cut, (scene.aabb.0 + scene.aabb.1) / 2.0),
            sphere: Default::default(),
            kept: scene.kept.as_ref().map_or(String::new(), |k| k.note()),
            bounds: scene.aabb,
        }
    }

    /// The colour of each level under `thresholds`: the scene's where its
    /// levels are those, else the defaults for their number.
    fn colors(&self, levels: &[Level]) -> Vec<[f32; 3]> {
        if levels.len() == self.thresholds.levels() {
            levels.iter().map(|l| l.color).collect()
        } else {
            self.palette.colors(self.thresholds.levels())
        }
    }
}

fn color32([r, g, b]: [f32; 3]) -> Color32 {
    Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// A colour button for display values in 0..1 (what the passes write).
fn srgb_button(ui: &mut Ui, rgb: &mut [f32; 3]) {
    let mut bytes = rgb.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    if ui.color_edit_button_srgb(&mut bytes).changed() {
        *rgb = bytes.map(|b| b as f32 / 255.0);
    }
}

/// Draws the panel on the right, editing `state` and the scene's
/// `levels` (shown, colour); returns what was asked for.
pub fn show(ui: &mut Ui, state: &mut State, levels: &mut [Level]) -> Vec<Action> {
    let mut actions = Vec::new();
    let frame = egui::Frame::side_top_panel(ui.style()).inner_margin(egui::Margin::symmetric(10, 8));
    egui::Panel::right("fiberpencil panel").exact_size(WIDTH).resizable(false).frame(frame).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            model_and_timings(ui, state, &mut actions);
            levels_and_passes(ui, state, levels, &mut actions);
            anatomy(ui, &mut state.anatomy, &mut actions);
            super::cut::show(ui, &mut state.cut, state.bounds, &mut actions);
            super::select::show(ui, &mut state.sphere, &state.kept, &mut actions);
            screenshots(ui, state, &mut actions);
        });
    });
    actions
}

fn model_and_timings(ui: &mut Ui, state: &mut State, actions: &mut Vec<Action>) {
    ui.heading("fiberpencil");
    ui.label(format!("{}: {} fibers, {} triangles", state.model, state.fibers, state.triangles));
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut state.load_path).desired_width(WIDTH - 100.0).hint_text("fiber file"));
        if ui.button("Load").clicked() && !state.load_path.trim().is_empty() {
            actions.push(Action::Load(PathBuf::from(state.load_path.trim())));
        }
    });
    ui.small("or drop a file onto the window");
    if ui.button("Reload shaders (F5)").clicked() {
        actions.push(Action::ReloadShaders);
    }
    if let Some(busy) = &state.busy {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(busy);
        });
    }
    if let Some(error) = &state.error {
        ui.label(RichText::new(error).monospace().color(Color32::from_rgb(200, 30, 30)));
    }
    if !state.note.is_empty() {
        ui.small(&state.note);
    }

    ui.separator();
    ui.label(RichText::new(format!("{:.1} FPS", state.fps)).strong());
    ui.small(format!("{} ({})", state.device, state.present_mode));
    match state.gpu_ms {
        Some(total) => {
            egui::Grid::new("passes").num_columns(2).show(ui, |ui| {
                for p in &state.passes {
                    ui.monospace(&p.name);
                    ui.monospace(format!("{:8.3} ms", p.ms));
                    ui.end_row();
                }
                ui.monospace("frame (GPU)");
                ui.monospace(format!("{total:8.3} ms"));
                ui.end_row();
            });
        }
        None => {
            ui.small("no GPU timestamps on this device");
        }
    }
    ui.checkbox(&mut state.continuous, "redraw continuously");
}

fn levels_and_passes(ui: &mut Ui, state: &mut State, levels: &mut [Level], actions: &mut Vec<Action>) {
    ui.separator();
    ui.label("Confidence histogram: drag the thresholds");
    if let Some(thresholds) = histogram(ui, state, &state.colors(levels)) {
        actions.push(Action::Thresholds(thresholds));
    }
    let mut count = state.thresholds.levels();
    ui.horizontal(|ui| {
        ui.label("levels");
        for n in 1..=crate::fibers::levels::MAX_LEVELS {
            ui.radio_value(&mut count, n, n.to_string());
        }
    });
    if count != state.thresholds.levels() {
        actions.push(Action::LevelCount(count));
    }
    for (i, fibers) in state.level_counts.iter().enumerate() {
        ui.horizontal(|ui| {
            if let Some(level) = levels.get_mut(i) {
                ui.checkbox(&mut level.shown, format!("level {}", i + 1));
                srgb_button(ui, &mut level.color);
            }
            ui.label(format!("{fibers} fibers"));
        });
    }
    let mono = state.palette == Palette::Mono;
    let s = &mut state.settings;

    ui.separator();
    ui.checkbox(&mut s.ssao, "SSAO (S)");
    ui.horizontal(|ui| {
        ui.label("kernel (K)");
        ui.radio_value(&mut s.kernel_size, 2, "5x5");
        ui.radio_value(&mut s.kernel_size, 3, "7x7");
    });
    s.outline_size = s.outline_size.min(s.kernel_size);
    ui.horizontal(|ui| {
        ui.label("mode (M)");
        ui.radio_value(&mut s.mode, Mode::Thesis, "thesis");
        ui.radio_value(&mut s.mode, Mode::Fused, "fused");
    });
    ui.horizontal(|ui| {
        ui.label("colour by");
        ui.radio_value(&mut s.color_by, ColorBy::Level, "level");
        // --palette mono draws in greys only.
        ui.add_enabled_ui(!mono, |ui| ui.radio_value(&mut s.color_by, ColorBy::Direction, "direction (RAS: RGB)"));
    });
    ui.horizontal(|ui| {
        ui.label("background");
        srgb_button(ui, &mut s.background);
    });
    if ui.button("Reset view (R)").clicked() {
        actions.push(Action::ResetView);
    }
}

fn anatomy(ui: &mut Ui, a: &mut AnatomyState, actions: &mut Vec<Action>) {
    ui.separator();
    ui.label("Anatomy behind the fibers");
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut a.path).desired_width(WIDTH - 100.0).hint_text("NIfTI volume"));
        if ui.button("Load").clicked() && !a.path.trim().is_empty() {
            actions.push(Action::LoadVolume(PathBuf::from(a.path.trim())));
        }
    });
    let Some((name, bounds, range)) = a.loaded.clone() else { return };
    ui.small(name);
    if a.volume_count > 1 {
        let slider = egui::Slider::new(&mut a.index, 0..=a.volume_count - 1).text("volume");
        let moved = ui.add(slider);
        // Read from the file once the slider is let go, not at every step of a drag.
        if super::cut::settled(&moved) {
            actions.push(Action::VolumeIndex(a.index));
        }
    }
    for (i, axis) in Axis::ALL.iter().enumerate() {
        let k = axis.index();
        ui.horizontal(|ui| {
            ui.checkbox(&mut a.shown[i], axis.name());
            let slider = egui::Slider::new(&mut a.mm[i], bounds.0[k]..=bounds.1[k]).suffix(" mm").step_by(0.5);
            ui.add_enabled(a.shown[i], slider);
        });
    }
    let (lo, hi) = a.style.window.get_or_insert(range);
    let speed = (range.1 - range.0).max(1e-6) / 200.0;
    ui.horizontal(|ui| {
        ui.label("window");
        ui.add(egui::DragValue::new(lo).speed(speed).range(range.0..=*hi));
        ui.add(egui::DragValue::new(hi).speed(speed).range(*lo..=range.1));
    });
    if *lo >= *hi {
        *hi = *lo + speed;
    }
    ui.horizontal(|ui| {
        ui.label("colours");
        ui.radio_value(&mut a.style.colormap, Colormap::Grey, "grey");
        ui.radio_value(&mut a.style.colormap, Colormap::Hot, "hot");
        ui.radio_value(&mut a.style.colormap, Colormap::Viridis, "viridis");
    });
    ui.add(egui::Slider::new(&mut a.style.opacity, 0.0..=1.0).text("opacity"));
}

fn screenshots(ui: &mut Ui, state: &mut State, actions: &mut Vec<Action>) {
    ui.separator();
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut state.screenshot_path).desired_width(WIDTH - 150.0));
        if ui.button("Screenshot (F12)").clicked() {
            actions.push(Action::Screenshot);
        }
    });
    ui.horizontal(|ui| {
        ui.checkbox(&mut state.screenshot_offscreen, "offscreen at");
        let [w, h] = &mut state.screenshot_size;
        ui.add(egui::DragValue::new(w).range(1..=16384));
        ui.label("x");
        ui.add(egui::DragValue::new(h).range(1..=16384));
    });
    ui.checkbox(&mut state.screenshot_window, "whole window, panel included");
    ui.checkbox(&mut state.overwrite, "overwrite an existing file");

    ui.separator();
    ui.collapsing("Controls", |ui| {
        ui.monospace(MOUSE);
        ui.monospace(KEYS);
    });
}

/// The histogram of the uncertainty with one handle per threshold; the
/// new thresholds when one was dragged.
fn histogram(ui: &mut Ui, state: &State, colors: &[[f32; 3]]) -> Option<Vec<f32>> {
    let h = &state.histogram;
    let width = ui.available_width();
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 90.0), Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    let x_of = |v: f32| rect.left() + (v - h.lo) / (h.hi - h.lo) * rect.width();
    let value_of = |x: f32| h.lo + (x - rect.left()) / rect.width() * (h.hi - h.lo);
    let tallest = h.bins.iter().copied().max().unwrap_or(1).max(1) as f32;
    let bin_width = rect.width() / h.bins.len().max(1) as f32;
    for (i, &n) in h.bins.iter().enumerate() {
        let centre = h.lo + (i as f32 + 0.5) / h.bins.len() as f32 * (h.hi - h.lo);
        let level = state.thresholds.level_of(centre);
        let color = colors.get(level).copied().map(color32).unwrap_or(Color32::GRAY);
        let top = rect.bottom() - (n as f32 / tallest) * (rect.height() - 4.0);
        let left = rect.left() + i as f32 * bin_width;
        painter.rect_filled(
            egui::Rect::from_min_max(egui::pos2(left, top), egui::pos2(left + bin_width - 1.0, rect.bottom())),
            0.0,
            color,
        );
    }
    let mut moved = None;
    let thresholds = &state.thresholds.values;
    for (i, &t) in thresholds.iter().enumerate() {
        let x = x_of(t).clamp(rect.left(), rect.right());
        let handle = egui::Rect::from_center_size(egui::pos2(x, rect.center().y), egui::vec2(10.0, rect.height()));
        let response = ui.interact(handle, ui.id().with(("threshold", i)), Sense::drag());
        let active = response.dragged() || response.hovered();
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            Stroke::new(if active { 3.0 } else { 2.0 }, ui.visuals().strong_text_color()),
        );
        if response.dragged() {
            if let Some(pointer) = response.interact_pointer_pos() {
                // Keep the thresholds strictly increasing and inside the range.
                let step = (h.hi - h.lo) * 1e-3;
                let lower = if i > 0 { thresholds[i - 1] + step } else { h.lo + step };
                let upper = thresholds.get(i + 1).map_or(h.hi, |&u| u - step);
                let v = value_of(pointer.x).clamp(lower, upper.max(lower));
                if v != t {
                    let mut new = thresholds.clone();
                    new[i] = v;
                    moved = Some(new);
                }
            }
        }
        response.on_hover_text(format!("threshold {}: {t:.4}", i + 1));
    }
    ui.horizontal(|ui| {
        ui.small(format!("{:.3}", h.lo));
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| ui.small(format!("{:.3}", h.hi)));
    });
    moved
}
