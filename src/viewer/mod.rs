//! `fiberpencil view`: the renderer in a window, with DTITool's mouse
//! controls and the plugin's panel. Each frame records the same plan as
//! `render` into the renderer's frame slot, blits the final image into the
//! swapchain image left of the panel and draws the panel over it, in one
//! submission; up to `FRAMES_IN_FLIGHT` frames run at once.
//!
//! The seams: this file opens the window and holds the viewer's state;
//! input.rs turns mouse and keys into camera moves and actions; model.rs
//! changes the model (loading, levels, shaders) with the slow work on
//! worker threads; present.rs schedules and draws a frame into the window;
//! session.rs runs a scripted session (script.rs parses it); panel.rs
//! draws the panel.

pub mod cut;
mod input;
mod model;
pub mod panel;
mod present;
pub mod script;
pub mod select;
mod session;
mod swapchain;

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ash::vk;
use glam::Vec2;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::ModifiersState;
use winit::window::{Window, WindowId};

use crate::camera::Camera;
use crate::error::{Error, Result, VkContext};
use crate::fibers;
use crate::frame::{FrameReport, Renderer, FRAMES_IN_FLIGHT};
use crate::gpu::context::WindowHandles;
use crate::gpu::{Gpu, GpuOptions, Owned};
use crate::scene::{Scene, SceneOptions};
use crate::settings::{GBuffer, Settings};
use model::Job;
use script::Command;
use swapchain::Swapchain;

