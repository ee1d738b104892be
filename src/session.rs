//! The library's front door: a `Session` keeps one device and its
//! pipelines and draws any number of pictures, of any number of scenes,
//! each uploaded once while it is the one drawn. The command line, the
//! viewer's model loading and the Python package all draw through it; it
//! prints nothing.
//!
//! ```
//! use fiberpencil::gpu::GpuOptions;
//! use fiberpencil::scene::{Scene, SceneOptions};
//! use fiberpencil::session::{Look, Session, Source, View};
//!
//! # fn main() -> fiberpencil::Result<()> {
//! // The embedded scene, loaded once: its uncertainty, two levels.
//! let scene = Scene::load(Source::Embedded, &SceneOptions::pencil())?;
//! // Validation messages fail the picture that caused them.
//! let mut session = Session::new(&GpuOptions { validation: true, ..GpuOptions::from_env() })?;
//! let look = Look::default();
//! for azimuth in [0.0, 90.0, 180.0] {
//!     let view = View { azimuth, size: (96, 64), ..View::default() };
//!     let picture = session.render(&scene, &view, &look)?;
//!     assert_eq!(picture.rgba.len(), 96 * 64 * 4);
//!     assert!(!picture.is_blank(look.settings.background));
//! }
//! # Ok(())
//! # }
//! ```

use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;
use glam::{Vec2, Vec3};

use crate::camera::Camera;
use crate::fibers::{self, synthetic, Fibers};
use crate::frame::plan::Plan;
use crate::frame::{FrameReport, Renderer};
use crate::gpu::{DeviceInfo, Gpu, GpuOptions};
use crate::scene::{Scene, SceneOptions};
use crate::settings::{GBuffer, Settings};
use crate::slices::{Slice, SliceAt, SliceStyle};
use crate::stats::Stats;
use crate::{Error, Result};

/// Where a scene's fibers come from.
pub enum Source {
    /// The embedded scene (`data/stroke.trk.gz`).
    Embedded,
    /// A fiber file (any format `fibers::load` reads), with MRtrix .tsf
    /// per-point scalars for a .tck.
    File { path: PathBuf, tsf: Option<PathBuf> },
    /// A generated model.
    Model { model: synthetic::Model, seed: u64 },
    /// Fibers made elsewhere (the Python package's), and a name to show.
    Fibers { fibers: Fibers, name: String },
}

impl Scene {
    /// The scene of `source` with `options`: the fibers loaded, their
    /// uncertainty and levels. What the loader worked around is in
    /// `fibers.warnings`; nothing is printed.
    pub fn load(source: Source, options: &SceneOptions) -> Result<Scene> {
        let (fibers, name) = match source {
            Source::Embedded => fibers::load_named(None, None, None)?,
            Source::File { path, tsf } => fibers::load_named(Some(&path), tsf.as_deref(), None)?,
            Source::Model { model, seed } => fibers::load_named(None, None, Some((model, seed)))?,
            Source::Fibers { fibers, name } => {
                fibers.validate(std::path::Path::new(&name))?;
                (fibers, name)
            }
        };
        let mut scene = Scene::new(fibers, options)?;
        scene.name = name;
        Ok(scene)
    }
}

/// Where the camera looks from, how close, and the picture's size.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Degrees about the superior axis; 0 looks from the right.
    pub azimuth: f32,
    /// Degrees above the axial plane.
    pub elevation: f32,
    /// Degrees about the viewing axis, counter-clockwise on screen (after `up`).
    pub roll: f32,
    /// A world direction (RAS+) to point up on screen, by rolling the view
    /// about its axis; none: the view's own up (superior, or anterior from
    /// above and below).
    pub up: Option<Vec3>,
    /// A parallel (orthographic) projection instead of a perspective one.
    pub parallel: bool,
    /// Degrees the model turns about the view's vertical axis (after `up`
    /// and `roll`): a turntable's frame. From a view of elevation 0 it is
    /// the same as adding it to the azimuth.
    pub turn: f32,
    /// 1 fits the framed box in the picture; 2 is twice as close.
    pub zoom: f32,
    /// Shift of the model on screen, in half picture heights (x right, y up).
    pub pan: [f32; 2],
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// What the camera frames.
    pub frame: Framing,
}

/// What a view frames at zoom 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Framing {
    /// The scene's fibers' bounding box: each model fills its picture.
    Model,
    /// The bounds of the scene's volume (its fibers' without one).
    Volume,
    /// A box in world millimetres, the same for every scene: subjects in
    /// one space are framed alike, and one shifted or in another space shows.
    Box(Vec3, Vec3),
}

