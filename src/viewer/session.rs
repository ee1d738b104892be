//! Runs a scripted session (`view --script`, parsed by script.rs): each
//! command drives the viewer's own input handlers and actions, between
//! frames, and waits where it says so.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use winit::keyboard::ModifiersState;

use super::panel::Action;
use super::script::{Command, Modifier};
use super::Viewer;
use crate::error::{Error, Result};
use crate::fibers::levels::MAX_LEVELS;

/// A script command that waits.
pub(super) enum Waiting {
    /// Until this many frames are drawn, before the deadline.
    Frames(u64, Instant),
    Until(Instant),
    Size(u32, u32, Instant),
}

impl Viewer {
    /// Runs script commands until one has to wait; false after `quit`.
    pub(super) fn run_script(&mut self) -> Result<bool> {
        if self.script.is_none() || self.busy() || !self.waited()? {
            return Ok(true);
        }
        while let Some(command) = self.script.as_mut().and_then(VecDeque::pop_front) {
            self.redraw = true;
            if !self.run_command(command)? {
                return Ok(false);
            }
            if self.waiting.is_some() || self.busy() {
                break;
            }
        }
        Ok(true)
    }

    /// Whether the command waiting has its condition; fails when a resize
    /// does not happen in time.
    fn waited(&mut self) -> Result<bool> {
        let Some(waiting) = &self.waiting else { return Ok(true) };
        let done = match *waiting {
            Waiting::Frames(until, deadline) => {
                if self.frames_drawn < until && Instant::now() > deadline {
                    return Err(Error::Usage(format!(
                        "script: the frames waited for were not drawn in time ({} of {until} drawn)",
                        self.frames_drawn
                    )));
                }
                self.frames_drawn >= until
            }
            Waiting::Until(t) => Instant::now() >= t,
            Waiting::Size(w, h, deadline) => {
                let e = self.swapchain.extent;
                if Instant::now() > deadline {
                    return Err(Error::Usage(format!(
                        "script: the window did not take the size {w}x{h} (it is {}x{})",
                        e.width, e.height
                    )));
                }
                (e.width, e.height) == (w, h) && !self.swapchain_stale && self.frames_drawn > 0
            }
        };
        if done {
            self.waiting = None;
        }
        Ok(done)
    }