/// What `fiberpencil view` was asked for.
pub struct Options {
    pub file: Option<PathBuf>,
    pub tsf: Option<PathBuf>,
    /// A generated model (and its seed) instead of a file.
    pub model: Option<(fibers::synthetic::Model, u64)>,
    pub scene: SceneOptions,
    /// The starting model's level colours (one per level, or none) and
    /// hidden levels (1-based).
    pub colors: Vec<[f32; 3]>,
    pub hidden: Vec<usize>,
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
    /// A volume to draw slices of, the slices (none: the three through its
    /// centre) and their style.
    pub volume: Option<PathBuf>,
    /// Which 3-D volume of a 4-D one (0: the first).
    pub volume_index: usize,
    pub slices: Vec<crate::slices::SliceAt>,
    pub slice_style: crate::slices::SliceStyle,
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
    let (mut scene, name) = load_model(options.file.as_deref(), options.tsf.as_deref(), options.model, &options.scene)?;
    scene.style(&options.colors, &options.hidden)?;
    let mut app = App { options, model: Some((scene, name)), script, viewer: None, error: None };
    event_loop.run_app(&mut app).map_err(|e| Error::NoDevice(format!("the window system failed: {e}")))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

fn load_model(
    file: Option<&Path>,
    tsf: Option<&Path>,
    model: Option<(fibers::synthetic::Model, u64)>,
    options: &SceneOptions,
) -> Result<(Scene, String)> {
    let (fibers, name) = fibers::load_named(file, tsf, model)?;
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

/// The panel's renderer and the command pool its texture uploads use.
struct Panel {
    renderer: egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>,
    upload_pool: Owned<vk::CommandPool>,
    ctx: egui::Context,
    winit: egui_winit::State,
    /// Freed once a frame drawn without them is done.
    textures_to_free: Vec<egui::TextureId>,
}

struct Viewer {
    // Field order is drop order: GPU objects first, the window last.
    panel: Panel,
    renderer: Renderer,
    swapchain: Swapchain,
    /// Per frame slot: signalled when its swapchain image is acquired.
    acquired: Vec<Owned<vk::Semaphore>>,
    gpu: Arc<Gpu>,
    window: Window,

    scene: Scene,
    scene_options: SceneOptions,
    /// Where the model came from (its file and .tsf, or a generated
    /// model), to load it again with another selection.
    source: (Option<PathBuf>, Option<PathBuf>, Option<(fibers::synthetic::Model, u64)>),
    /// The command line's --include and --exclude, which the sphere joins.
    base_selection: crate::fibers::selection::Selection,
    seed: u64,
    gbuffer: GBuffer,
    shaders_dir: PathBuf,
    camera: Camera,
    state: panel::State,

    jobs_tx: mpsc::Sender<Job>,
    jobs_rx: mpsc::Receiver<Job>,
    loading: bool,

    cursor: Vec2,
    modifiers: ModifiersState,
    drag: Option<(input::DragKind, Vec2)>,
    /// Where the left button went down over the view: a click where it
    /// comes up there too.
    pressed_at: Option<Vec2>,
    swapchain_stale: bool,
    minimized: bool,
    frames_drawn: u64,
    /// The panel's texture uploads, each waited for.
    panel_uploads: u64,
    /// Idle turns that found the window minimised and drew nothing.
    frames_skipped: u64,
    frame_times: VecDeque<Instant>,
    last_report: Option<FrameReport>,
    /// Where to write the whole window with the next frame.
    window_shot: Option<PathBuf>,
    redraw: bool,

    script: Option<VecDeque<Command>>,
    waiting: Option<session::Waiting>,

    /// The loaded volume, and the slices, style and background (which
    /// opacity mixes toward) the renderer holds.
    anatomy: Option<crate::slices::Anatomy>,
    slices_drawn: Option<(Vec<crate::slices::SliceAt>, crate::slices::SliceStyle)>,
}

/// Opens the window the viewer draws into.
fn open_window(event_loop: &ActiveEventLoop, (w, h): (u32, u32), model: &str) -> Result<Window> {
    let attributes = Window::default_attributes()
        .with_title(format!("fiberpencil: {model}"))
        .with_inner_size(winit::dpi::PhysicalSize::new(w, h));
    event_loop.create_window(attributes).map_err(|e| Error::NoDevice(format!("the window could not be opened ({e})")))
}

/// A GPU that presents to `window`.
fn window_gpu(window: &Window, validation: bool) -> Result<Arc<Gpu>> {
    let no_handle = |e| Error::NoDevice(format!("the window gives no handle for Vulkan ({e})"));
    let handles = WindowHandles {
        display: window.display_handle().map_err(no_handle)?.as_raw(),
        window: window.window_handle().map_err(no_handle)?.as_raw(),
    };
    let mut options = GpuOptions::from_env();
    options.validation |= validation;
    options.window = Some(handles);
    Gpu::new(&options)
}

impl Panel {
    fn new(gpu: &Arc<Gpu>, window: &Window, render_pass: vk::RenderPass) -> Result<Panel> {
        let renderer = egui_ash_renderer::Renderer::with_default_allocator(
            gpu.instance(),
            gpu.physical,
            gpu.device.clone(),
            egui_ash_renderer::RenderMode::RenderPass(render_pass),
            egui_ash_renderer::Options { in_flight_frames: FRAMES_IN_FLIGHT, ..Default::default() },
        )
        .map_err(|e| Error::NoDevice(format!("the panel's renderer could not start: {e}")))?;
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(gpu.queue_family);
        // SAFETY: a plain create on a live device.
        let pool = unsafe { gpu.device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let ctx = egui::Context::default();
        // One bitmap per glyph, not one per quarter-pixel offset: with
        // every glyph in the atlas from the first frame (present.rs's
        // warm_glyphs), changing numbers add none, and so no upload waits.
        ctx.all_styles_mut(|s| s.visuals.text_options.subpixel_binning = false);
        let scale = Some(window.scale_factor() as f32);
        let winit = egui_winit::State::new(ctx.clone(), egui::ViewportId::ROOT, window, scale, None, None);
        let upload_pool = Owned::new(gpu, pool, "panel uploads");
        Ok(Panel { renderer, upload_pool, ctx, winit, textures_to_free: Vec::new() })
    }
}

impl Viewer {
    fn new(
        event_loop: &ActiveEventLoop,
        options: &Options,
        (scene, model_name): (Scene, String),
        script: Option<Vec<Command>>,
    ) -> Result<Self> {
        let window = open_window(event_loop, options.size, &model_name)?;
        let gpu = window_gpu(&window, options.validation)?;
        let size = window.inner_size();
        let swapchain = Swapchain::new(&gpu, size.width.max(1), size.height.max(1), options.vsync)?;
        let mut renderer = Renderer::with_gbuffer(&gpu, options.gbuffer)?;
        renderer.set_scene(&scene, options.seed)?;
        let mut acquired = Vec::new();
        for _ in 0..FRAMES_IN_FLIGHT {
            // SAFETY: a plain create on a live device.
            let semaphore = unsafe { gpu.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .vk("vkCreateSemaphore")?;
            acquired.push(Owned::new(&gpu, semaphore, &format!("frame slot {} acquired", acquired.len())));
        }
        let panel = Panel::new(&gpu, &window, *swapchain.render_pass)?;
        let state = panel::State::new(&scene, model_name, options, &gpu.info.name, swapchain.present_mode);
        let (jobs_tx, jobs_rx) = mpsc::channel();
        Ok(Viewer {
            panel,
            renderer,
            swapchain,
            acquired,
            gpu,
            window,
            camera: home(&scene),
            scene,
            scene_options: options.scene.clone(),
            source: (options.file.clone(), options.tsf.clone(), options.model),
            base_selection: options.scene.selection.clone(),
            seed: options.seed,
            gbuffer: options.gbuffer,
            shaders_dir: options.shaders.clone(),
            state,
            jobs_tx,
            jobs_rx,
            loading: false,
            cursor: Vec2::ZERO,
            modifiers: ModifiersState::empty(),
            drag: None,
            pressed_at: None,
            swapchain_stale: false,
            minimized: false,
            frames_drawn: 0,
            panel_uploads: 0,
            frames_skipped: 0,
            frame_times: VecDeque::new(),
            last_report: None,
            window_shot: None,
            redraw: true,
            script: script.map(VecDeque::from),
            waiting: None,
            anatomy: None,
            slices_drawn: None,
        })
        .and_then(|mut viewer| {
            if let Some(path) = &options.volume {
                viewer.load_volume(path, options.volume_index, &options.slices, options.slice_style)?;
            }
            Ok(viewer)
        })
    }

    fn busy(&self) -> bool {
        self.loading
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
}

impl Drop for Viewer {
    fn drop(&mut self) {
        // The fields drop after this: nothing may still run on them.
        self.gpu.wait_idle();
    }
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
    (1..).map(|i| format!("fiberpencil-{i:03}.png")).find(|n| !Path::new(n).exists()).expect("a free name")
}