impl Framing {
    /// The MNI152 2009 template's voxels' bounds (data/MNI152_2009_template.nii.gz).
    pub const MNI: Framing = Framing::Box(Vec3::new(-96.5, -132.5, -78.5), Vec3::new(96.5, 96.5, 114.5));
}

/// The six views by the radiological names (RAS+): where the camera looks
/// from, as (azimuth, elevation) in degrees. Seen from the right the nose
/// points right; from above and below, anterior is up; from the front the
/// patient's right is on the picture's left.
pub fn named_view(name: &str) -> Option<(f32, f32)> {
    Some(match name {
        "right" => (0.0, 0.0),
        "left" => (180.0, 0.0),
        "anterior" => (90.0, 0.0),
        "posterior" => (-90.0, 0.0),
        "superior" => (-90.0, 90.0),
        "inferior" => (90.0, -90.0),
        _ => return None,
    })
}

impl Default for View {
    fn default() -> Self {
        View {
            azimuth: 0.0,
            elevation: 0.0,
            roll: 0.0,
            up: None,
            parallel: false,
            turn: 0.0,
            zoom: 1.0,
            pan: [0.0; 2],
            size: (1380, 900),
            frame: Framing::Model,
        }
    }
}

impl View {
    /// The camera of this view of `scene`; refused where `up` lies along
    /// the viewing axis (it points nowhere on screen).
    pub fn camera(&self, scene: &Scene) -> Result<Camera> {
        let (lo, hi) = match self.frame {
            Framing::Model => scene.aabb,
            Framing::Volume => scene.volume.as_ref().map_or(scene.aabb, |v| v.bounds),
            Framing::Box(lo, hi) => (lo, hi),
        };
        let (model_lo, model_hi) = scene.aabb;
        let corners: Vec<Vec3> = (0..8)
            .map(|c| Vec3::select(glam::BVec3::new(c & 1 != 0, c & 2 != 0, c & 4 != 0), model_hi, model_lo))
            .collect();
        // The depth range holds the fibers where the box framed does not.
        let mut camera = Camera::framing(lo, hi, self.azimuth, self.elevation, self.zoom).holding(&corners);
        camera.parallel = self.parallel;
        if let Some(up) = self.up {
            let (right, view_up, _) = camera.basis();
            let on_screen = Vec2::new(up.dot(right), up.dot(view_up));
            // NaN-safe: a direction that points nowhere (or is not finite) is refused.
            if on_screen.length().partial_cmp(&(1e-3 * up.length())) != Some(std::cmp::Ordering::Greater) {
                return Err(Error::Usage(format!(
                    "--up {},{},{} lies along the viewing axis (azimuth {}, elevation {}): it points nowhere on screen",
                    up.x, up.y, up.z, self.azimuth, self.elevation
                )));
            }
            // Rolling the model counter-clockwise by θ turns the direction at angle φ to φ + θ.
            camera.roll(std::f32::consts::FRAC_PI_2 - on_screen.y.atan2(on_screen.x));
        }
        camera.roll(self.roll.to_radians());
        // Turning the model by -θ about the view's vertical turns the eye by θ about it.
        camera.spin = (glam::Quat::from_rotation_y(-self.turn.to_radians()) * camera.spin).normalize();
        camera.pan = Vec2::from(self.pan);
        Ok(camera)
    }

    /// A turntable of this view of `scene`: `frames` views turning by
    /// `degrees` in all (the last a step short of it), each zoomed so that
    /// every frame is seen from the same distance, the one at which the
    /// whole framed box fits every frame: the model does not breathe.
    pub fn turntable(&self, scene: &Scene, frames: u32, degrees: f32) -> Result<Vec<View>> {
        let step = degrees / frames.max(1) as f32;
        let aspect = self.size.0 as f32 / self.size.1.max(1) as f32;
        let turned: Vec<View> =
            (0..frames).map(|i| View { turn: self.turn + step * i as f32, ..self.clone() }).collect();
        let fits = turned
            .iter()
            .map(|v| {
                let camera = v.camera(scene)?;
                let fit = if camera.parallel { camera.half_height(aspect) } else { camera.distance(aspect) };
                Ok(fit * camera.zoom)
            })
            .collect::<Result<Vec<f32>>>()?;
        let most = fits.iter().copied().fold(0.0f32, f32::max);
        Ok(turned.into_iter().zip(fits).map(|(v, fit)| View { zoom: self.zoom * fit / most, ..v }).collect())
    }