    /// One command; false after `quit` (or a key that quits).
    fn run_command(&mut self, command: Command) -> Result<bool> {
        match command {
            Command::Wait(n, ms) => {
                let deadline = Instant::now() + Duration::from_millis(ms);
                self.waiting = Some(Waiting::Frames(self.frames_drawn + n as u64, deadline));
            }
            Command::Sleep(ms) => self.waiting = Some(Waiting::Until(Instant::now() + Duration::from_millis(ms))),
            Command::Resize(w, h) => {
                let _ = self.window.request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                self.waiting = Some(Waiting::Size(w, h, Instant::now() + Duration::from_secs(20)));
            }
            Command::Minimize => self.window.set_minimized(true),
            Command::Restore => {
                self.window.set_minimized(false);
                self.window.focus_window();
            }
            Command::Drag { from, to, modifier } => {
                let modifiers = match modifier {
                    Modifier::None => ModifiersState::empty(),
                    Modifier::Shift => ModifiersState::SHIFT,
                    Modifier::Ctrl => ModifiersState::CONTROL,
                };
                self.pointer_moved(from);
                self.pointer_button(true, false, modifiers);
                for step in 1..=8 {
                    self.pointer_moved(from.lerp(to, step as f32 / 8.0));
                }
                self.pointer_button(false, false, modifiers);
            }
            Command::Scroll(lines) => self.zoom(lines),
            Command::Key(k) => return self.key(&k.to_lowercase()),
            Command::Levels(n) => {
                if !(1..=MAX_LEVELS).contains(&n) {
                    return Err(Error::Usage(format!("script: levels {n}: a level count is 1 to {MAX_LEVELS}")));
                }
                self.apply(Action::LevelCount(n))?
            }
            Command::Threshold(i, value) => {
                let mut t = self.state.thresholds.values.clone();
                if i == 0 || i > t.len() {
                    return Err(Error::Usage(format!("script: threshold {i}: there are {} thresholds", t.len())));
                }
                t[i - 1] = value;
                self.apply(Action::Thresholds(t))?;
            }
            Command::Load(path) => self.apply(Action::Load(path))?,
            Command::Volume(path) => self.apply(Action::LoadVolume(path))?,
            Command::VolumeIndex(index) => self.apply(Action::VolumeIndex(index))?,
            Command::Slice(axis, mm) => {
                let i = crate::slices::Axis::ALL.iter().position(|a| *a == axis).expect("one of the three");
                let a = &mut self.state.anatomy;
                a.shown[i] = mm.is_some();
                if let Some(mm) = mm {
                    a.mm[i] = mm;
                }
                self.redraw = true;
            }
            Command::SliceWindow(lo, hi) => {
                self.state.anatomy.style.window = Some((lo, hi));
                self.redraw = true;
            }
            Command::Sphere(kind) => {
                let sphere = &mut self.state.sphere;
                sphere.placing = kind.is_some();
                match kind {
                    Some(kind) if sphere.kind != kind && sphere.centre.is_some() => {
                        sphere.kind = kind;
                        self.apply(Action::Select)?;
                    }
                    Some(kind) => sphere.kind = kind,
                    None if sphere.centre.take().is_some() => self.apply(Action::Select)?,
                    None => {}
                }
            }
            Command::SphereRadius(radius) => {
                self.state.sphere.radius = radius;
                if self.state.sphere.centre.is_some() {
                    self.apply(Action::Select)?;
                }
            }
            Command::Click(at) => {
                self.pointer_moved(at);
                self.pointer_button(true, false, ModifiersState::empty());
                self.pointer_button(false, false, ModifiersState::empty());
            }
            Command::Slab(slab) => {
                self.state.cut.set_slab(slab);
                self.apply(Action::Cut)?;
            }
            Command::Clip(clip) => match self.state.cut.add_clip(clip) {
                Ok(()) => self.apply(Action::Cut)?,
                Err(e) => self.state.error = Some(e),
            },
            Command::ReloadShaders => self.apply(Action::ReloadShaders)?,
            Command::Screenshot(path, size) => self.screenshot(&path, size)?,
            Command::WindowScreenshot(path) => {
                self.request_window_shot(&path)?;
                // Written with the next frame.
                let deadline = Instant::now() + Duration::from_millis(super::script::DEFAULT_WAIT_MS);
                self.waiting = Some(Waiting::Frames(self.frames_drawn + 1, deadline));
            }
            Command::Report(path) => {
                let text = serde_json::to_string_pretty(&self.report()).expect("the report serialises");
                super::check_new_file(&path, self.state.overwrite)?;
                crate::output::write_text(&path, self.state.overwrite, &text)?;
            }
            Command::Quit => return Ok(false),
        }
        Ok(true)
    }

    /// What the panel shows, for scripted sessions.
    fn report(&self) -> serde_json::Value {
        let s = &self.state;
        let view = self.view_extent();
        serde_json::json!({
            "model": s.model,
            "fibers": s.fibers,
            "triangles": s.triangles,
            "levels": s.thresholds.levels(),
            "thresholds": s.thresholds.values,
            "level_fibers": s.level_counts,
            "enabled": self.scene.levels.iter().map(|l| l.shown).collect::<Vec<_>>(),
            "ssao": s.settings.ssao,
            "kernel": s.settings.kernel_size * 2 + 1,
            "mode": s.settings.mode,
            "error": s.error,
            "volume": s.anatomy.loaded.as_ref().map(|l| &l.0),
            "volume_index": s.anatomy.loaded.as_ref().map(|_| s.anatomy.index),
            "volume_count": s.anatomy.loaded.as_ref().map(|_| s.anatomy.volume_count),
            "slices": s.anatomy.wanted().iter().map(|a| serde_json::json!({ "plane": a.axis.name(), "mm": a.mm })).collect::<Vec<_>>(),
            "slice_window": s.anatomy.style.window,
            "cut": self.scene.cut.to_string(),
            "sphere": super::select::report(&s.sphere),
            "kept": self.scene.kept.as_ref().map(|k| k.indices.len()),
            "cut_note": self.scene.cut_note(),
            "tube_pieces": self.scene.tubes.iter().map(|t| t.pieces as u64).sum::<u64>(),
            "note": s.note,
            "frames_drawn": self.frames_drawn,
            "device_waits": self.gpu.idle_waits() + self.panel_uploads,
            "frames_skipped_minimized": self.frames_skipped,
            "swapchain": {
                "width": self.swapchain.extent.width,
                "height": self.swapchain.extent.height,
                "created": self.swapchain.generation,
            },
            "view": { "width": view.width, "height": view.height },
            "gpu_ms": s.gpu_ms,
            "passes": s.passes.iter().map(|p| serde_json::json!({ "name": p.name, "ms": p.ms })).collect::<Vec<_>>(),
            "gpu_allocations": self.gpu.live_allocations(),
            "validation_messages": self.gpu.validation_messages(),
        })
    }
}
