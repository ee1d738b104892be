//! `fiberpencil view`: the renderer in a window, with DTITool's mouse
//! controls and the plugin's panel. Each frame records the same passes as
//! `render` into the renderer's frame slot, blits the final image into the
//! swapchain image left of the panel and draws the panel over it, in one
//! submission; up to `FRAMES_IN_FLIGHT` frames run at once.

pub mod panel;
pub mod script;
mod swapchain;

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ash::vk;
use glam::Vec2;
use gpu_allocator::MemoryLocation;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

use crate::camera::Camera;
use crate::error::{Error, Result, VkContext};
use crate::fibers::levels::{self, Levels};
use crate::fibers::tubes::TubeMesh;
use crate::fibers::{self, Fibers};
use crate::frame::{FrameReport, FrameSync, GBuffer, Mode, Renderer, Settings, FRAMES_IN_FLIGHT};
use crate::gpu::context::WindowHandles;
use crate::gpu::{Buffer, Gpu, GpuOptions};
use crate::scene::{self, Scene, SceneOptions};
use crate::shaders::Shaders;
use crate::texture;
use panel::{Action, Histogram};
use script::{Command, Modifier};
use swapchain::{barrier, Acquired, Swapchain};

/// What `fiberpencil view` was asked for.
pub struct Options {
    pub file: Option<PathBuf>,
    pub tsf: Option<PathBuf>,
    pub scene: SceneOptions,
    pub seed: u64,
    pub settings: Settings,
    pub gbuffer: GBuffer,
    /// The window's inner size at start.
    pub size: (u32, u32),
    pub vsync: bool,
    pub script: Option<PathBuf>,
    pub validation: bool,
    /// Where "reload shaders" compiles from.
    pub shaders: PathBuf,
}

/// Opens the window and runs until it is closed (or the script quits).
/// Fails with one sentence where there is no display, no Vulkan surface
/// for it, or the starting model cannot be loaded; with `validation`, also
/// when the validation layer said anything.
pub fn run(options: Options) -> Result<()> {
    let script = options.script.as_deref().map(script::load).transpose()?;
    let display = std::env::var("DISPLAY").or_else(|_| std::env::var("WAYLAND_DISPLAY")).unwrap_or_default();
    if display.is_empty() {
        return Err(Error::NoDevice(
            "no display to open a window on: DISPLAY is not set (render writes images without one)".into(),
        ));
    }
    let event_loop = EventLoop::new()
        .map_err(|_| Error::NoDevice(format!("no display to open a window on: {display} could not be opened")))?;
    let model = load_model(options.file.as_deref(), options.tsf.as_deref(), &options.scene)?;
    let mut app = App { options, model: Some(model), script, viewer: None, error: None };
    event_loop.run_app(&mut app).map_err(|e| Error::NoDevice(format!("the window system failed: {e}")))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    Ok(())
}

fn load_model(file: Option<&Path>, tsf: Option<&Path>, options: &SceneOptions) -> Result<(Scene, String)> {
    let (fibers, name) = fibers::load_named(file, tsf)?;
    Ok((Scene::new(fibers, options)?, name))
}

/// The view a model opens with, and R returns to.
fn home(scene: &Scene) -> Camera {
    Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 15.0, 1.0)
}

struct App {
    options: Options,
    model: Option<(Scene, String)>,
    script: Option<Vec<Command>>,
    viewer: Option<Viewer>,
    error: Option<Error>,
}

impl App {
    /// Closes the window; fails if the validation layer said anything during the session.
    fn close(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(viewer) = self.viewer.take() {
            viewer.gpu.wait_idle();
            if let Err(e) = viewer.gpu.check_validation() {
                self.error = Some(e);
            }
        }
        event_loop.exit();
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Error) {
        self.error.get_or_insert(error);
        // The GPU objects go before the window.
        self.viewer = None;
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.viewer.is_some() {
            return;
        }
        let Some(model) = self.model.take() else { return };
        let script = self.script.take();
        match Viewer::new(event_loop, &self.options, model, script) {
            Ok(viewer) => self.viewer = Some(viewer),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(viewer) = &mut self.viewer else { return };
        match viewer.on_event(&event) {
            Ok(true) => {}
            Ok(false) => self.close(event_loop),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(viewer) = &mut self.viewer else { return };
        match viewer.idle() {
            Ok(true) => {
                if viewer.script.is_some() || viewer.busy() {
                    // Keep the script and the background work moving even when no frame is drawn.
                    event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + Duration::from_millis(10)));
                } else {
                    event_loop.set_control_flow(ControlFlow::Wait);
                }
            }
            Ok(false) => self.close(event_loop),
            Err(e) => self.fail(event_loop, e),
        }
    }
}