    fn extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.size.0, height: self.size.1 }
    }
}

/// How a picture is drawn: the passes' settings, the G-buffers' format,
/// and the scene's volume's slices, if it has one.
#[derive(Clone, Debug)]
pub struct Look {
    pub settings: Settings,
    pub gbuffer: GBuffer,
    /// The slices drawn of the scene's volume; none: all three through its
    /// centre. Nothing is drawn of a scene without a volume.
    pub slices: Option<Vec<SliceAt>>,
    pub slice_style: SliceStyle,
    /// Draw the orientation marker (src/marker.rs) in the picture's corner
    /// (with --color-by direction it is always drawn, its axes in their
    /// colours: the legend).
    pub marker: bool,
}

impl Default for Look {
    /// The pencil style with its defaults.
    fn default() -> Self {
        Look {
            settings: Settings::pencil(),
            gbuffer: GBuffer::Rgba32f,
            slices: None,
            slice_style: SliceStyle::default(),
            marker: false,
        }
    }
}

impl Look {
    /// The slices of `scene`'s volume this look draws (none without one).
    pub fn slices_of(&self, scene: &Scene) -> Result<Vec<Slice>> {
        let Some(anatomy) = &scene.volume else { return Ok(Vec::new()) };
        let list = self.slices.clone().unwrap_or_else(|| anatomy.centre_slices());
        anatomy.slices(&list, &self.slice_style).map_err(|why| Error::Usage(format!("{}: {why}", anatomy.name)))
    }

    /// What a frame of `scene` in `view` does, pass by pass, without a GPU.
    pub fn plan(&self, scene: &Scene, view: &View) -> Result<Plan> {
        let corners: Vec<Vec3> = self.slices_of(scene)?.iter().flat_map(|s| s.corners()).collect();
        let slices = (&corners[..], self.slice_style.opacity);
        Ok(Plan::resolve(&self.settings, &view.camera(scene)?, view.extent(), scene.radius, &scene.drawn(), slices))
    }

    /// The tubes' radius in millimetres as drawn in `view` of `scene`.
    pub fn tube_radius(&self, scene: &Scene, view: &View) -> Result<f32> {
        Ok(self.settings.tube_radius(&view.camera(scene)?, view.extent(), scene.radius))
    }
}

/// One picture: RGBA8 rows, top row first, and what the GPU measured.
#[derive(Clone, Debug)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    pub report: FrameReport,
    /// Which of its session's pictures this is (from 1).
    pub number: u64,
}

impl Picture {
    /// Whether every pixel is `background` (each channel within 1 of its 255 steps).
    pub fn is_blank(&self, background: [f32; 3]) -> bool {
        let bg = background.map(|c| (c * 255.0).round() as i32);
        self.rgba.chunks_exact(4).all(|p| (0..3).all(|k| (p[k] as i32 - bg[k]).abs() <= 1))
    }

    /// Its pixels as an image.
    pub fn into_image(self) -> crate::image::Rgba {
        crate::image::Rgba { width: self.width, height: self.height, pixels: self.rgba }
    }

    /// The picture as a PNG file at `path` (written to a temporary file and
    /// renamed into place; an existing file only with `overwrite`).
    pub fn save_png(&self, path: &std::path::Path, overwrite: bool) -> Result<()> {
        crate::image::write_png(path, overwrite, self.width, self.height, &self.rgba)
    }
}

/// What a renderer holds now: the scene (its revision and texture seed)
/// and the slices (the volume, the list and their colours).
#[derive(PartialEq)]
struct Uploaded {
    scene: (u64, u64),
    slices: Option<(u64, Vec<SliceAt>, SliceStyle)>,
}

/// A device, its pipelines, and the scene and slices last drawn.
pub struct Session {
    gpu: Arc<Gpu>,
    /// One renderer per G-buffer format asked for, made on first use; the
    /// scene it holds.
    renderers: Vec<(GBuffer, Renderer, Option<Uploaded>)>,
    counters: bool,
    pictures: u64,
    /// The validation layer's messages already reported.
    reported: usize,
}

impl Session {
    /// A session on the device `options` pick (`FIBERPENCIL_DEVICE`,
    /// `FIBERPENCIL_VALIDATION`: `GpuOptions::from_env`).
    pub fn new(options: &GpuOptions) -> Result<Session> {
        Ok(Session { gpu: Gpu::new(options)?, renderers: Vec::new(), counters: false, pictures: 0, reported: 0 })
    }

