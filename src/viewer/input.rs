//! The window's events: DTITool's mouse controls move the camera, keys
//! toggle settings or ask for actions; the panel gets its events first.

use glam::Vec2;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::{Key, ModifiersState, NamedKey};

use super::panel::Action;
use super::Viewer;
use crate::error::Result;
use crate::fibers::levels::MAX_LEVELS;
use crate::settings::Mode;

#[derive(Clone, Copy)]
pub(super) enum DragKind {
    Rotate,
    Pan,
    Roll,
}

impl Viewer {
    /// Handles one window event; false when the viewer should close.
    pub(super) fn on_event(&mut self, event: &WindowEvent) -> Result<bool> {
        let response = self.panel.winit.on_window_event(&self.window, event);
        if response.repaint {
            self.redraw = true;
        }
        match event {
            WindowEvent::CloseRequested => return Ok(false),
            WindowEvent::Resized(size) => {
                self.minimized = size.width == 0 || size.height == 0;
                self.swapchain_stale = true;
                self.redraw = true;
            }
            WindowEvent::Occluded(occluded) => {
                self.minimized = *occluded;
                self.redraw = true;
            }
            WindowEvent::RedrawRequested => self.draw()?,
            WindowEvent::DroppedFile(path) => self.apply(Action::Load(path.clone()))?,
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !self.panel.ctx.egui_wants_keyboard_input() =>
            {
                let name = match &event.logical_key {
                    Key::Character(c) => c.to_lowercase(),
                    Key::Named(NamedKey::Escape) => "escape".into(),
                    Key::Named(NamedKey::F5) => "f5".into(),
                    Key::Named(NamedKey::F12) => "f12".into(),
                    _ => return Ok(true),
                };
                return self.key(&name);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.pointer_moved(Vec2::new(position.x as f32, position.y as f32));
            }
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                let pressed = *state == ElementState::Pressed;
                self.pointer_button(pressed, response.consumed, self.modifiers);
            }
            WindowEvent::MouseWheel { delta, .. } if !response.consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.zoom(lines);
            }
            _ => {}
        }
        Ok(true)
    }

    /// The left button: a drag starts over the view, of the kind the
    /// modifiers choose, and ends when the button is let go.
    pub(super) fn pointer_button(&mut self, pressed: bool, over_panel: bool, modifiers: ModifiersState) {
        if !pressed {
            self.drag = None;
            // A click: let go within 3 pixels of where it went down.
            if let Some(at) = self.pressed_at.take().filter(|at| at.distance(self.cursor) <= 3.0) {
                self.click(at);
            }
            return;
        }
        if over_panel || self.cursor.x >= self.view_extent().width as f32 {
            return;
        }
        self.pressed_at = Some(self.cursor);
        let kind = if modifiers.shift_key() {
            DragKind::Pan
        } else if modifiers.control_key() {
            DragKind::Roll
        } else {
            DragKind::Rotate
        };
        self.drag = Some((kind, self.cursor));
    }

    /// The camera follows a drag: DTITool's arcball, pan and roll.
    pub(super) fn pointer_moved(&mut self, to: Vec2) {
        self.cursor = to;
        let Some((kind, from)) = self.drag else { return };
        let extent = self.view_extent();
        let size = Vec2::new(extent.width as f32, extent.height as f32);
        let centre = size * 0.5;
        // View coordinates: y up, the unit circle the arcball.
        let radius = size.min_element() * 0.5;
        let view = |p: Vec2| Vec2::new(p.x - centre.x, centre.y - p.y) / radius;
        match kind {
            DragKind::Rotate => self.camera.arcball(view(from), view(to)),
            DragKind::Pan => self.camera.pan += Vec2::new(to.x - from.x, from.y - to.y) / (size.y * 0.5),
            DragKind::Roll => {
                let (a, b) = (view(from), view(to));
                if a.length() > 1e-3 && b.length() > 1e-3 {
                    self.camera.roll(b.y.atan2(b.x) - a.y.atan2(a.x));
                }
            }
        }
        self.drag = Some((kind, to));
        self.redraw = true;
    }

    pub(super) fn zoom(&mut self, lines: f32) {
        self.camera.zoom = (self.camera.zoom * 1.15f32.powf(lines)).clamp(0.05, 200.0);
        self.redraw = true;
    }

    /// A key, by its name in `script::KEYS`; false to quit. Other keys do nothing.
    pub(super) fn key(&mut self, name: &str) -> Result<bool> {
        let s = &mut self.state.settings;
        match name {
            "r" => self.apply(Action::ResetView)?,
            "s" => s.ssao = !s.ssao,
            "k" => {
                s.kernel_size = if s.kernel_size == 3 { 2 } else { 3 };
                s.outline_size = s.outline_size.min(s.kernel_size);
            }
            "m" => s.mode = if s.mode == Mode::Thesis { Mode::Fused } else { Mode::Thesis },
            "1" | "2" | "3" | "4" => {
                let i = name.parse::<usize>().expect("a digit") - 1;
                if let Some(level) = self.scene.levels.get_mut(i) {
                    level.shown = !level.shown;
                }
            }
            "+" | "=" => self.apply(Action::LevelCount((self.state.thresholds.levels() + 1).min(MAX_LEVELS)))?,
            "-" => self.apply(Action::LevelCount((self.state.thresholds.levels() - 1).max(1)))?,
            "f5" => self.apply(Action::ReloadShaders)?,
            "f12" => self.apply(Action::Screenshot)?,
            "h" => self.state.visible = !self.state.visible,
            "q" | "escape" => return Ok(false),
            _ => return Ok(true),
        }
        self.redraw = true;
        Ok(true)
    }
}