/// Work done on another thread so that the window keeps drawing.
enum Job {
    Loaded(Result<(Scene, String)>),
    /// Tubes for `levels` of the model loaded `generation`-th.
    Rebuilt {
        generation: u64,
        levels: Levels,
        meshes: Vec<TubeMesh>,
        built: Duration,
    },
}

#[derive(Clone, Copy)]
enum DragKind {
    Rotate,
    Pan,
    Roll,
}

/// A script command that waits.
enum Waiting {
    Frames(u64),
    Until(Instant),
    Size(u32, u32, Instant),
}

struct Viewer {
    // Field order is drop order: GPU objects first, the window last.
    egui_renderer: egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>,
    renderer: Renderer,
    swapchain: Swapchain,
    acquired: Vec<vk::Semaphore>,
    gpu: Arc<Gpu>,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    window: Window,

    scene: Scene,
    /// Counts the models loaded, so that tubes built for an earlier one are dropped.
    generation: u64,
    scene_options: SceneOptions,
    seed: u64,
    gbuffer: GBuffer,
    shaders_dir: PathBuf,
    camera: Camera,
    state: panel::State,

    jobs_tx: mpsc::Sender<Job>,
    jobs_rx: mpsc::Receiver<Job>,
    loading: bool,
    rebuilding: bool,
    /// Levels asked for while a rebuild ran: built next.
    rebuild_next: Option<Levels>,

    cursor: Vec2,
    modifiers: ModifiersState,
    drag: Option<(DragKind, Vec2)>,
    swapchain_stale: bool,
    minimized: bool,
    frames_drawn: u64,
    /// Idle turns that found the window minimised and drew nothing.
    frames_skipped: u64,
    frame_times: VecDeque<Instant>,
    last_report: Option<FrameReport>,
    /// Where to write the whole window with the next frame.
    window_shot: Option<PathBuf>,
    redraw: bool,
    textures_to_free: Vec<egui::TextureId>,

    script: Option<VecDeque<Command>>,
    waiting: Option<Waiting>,
}