    pub fn device(&self) -> &DeviceInfo {
        &self.gpu.info
    }

    /// Counts each pass's work (pipeline statistics) from the next picture
    /// on; false where the device cannot.
    pub fn set_counters(&mut self, on: bool) -> bool {
        self.counters = on && self.gpu.info.pipeline_statistics;
        self.counters == on
    }

    /// The renderer for `gbuffer`, with `scene` and its slices in `look`
    /// uploaded, at the view's size.
    fn renderer(&mut self, scene: &Scene, view: &View, look: &Look) -> Result<&mut Renderer> {
        let at = match self.renderers.iter().position(|(g, ..)| *g == look.gbuffer) {
            Some(at) => at,
            None => {
                self.renderers.push((look.gbuffer, Renderer::with_gbuffer(&self.gpu, look.gbuffer)?, None));
                self.renderers.len() - 1
            }
        };
        let (_, renderer, uploaded) = &mut self.renderers[at];
        let slices_key = scene.volume.as_ref().map(|v| {
            let list = look.slices.clone().unwrap_or_else(|| v.centre_slices());
            (v.id, list, look.slice_style)
        });
        let want = Uploaded { scene: (scene.revision(), scene.seed), slices: slices_key };
        let current = uploaded.take();
        if current.as_ref().map(|u| u.scene) != Some(want.scene) {
            renderer.set_scene(scene, scene.seed)?;
        }
        if current.as_ref().map(|u| &u.slices) != Some(&want.slices) {
            renderer.set_slices(&look.slices_of(scene)?)?;
        }
        *uploaded = Some(want);
        if renderer.extent() != Some(view.extent()) {
            renderer.resize(view.size.0, view.size.1)?;
        }
        renderer.set_counters(self.counters);
        Ok(renderer)
    }

    /// Fails, once, where the validation layer spoke since the last check.
    fn check_validation(&mut self) -> Result<()> {
        let seen = std::mem::replace(&mut self.reported, self.gpu.validation_messages().len());
        self.gpu.check_validation_since(seen)
    }

    /// Draws `scene` in `view` and `look`, and reads the picture back.
    pub fn render(&mut self, scene: &Scene, view: &View, look: &Look) -> Result<Picture> {
        let direction = look.settings.color_by == crate::settings::ColorBy::Direction;
        refuse_mono_in_colour(scene.palette, &look.settings)?;
        let camera = view.camera(scene)?;
        let renderer = self.renderer(scene, view, look)?;
        let report = renderer.render(scene, &camera, &look.settings)?;
        let mut rgba = renderer.read_color()?;
        self.check_validation()?;
        self.pictures += 1;
        if look.marker || direction {
            let mut image = crate::image::Rgba { width: view.size.0, height: view.size.1, pixels: rgba };
            let (right, up, toward) = camera.basis();
            let light = look.settings.background.iter().sum::<f32>() > 1.5;
            let colours = match (direction, light) {
                (true, _) => crate::marker::DIRECTION_COLOURS,
                (false, true) => [[0; 3]; 3],
                (false, false) => [[255; 3]; 3],
            };
            crate::marker::draw(&mut image, right, up, toward, colours);
            rgba = image.pixels;
        }
        Ok(Picture { width: view.size.0, height: view.size.1, rgba, report, number: self.pictures })
    }

    /// What `picture`, the last this session drew, achieves (`stats.rs`).
    pub fn measure(&mut self, scene: &Scene, view: &View, look: &Look, picture: &Picture) -> Result<Stats> {
        if picture.number != self.pictures {
            return Err(Error::Usage("only the last picture a session drew can be measured".into()));
        }
        let camera = view.camera(scene)?;
        let renderer = self.renderer(scene, view, look)?;
        let stats = crate::stats::measure(renderer, scene, &camera, &look.settings, &picture.rgba)?;
        self.check_validation()?;
        Ok(stats)
    }
}

/// Refuses direction colours with `--palette mono`, which draws in greys only.
pub fn refuse_mono_in_colour(
    palette: crate::fibers::levels::Palette,
    settings: &crate::settings::Settings,
) -> Result<()> {
    if settings.color_by == crate::settings::ColorBy::Direction && palette == crate::fibers::levels::Palette::Mono {
        return Err(Error::Usage("--palette mono draws in greys only: not with --color-by direction".into()));
    }
    Ok(())
}