impl Viewer {
    fn new(
        event_loop: &ActiveEventLoop,
        options: &Options,
        (scene, model_name): (Scene, String),
        script: Option<Vec<Command>>,
    ) -> Result<Self> {
        let (w, h) = options.size;
        let attributes = Window::default_attributes()
            .with_title(format!("fiberpencil: {model_name}"))
            .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let window = event_loop
            .create_window(attributes)
            .map_err(|e| Error::NoDevice(format!("the window could not be opened ({e})")))?;
        let no_handle = |e| Error::NoDevice(format!("the window gives no handle for Vulkan ({e})"));
        let handles = WindowHandles {
            display: window.display_handle().map_err(no_handle)?.as_raw(),
            window: window.window_handle().map_err(no_handle)?.as_raw(),
        };
        let mut gpu_options = GpuOptions::from_env();
        gpu_options.validation |= options.validation;
        gpu_options.window = Some(handles);
        let gpu = Gpu::new(&gpu_options)?;
        let size = window.inner_size();
        let swapchain = Swapchain::new(&gpu, size.width.max(1), size.height.max(1), options.vsync)?;
        let mut renderer = Renderer::with_gbuffer(&gpu, options.gbuffer)?;
        renderer.set_scene(&scene, &texture::level_textures(scene.meshes.len()), options.seed)?;
        let mut acquired = Vec::new();
        for _ in 0..FRAMES_IN_FLIGHT {
            acquired.push(
                unsafe { gpu.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                    .vk("vkCreateSemaphore")?,
            );
        }
        let egui_renderer = egui_ash_renderer::Renderer::with_default_allocator(
            &gpu.instance,
            gpu.physical,
            gpu.device.clone(),
            egui_ash_renderer::RenderMode::RenderPass(swapchain.render_pass),
            egui_ash_renderer::Options { in_flight_frames: FRAMES_IN_FLIGHT, ..Default::default() },
        )
        .map_err(|e| Error::NoDevice(format!("the panel's renderer could not start: {e}")))?;
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        let camera = home(&scene);
        let mut settings = options.settings.clone();
        fit_levels(&mut settings, scene.levels.count());
        let state = panel::State {
            level_counts: scene.levels.sizes(&scene.uncertainty),
            histogram: Histogram::new(&scene.uncertainty),
            levels: scene.levels.clone(),
            model: model_name,
            fibers: scene.fibers.len(),
            triangles: scene.triangles(),
            settings,
            load_path: options.file.as_ref().map(|p| p.display().to_string()).unwrap_or_default(),
            error: None,
            note: String::new(),
            busy: None,
            device: gpu.info.name.clone(),
            present_mode: format!("{:?}", swapchain.present_mode),
            fps: 0.0,
            gpu_ms: None,
            passes: Vec::new(),
            screenshot_path: free_screenshot_name(),
            screenshot_size: [1920, 1080],
            screenshot_offscreen: false,
            screenshot_window: false,
            overwrite: false,
            continuous: true,
            visible: true,
        };
        let (jobs_tx, jobs_rx) = mpsc::channel();
        Ok(Viewer {
            egui_renderer,
            renderer,
            swapchain,
            acquired,
            gpu,
            egui_ctx,
            egui_state,
            window,
            scene,
            generation: 0,
            scene_options: options.scene.clone(),
            seed: options.seed,
            gbuffer: options.gbuffer,
            shaders_dir: options.shaders.clone(),
            camera,
            state,
            jobs_tx,
            jobs_rx,
            loading: false,
            rebuilding: false,
            rebuild_next: None,
            cursor: Vec2::ZERO,
            modifiers: ModifiersState::empty(),
            drag: None,
            swapchain_stale: false,
            minimized: false,
            frames_drawn: 0,
            frames_skipped: 0,
            frame_times: VecDeque::new(),
            last_report: None,
            window_shot: None,
            redraw: true,
            textures_to_free: Vec::new(),
            script: script.map(VecDeque::from),
            waiting: None,
        })
    }

    fn busy(&self) -> bool {
        self.loading || self.rebuilding
    }

    /// Handles one window event; false when the viewer should close.
    fn on_event(&mut self, event: &WindowEvent) -> Result<bool> {
        let response = self.egui_state.on_window_event(&self.window, event);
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
                if event.state == ElementState::Pressed && !self.egui_ctx.egui_wants_keyboard_input() =>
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

    fn pointer_button(&mut self, pressed: bool, over_panel: bool, modifiers: ModifiersState) {
        if !pressed {
            self.drag = None;
            return;
        }
        if over_panel || self.cursor.x >= self.view_extent().width as f32 {
            return;
        }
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
    fn pointer_moved(&mut self, to: Vec2) {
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

    fn zoom(&mut self, lines: f32) {
        self.camera.zoom = (self.camera.zoom * 1.15f32.powf(lines)).clamp(0.05, 200.0);
        self.redraw = true;
    }

    /// A key, by its name in `script::KEYS`; false to quit. Other keys do nothing.
    fn key(&mut self, name: &str) -> Result<bool> {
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
                let i = name.parse::<usize>().unwrap() - 1;
                if let Some(e) = s.enabled.get_mut(i) {
                    *e = !*e;
                }
            }
            "+" | "=" => self.apply(Action::LevelCount((self.state.levels.count() + 1).min(levels::MAX_LEVELS)))?,
            "-" => self.apply(Action::LevelCount((self.state.levels.count() - 1).max(1)))?,
            "f5" => self.apply(Action::ReloadShaders)?,
            "f12" => self.apply(Action::Screenshot)?,
            "h" => self.state.visible = !self.state.visible,
            "q" | "escape" => return Ok(false),
            _ => return Ok(true),
        }
        self.redraw = true;
        Ok(true)
    }

    fn apply(&mut self, action: Action) -> Result<()> {
        self.redraw = true;
        match action {
            Action::ResetView => {
                self.camera = home(&self.scene);
            }
            Action::Load(path) => {
                if self.loading {
                    self.state.error = Some("a model is already loading".into());
                    return Ok(());
                }
                self.state.load_path = path.display().to_string();
                self.state.busy = Some(format!("loading {}", path.display()));
                self.loading = true;
                let mut options = self.scene_options.clone();
                options.levels = self.state.levels.count();
                options.thresholds = None;
                let tx = self.jobs_tx.clone();
                std::thread::spawn(move || {
                    let _ = tx.send(Job::Loaded(load_model(Some(&path), None, &options)));
                });
            }
            Action::ReloadShaders => self.reload_shaders()?,
            Action::LevelCount(n) if n != self.state.levels.count() => {
                match Levels::quantiles(&self.scene.uncertainty, n) {
                    Ok(levels) => {
                        let s = &mut self.state.settings;
                        s.colors = levels::default_colors(n);
                        s.enabled = vec![true; n];
                        self.set_levels(levels);
                    }
                    Err(e) => self.state.error = Some(e.to_string()),
                }
            }
            Action::LevelCount(_) => {}
            Action::Thresholds(t) => match Levels::from_thresholds(t) {
                Ok(levels) => self.set_levels(levels),
                Err(e) => self.state.error = Some(e.to_string()),
            },
            Action::Screenshot => {
                let path = PathBuf::from(self.state.screenshot_path.trim());
                let size = self
                    .state
                    .screenshot_offscreen
                    .then(|| (self.state.screenshot_size[0], self.state.screenshot_size[1]));
                let result = if self.state.screenshot_window {
                    self.request_window_shot(&path)
                } else {
                    self.screenshot(&path, size)
                };
                match result {
                    Ok(()) => self.state.screenshot_path = free_screenshot_name(),
                    Err(e) => self.state.error = Some(e.to_string()),
                }
            }
        }
        Ok(())
    }

    /// Shows the new level sizes at once and rebuilds the tubes on another thread.
    fn set_levels(&mut self, levels: Levels) {
        self.state.level_counts = levels.sizes(&self.scene.uncertainty);
        self.state.levels = levels.clone();
        self.state.error = None;
        fit_levels(&mut self.state.settings, levels.count());
        if self.rebuilding {
            self.rebuild_next = Some(levels);
            return;
        }
        self.rebuilding = true;
        self.state.busy = Some("rebuilding the tubes".into());
        let (fibers, uncertainty): (Arc<Fibers>, Arc<Vec<f32>>) =
            (self.scene.fibers.clone(), self.scene.uncertainty.clone());
        let radius = self.scene_options.radius;
        let tx = self.jobs_tx.clone();
        let generation = self.generation;
        std::thread::spawn(move || {
            let started = Instant::now();
            let meshes = scene::build_meshes(&fibers, &uncertainty, &levels, radius);
            let _ = tx.send(Job::Rebuilt { generation, levels, meshes, built: started.elapsed() });
        });
    }

    fn reload_shaders(&mut self) -> Result<()> {
        let started = Instant::now();
        let shaders = match Shaders::compile(&self.shaders_dir) {
            Ok(s) => s,
            Err(e) => {
                self.state.error = Some(format!("shaders not reloaded, the running ones stay:\n{e}"));
                return Ok(());
            }
        };
        let extent = self.renderer.targets().extent;
        let built = Renderer::with_shaders(&self.gpu, self.gbuffer, &shaders).and_then(|mut r| {
            r.set_scene(&self.scene, &texture::level_textures(self.scene.meshes.len()), self.seed)?;
            r.resize(extent.width, extent.height)?;
            Ok(r)
        });
        match built {
            Ok(renderer) => {
                self.gpu.wait_idle();
                self.renderer = renderer;
                self.state.error = None;
                self.state.note = format!(
                    "shaders reloaded from {} in {:.0} ms",
                    self.shaders_dir.display(),
                    started.elapsed().as_secs_f64() * 1e3
                );
            }
            Err(e) => self.state.error = Some(format!("shaders not reloaded, the running ones stay: {e}")),
        }
        Ok(())
    }

    /// Takes finished background work.
    fn poll_jobs(&mut self) -> Result<()> {
        while let Ok(job) = self.jobs_rx.try_recv() {
            self.redraw = true;
            match job {
                Job::Loaded(Ok((scene, name))) => {
                    self.loading = false;
                    self.renderer.set_scene(&scene, &texture::level_textures(scene.meshes.len()), self.seed)?;
                    self.camera = home(&scene);
                    let s = &mut self.state;
                    s.settings.colors = levels::default_colors(scene.levels.count());
                    s.settings.enabled = vec![true; scene.levels.count()];
                    s.level_counts = scene.levels.sizes(&scene.uncertainty);
                    s.levels = scene.levels.clone();
                    s.histogram = Histogram::new(&scene.uncertainty);
                    s.fibers = scene.fibers.len();
                    s.triangles = scene.triangles();
                    s.note = format!("loaded {name}");
                    s.model = name;
                    s.error = None;
                    self.window.set_title(&format!("fiberpencil: {}", s.model));
                    self.scene = scene;
                    self.generation += 1;
                    self.rebuild_next = None;
                }
                Job::Loaded(Err(e)) => {
                    self.loading = false;
                    self.state.error = Some(format!("{e}; the current model stays"));
                }
                Job::Rebuilt { generation, levels, meshes, built } => {
                    self.rebuilding = false;
                    if generation == self.generation {
                        let started = Instant::now();
                        self.scene.levels = levels;
                        self.scene.meshes = meshes;
                        self.renderer.set_scene(
                            &self.scene,
                            &texture::level_textures(self.scene.meshes.len()),
                            self.seed,
                        )?;
                        self.state.triangles = self.scene.triangles();
                        self.state.note = format!(
                            "tubes rebuilt in {:.0} ms on a worker thread, uploaded in {:.0} ms",
                            built.as_secs_f64() * 1e3,
                            started.elapsed().as_secs_f64() * 1e3
                        );
                    }
                    if let Some(next) = self.rebuild_next.take() {
                        self.set_levels(next);
                    }
                }
            }
            if !self.busy() {
                self.state.busy = None;
            }
        }
        Ok(())
    }

    /// Between events: background work, the script, redraws. False to quit.
    fn idle(&mut self) -> Result<bool> {
        self.poll_jobs()?;
        if !self.run_script()? {
            return Ok(false);
        }
        if self.is_minimized() {
            self.frames_skipped += 1;
        } else if self.redraw || self.state.continuous || self.script.is_some() {
            self.window.request_redraw();
        }
        Ok(true)
    }

    /// Nothing is drawn while minimised (X11 keeps the window's size, so ask).
    fn is_minimized(&self) -> bool {
        self.minimized || self.window.is_minimized() == Some(true)
    }

    /// The part of the window left of the panel, where the model is drawn.
    fn view_extent(&self) -> vk::Extent2D {
        let e = self.swapchain.extent;
        let panel =
            if self.state.visible { (panel::WIDTH * self.window.scale_factor() as f32).round() as u32 } else { 0 };
        vk::Extent2D { width: e.width.saturating_sub(panel).max(1), height: e.height.max(1) }
    }

    fn draw(&mut self) -> Result<()> {
        self.redraw = false;
        if self.is_minimized() {
            return Ok(());
        }
        if self.swapchain_stale {
            let size = self.window.inner_size();
            if !self.swapchain.recreate(size.width, size.height)? {
                return Ok(());
            }
            self.swapchain_stale = false;
        }

        let input = self.egui_state.take_egui_input(&self.window);
        let mut actions = Vec::new();
        let state = &mut self.state;
        let mut output = self.egui_ctx.run_ui(input, |ui| {
            if state.visible {
                actions = panel::show(ui, state);
            }
        });
        self.egui_state.handle_platform_output(&self.window, std::mem::take(&mut output.platform_output));
        // Freed once a frame drawn without them is done.
        self.textures_to_free.extend(output.textures_delta.free.drain());
        for action in actions {
            self.apply(action)?;
        }
        if output.viewport_output.get(&egui::ViewportId::ROOT).is_some_and(|v| v.repaint_delay.is_zero()) {
            self.redraw = true;
        }

        let view = self.view_extent();
        if self.renderer.extent() != Some(view) {
            self.renderer.resize(view.width, view.height)?;
        }
        if let Some(report) = self.renderer.wait_next_slot()? {
            self.last_report = Some(report);
        }
        let queue_pool = (self.gpu.queue, *self.gpu.command_pool.lock().unwrap());
        if !output.textures_delta.set.is_empty() {
            // A replaced texture may still be read by a frame in flight.
            self.gpu.wait_idle();
        }
        for (id, deltas) in output.textures_delta.set.drain() {
            for delta in &deltas {
                self.egui_renderer
                    .set_texture(queue_pool.0, queue_pool.1, id, delta)
                    .map_err(|e| Error::NoDevice(format!("the panel's texture could not be uploaded: {e}")))?;
            }
        }
        let slot = self.renderer.next_slot();
        let index = match self.swapchain.acquire(self.acquired[slot])? {
            Acquired::Image(i) => i,
            Acquired::OutOfDate => {
                self.swapchain_stale = true;
                self.redraw = true;
                return Ok(());
            }
        };
        let primitives = self.egui_ctx.tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
        let gpu = &self.gpu;
        let swapchain = &self.swapchain;
        let egui_renderer = &mut self.egui_renderer;
        let image = swapchain.images[index as usize];
        let shot_buffer = match self.window_shot.take() {
            Some(path) if !swapchain.readable => {
                self.state.error = Some(format!("{}: this window's images cannot be read back", path.display()));
                None
            }
            Some(path) => {
                let bytes = swapchain.extent.width as u64 * swapchain.extent.height as u64 * 4;
                let buffer = Buffer::new(
                    gpu,
                    "window screenshot",
                    bytes,
                    vk::BufferUsageFlags::TRANSFER_DST,
                    MemoryLocation::GpuToCpu,
                )?;
                Some((path, buffer))
            }
            None => None,
        };
        let shot = shot_buffer.as_ref().map(|(_, b)| b.buffer);
        let pixels_per_point = output.pixels_per_point;
        let after = |cmd: vk::CommandBuffer, targets: &crate::frame::Targets| -> Result<()> {
            use vk::{AccessFlags as A, ImageLayout as L, PipelineStageFlags as P};
            let device = &gpu.device;
            let color = targets.color.image;
            barrier(
                gpu,
                cmd,
                color,
                (L::COLOR_ATTACHMENT_OPTIMAL, P::ALL_COMMANDS, A::MEMORY_WRITE),
                (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ),
            );
            barrier(
                gpu,
                cmd,
                image,
                (L::UNDEFINED, P::TRANSFER, A::empty()),
                (L::TRANSFER_DST_OPTIMAL, P::TRANSFER, A::TRANSFER_WRITE),
            );
            let clear = vk::ClearColorValue { float32: [0.1, 0.1, 0.1, 1.0] };
            unsafe {
                device.cmd_clear_color_image(cmd, image, L::TRANSFER_DST_OPTIMAL, &clear, &[swapchain::color_range()])
            };
            barrier(
                gpu,
                cmd,
                image,
                (L::TRANSFER_DST_OPTIMAL, P::TRANSFER, A::TRANSFER_WRITE),
                (L::TRANSFER_DST_OPTIMAL, P::TRANSFER, A::TRANSFER_WRITE),
            );
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            let e = targets.extent;
            let (w, h) = (e.width.min(swapchain.extent.width) as i32, e.height.min(swapchain.extent.height) as i32);
            let corners = [vk::Offset3D::default(), vk::Offset3D { x: w, y: h, z: 1 }];
            let blit = vk::ImageBlit {
                src_subresource: layers,
                src_offsets: corners,
                dst_subresource: layers,
                dst_offsets: corners,
            };
            unsafe {
                device.cmd_blit_image(
                    cmd,
                    color,
                    L::TRANSFER_SRC_OPTIMAL,
                    image,
                    L::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    vk::Filter::NEAREST,
                )
            };
            barrier(
                gpu,
                cmd,
                color,
                (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ),
                (L::COLOR_ATTACHMENT_OPTIMAL, P::ALL_COMMANDS, A::MEMORY_READ | A::MEMORY_WRITE),
            );

            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(swapchain.render_pass)
                .framebuffer(swapchain.framebuffers[index as usize])
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: swapchain.extent });
            unsafe { device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE) };
            egui_renderer
                .cmd_draw(cmd, swapchain.extent, pixels_per_point, &primitives)
                .map_err(|e| Error::NoDevice(format!("the panel could not be drawn: {e}")))?;
            unsafe { device.cmd_end_render_pass(cmd) };

            if let Some(buffer) = shot {
                barrier(
                    gpu,
                    cmd,
                    image,
                    (L::PRESENT_SRC_KHR, P::TRANSFER, A::empty()),
                    (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ),
                );
                let region = vk::BufferImageCopy {
                    image_subresource: layers,
                    image_extent: vk::Extent3D {
                        width: swapchain.extent.width,
                        height: swapchain.extent.height,
                        depth: 1,
                    },
                    ..Default::default()
                };
                unsafe { device.cmd_copy_image_to_buffer(cmd, image, L::TRANSFER_SRC_OPTIMAL, buffer, &[region]) };
                barrier(
                    gpu,
                    cmd,
                    image,
                    (L::TRANSFER_SRC_OPTIMAL, P::TRANSFER, A::TRANSFER_READ),
                    (L::PRESENT_SRC_KHR, P::BOTTOM_OF_PIPE, A::empty()),
                );
            }
            Ok(())
        };
        let wait = [self.acquired[slot]];
        let stages = [vk::PipelineStageFlags::TRANSFER];
        let signal = [self.swapchain.drawn[index as usize]];
        let sync = FrameSync { wait: &wait, wait_stages: &stages, signal: &signal };
        self.renderer.render_async(&self.camera, &self.state.settings, after, sync)?;
        if !self.swapchain.present(index)? {
            self.swapchain_stale = true;
        }
        if let Some((path, buffer)) = shot_buffer {
            self.gpu.wait_idle();
            let e = self.swapchain.extent;
            let mut pixels = buffer.read()[..(e.width * e.height * 4) as usize].to_vec();
            if self.swapchain.format == vk::Format::B8G8R8A8_UNORM {
                for p in pixels.chunks_exact_mut(4) {
                    p.swap(0, 2);
                }
            }
            match crate::image::write_png(&path, e.width, e.height, &pixels) {
                Ok(()) => self.state.note = format!("wrote {}", path.display()),
                Err(e) => self.state.error = Some(e.to_string()),
            }
        }
        if !self.textures_to_free.is_empty() {
            self.gpu.wait_idle();
            for id in self.textures_to_free.drain(..) {
                self.egui_renderer
                    .free_texture(id)
                    .map_err(|e| Error::NoDevice(format!("the panel's texture could not be freed: {e}")))?;
            }
        }

        self.frames_drawn += 1;
        let now = Instant::now();
        self.frame_times.push_back(now);
        // Over the last two seconds, or the last two frames where they are slower.
        while self.frame_times.len() > 2 && now.duration_since(self.frame_times[0]) > Duration::from_secs(2) {
            self.frame_times.pop_front();
        }
        if let (Some(first), n) = (self.frame_times.front(), self.frame_times.len()) {
            let span = now.duration_since(*first).as_secs_f64();
            self.state.fps = if n > 1 && span > 0.0 { (n - 1) as f64 / span } else { 0.0 };
        }
        if let Some(r) = &self.last_report {
            self.state.gpu_ms = r.gpu_ms;
            self.state.passes = r.passes.clone();
        }
        Ok(())
    }

    /// The view as a PNG: at the view's size, or rendered offscreen at `size`.
    fn screenshot(&mut self, path: &Path, size: Option<(u32, u32)>) -> Result<()> {
        check_new_file(path, self.state.overwrite)?;
        let view = self.renderer.targets().extent;
        let (w, h) = size.unwrap_or((view.width, view.height));
        if (w, h) != (view.width, view.height) {
            self.renderer.resize(w, h)?;
        }
        let rendered =
            self.renderer.render(&self.camera, &self.state.settings).and_then(|_| self.renderer.targets().read_color());
        if (w, h) != (view.width, view.height) {
            self.renderer.resize(view.width, view.height)?;
        }
        crate::image::write_png(path, w, h, &rendered?)?;
        self.state.note = format!("wrote {} ({w}x{h})", path.display());
        Ok(())
    }

    /// The whole window, panel included, from the next frame's swapchain image.
    fn request_window_shot(&mut self, path: &Path) -> Result<()> {
        check_new_file(path, self.state.overwrite)?;
        self.window_shot = Some(path.to_path_buf());
        self.redraw = true;
        Ok(())
    }

    /// What the panel shows, for scripted sessions.
    fn report(&self) -> serde_json::Value {
        let s = &self.state;
        let view = self.view_extent();
        serde_json::json!({
            "model": s.model,
            "fibers": s.fibers,
            "triangles": s.triangles,
            "levels": s.levels.count(),
            "thresholds": s.levels.thresholds,
            "level_fibers": s.level_counts,
            "enabled": s.settings.enabled,
            "ssao": s.settings.ssao,
            "kernel": s.settings.kernel_size * 2 + 1,
            "mode": s.settings.mode,
            "error": s.error,
            "note": s.note,
            "frames_drawn": self.frames_drawn,
            "frames_skipped_minimized": self.frames_skipped,
            "swapchain": { "width": self.swapchain.extent.width, "height": self.swapchain.extent.height, "created": self.swapchain.generation },
            "view": { "width": view.width, "height": view.height },
            "gpu_ms": s.gpu_ms,
            "passes": s.passes.iter().map(|p| serde_json::json!({ "name": p.name, "ms": p.ms })).collect::<Vec<_>>(),
            "gpu_allocations": self.gpu.live_allocations(),
            "validation_messages": self.gpu.validation_messages(),
        })
    }

    /// Runs script commands until one has to wait; false after `quit`.
    fn run_script(&mut self) -> Result<bool> {
        if self.script.is_none() || self.busy() {
            return Ok(true);
        }
        if let Some(waiting) = &self.waiting {
            let done = match *waiting {
                Waiting::Frames(until) => self.frames_drawn >= until,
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
            if !done {
                return Ok(true);
            }
            self.waiting = None;
        }
        while let Some(command) = self.script.as_mut().and_then(|s| s.pop_front()) {
            self.redraw = true;
            match command {
                Command::Wait(n) => self.waiting = Some(Waiting::Frames(self.frames_drawn + n as u64)),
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
                Command::Key(k) => {
                    if !self.key(&k.to_lowercase())? {
                        return Ok(false);
                    }
                }
                Command::Levels(n) => {
                    if !(1..=levels::MAX_LEVELS).contains(&n) {
                        return Err(Error::Usage(format!(
                            "script: levels {n}: a level count is 1 to {}",
                            levels::MAX_LEVELS
                        )));
                    }
                    self.apply(Action::LevelCount(n))?
                }
                Command::Threshold(i, value) => {
                    let mut t = self.state.levels.thresholds.clone();
                    if i == 0 || i > t.len() {
                        return Err(Error::Usage(format!("script: threshold {i}: there are {} thresholds", t.len())));
                    }
                    t[i - 1] = value;
                    self.apply(Action::Thresholds(t))?;
                }
                Command::Load(path) => self.apply(Action::Load(path))?,
                Command::ReloadShaders => self.apply(Action::ReloadShaders)?,
                Command::Screenshot(path, size) => self.screenshot(&path, size)?,
                Command::WindowScreenshot(path) => {
                    self.request_window_shot(&path)?;
                    // Written with the next frame.
                    self.waiting = Some(Waiting::Frames(self.frames_drawn + 1));
                }
                Command::Report(path) => {
                    let text = serde_json::to_string_pretty(&self.report()).expect("the report serialises");
                    std::fs::write(&path, text).map_err(|source| Error::Io { path, action: "write", source })?;
                }
                Command::Quit => return Ok(false),
            }
            if self.waiting.is_some() || self.busy() {
                break;
            }
        }
        Ok(true)
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        for &s in &self.acquired {
            unsafe { self.gpu.device.destroy_semaphore(s, None) };
        }
    }
}

/// Colours and switches for `levels` levels, keeping the ones there are.
fn fit_levels(settings: &mut Settings, levels: usize) {
    if settings.colors.len() != levels {
        settings.colors = levels::default_colors(levels);
    }
    settings.enabled.resize(levels, true);
}

fn check_new_file(path: &Path, overwrite: bool) -> Result<()> {
    if path.as_os_str().is_empty() {
        return Err(Error::Usage("the screenshot needs a file name".into()));
    }
    if path.exists() && !overwrite {
        return Err(Error::Usage(format!("{} already exists: tick overwrite or choose another name", path.display())));
    }
    Ok(())
}

/// The first of fiberpencil-001.png, fiberpencil-002.png, ... that does not exist.
fn free_screenshot_name() -> String {
    (1..).map(|i| format!("fiberpencil-{i:03}.png")).find(|n| !Path::new(n).exists()).unwrap()
}
