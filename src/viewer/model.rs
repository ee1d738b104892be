//! What changes the model: loading a file, moving thresholds or changing
//! the number of levels, reloading the shaders. Loading runs on a worker
//! thread; its result comes back as a job, and the current model stays
//! until a new one is ready. New thresholds only rewrite the draws (the
//! tubes are built on the GPU from points uploaded once), so they apply
//! at once.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::panel::{Action, Histogram};
use super::{free_screenshot_name, home, load_model, Viewer};
use crate::error::Result;
use crate::fibers::levels::Thresholds;
use crate::frame::Renderer;
use crate::scene::Scene;
use crate::shaders::Shaders;
use crate::slices::{Anatomy, SliceAt, SliceStyle};

/// Work done on another thread so that the window keeps drawing.
pub(super) enum Job {
    /// Another model, from the file.
    Loaded(Result<(Scene, String)>, PathBuf),
    /// The model again, with another selection.
    Selected(Result<Scene>),
}

impl Viewer {
    pub(super) fn apply(&mut self, action: Action) -> Result<()> {
        self.redraw = true;
        match action {
            Action::ResetView => self.camera = home(&self.scene),
            Action::Load(path) => self.load(path),
            Action::LoadVolume(path) => {
                let style = self.state.anatomy.style;
                if let Err(e) = self.load_volume(&path, 0, &[], SliceStyle { window: None, ..style }) {
                    self.state.error = Some(format!("{e}; the current volume stays"));
                }
            }
            Action::VolumeIndex(index) => {
                if let Err(e) = self.show_volume_index(index) {
                    self.state.anatomy.index = self.anatomy.as_ref().map_or(0, |a| a.index);
                    self.state.error = Some(format!("{e}; the current volume stays"));
                }
            }
            Action::Cut => match self.state.cut.cut() {
                Ok(cut) => self.set_cut(cut)?,
                Err(e) => self.state.error = Some(e),
            },
            Action::Select => self.select(),
            Action::ReloadShaders => self.reload_shaders()?,
            Action::LevelCount(n) if n != self.state.thresholds.levels() => {
                match Thresholds::quantiles(&self.scene.uncertainty, n) {
                    Ok(thresholds) => self.set_thresholds(thresholds)?,
                    Err(e) => self.state.error = Some(e.to_string()),
                }
            }
            Action::LevelCount(_) => {}
            Action::Thresholds(t) => match Thresholds::from_values(t) {
                Ok(thresholds) => self.set_thresholds(thresholds)?,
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

    /// Loads `path` on a worker thread, with as many levels as now.
    fn load(&mut self, path: PathBuf) {
        if self.loading {
            self.state.error = Some("a model is already loading".into());
            return;
        }
        self.state.load_path = path.display().to_string();
        self.state.busy = Some(format!("loading {}", path.display()));
        self.loading = true;
        let mut options = self.scene_options.clone();
        options.selection = self.state.sphere.selection(&self.base_selection);
        options.levels = Some(self.state.thresholds.levels());
        options.thresholds = None;
        let tx = self.jobs_tx.clone();
        std::thread::spawn(move || {
            let _ = tx.send(Job::Loaded(load_model(Some(&path), None, None, &options), path));
        });
    }

    /// Reads the volume at `path` (volume 0 of a 4-D one) and shows
    /// `list` of its slices (the three through its centre where empty) in
    /// `style`.
    pub(super) fn load_volume(&mut self, path: &Path, index: usize, list: &[SliceAt], style: SliceStyle) -> Result<()> {
        self.read_volume(path, index, list, style)?;
        self.update_slices()
    }

    /// Reads 3-D volume `index` of the volume at `path` (its other
    /// volumes' voxels not kept) and sets the controls as `load_volume`
    /// says; its slices are made by the next `update_slices`.
    fn read_volume(&mut self, path: &Path, index: usize, list: &[SliceAt], style: SliceStyle) -> Result<()> {
        let anatomy = Anatomy::load_index(path, index)?;
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        self.state.anatomy.path = path.display().to_string();
        self.state.anatomy.file = path.to_path_buf();
        self.state.anatomy.loaded(name.clone(), &anatomy, list, style);
        self.state.note = match anatomy.volume_count() {
            1 => format!("loaded {name}"),
            n => format!("loaded {name}: volume {index} of {}", crate::volume::volumes(n)),
        };
        self.anatomy = Some(anatomy);
        // The new volume's slices are made even where the controls are as they were.
        self.slices_drawn = None;
        Ok(())
    }

    /// Shows 3-D volume `index` of the loaded volume's file, the slices
    /// and their style (window included) as they are.
    fn show_volume_index(&mut self, index: usize) -> Result<()> {
        let a = &self.state.anatomy;
        if a.loaded.is_none() {
            return Err(crate::Error::Usage("no volume is loaded".into()));
        }
        let (file, shown, mm, style) = (a.file.clone(), a.shown, a.mm, a.style);
        self.read_volume(&file, index, &[], style)?;
        (self.state.anatomy.shown, self.state.anatomy.mm) = (shown, mm);
        self.update_slices()
    }

    /// Gives the renderer the slices the panel asks for, where they changed.
    pub(super) fn update_slices(&mut self) -> Result<()> {
        let Some(anatomy) = &self.anatomy else { return Ok(()) };
        let wanted = (self.state.anatomy.wanted(), self.state.anatomy.style);
        if self.slices_drawn.as_ref() == Some(&wanted) {
            return Ok(());
        }
        match anatomy.slices(&wanted.0, &wanted.1) {
            Ok(slices) => {
                self.renderer.set_slices(&slices)?;
                self.redraw = true;
            }
            // Not asked again until the controls change.
            Err(e) => self.state.error = Some(e),
        }
        self.slices_drawn = Some(wanted);
        Ok(())
    }

    /// Splits the fibers at `thresholds` and rewrites the draws.
    fn set_thresholds(&mut self, thresholds: Thresholds) -> Result<()> {
        let started = Instant::now();
        self.scene.set_levels(thresholds);
        self.renderer.set_scene(&self.scene, self.seed)?;
        let s = &mut self.state;
        s.level_counts = self.scene.levels.iter().map(|l| l.fibers).collect();
        s.thresholds = self.scene.thresholds.clone();
        s.triangles = self.scene.triangles_for(s.settings.tubes);
        s.error = None;
        s.note = format!("levels rebuilt in {:.0} ms", started.elapsed().as_secs_f64() * 1e3);
        Ok(())
    }

    /// Cuts the fibers by `cut` and uploads what it leaves; a model loaded
    /// later is cut by it too.
    fn set_cut(&mut self, cut: crate::fibers::cut::Cut) -> Result<()> {
        let started = Instant::now();
        self.scene.set_cut(cut.clone());
        self.scene_options.cut = cut;
        self.renderer.set_scene(&self.scene, self.seed)?;
        let s = &mut self.state;
        s.triangles = self.scene.triangles_for(s.settings.tubes);
        s.error = None;
        let ms = started.elapsed().as_secs_f64() * 1e3;
        s.note = match self.scene.cut_note() {
            Some(note) => format!("{note} ({ms:.0} ms)"),
            None => format!("uncut ({ms:.0} ms)"),
        };
        Ok(())
    }

    /// Compiles the shaders again and swaps in a renderer made with them;
    /// on any error the running renderer stays and the panel shows why.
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
        let built = Renderer::with_shaders(&self.gpu, self.gbuffer, &shaders)
            .and_then(|mut r| {
                r.set_scene(&self.scene, self.seed)?;
                r.resize(extent.width, extent.height)?;
                Ok(r)
            })
            .and_then(|mut r| {
                if let (Some(anatomy), Some((list, style))) = (&self.anatomy, &self.slices_drawn) {
                    r.set_slices(&anatomy.slices(list, style).unwrap_or_default())?;
                }
                Ok(r)
            });
        match built {
            Ok(renderer) => {
                self.gpu.wait_idle();
                self.renderer = renderer;
                self.state.error = None;
                let ms = started.elapsed().as_secs_f64() * 1e3;
                self.state.note = format!("shaders reloaded from {} in {ms:.0} ms", self.shaders_dir.display());
            }
            Err(e) => self.state.error = Some(format!("shaders not reloaded, the running ones stay: {e}")),
        }
        Ok(())
    }

    /// Takes finished background work.
    pub(super) fn poll_jobs(&mut self) -> Result<()> {
        while let Ok(job) = self.jobs_rx.try_recv() {
            self.redraw = true;
            match job {
                Job::Loaded(Ok((scene, name)), path) => {
                    self.source = (Some(path), None, None);
                    self.loaded(scene, name)?;
                }
                Job::Selected(Ok(scene)) => self.selected(scene)?,
                Job::Loaded(Err(e), _) | Job::Selected(Err(e)) => {
                    self.loading = false;
                    self.state.error = Some(format!("{e}; the current model stays"));
                }
            }
            if !self.busy() {
                self.state.busy = None;
            }
        }
        Ok(())
    }

    /// The model with its new selection replaces the current one; the
    /// view stays.
    fn selected(&mut self, scene: Scene) -> Result<()> {
        let (camera, name) = (self.camera, self.state.model.clone());
        self.loaded(scene, name)?;
        self.camera = camera;
        self.state.note = self.scene.kept.as_ref().map_or("every streamline kept".into(), |k| k.note());
        Ok(())
    }

    /// A newly loaded model replaces the current one.
    fn loaded(&mut self, scene: Scene, name: String) -> Result<()> {
        self.loading = false;
        self.renderer.set_scene(&scene, self.seed)?;
        self.camera = home(&scene);
        let s = &mut self.state;
        s.kept = scene.kept.as_ref().map_or(String::new(), |k| k.note());
        s.level_counts = scene.levels.iter().map(|l| l.fibers).collect();
        s.thresholds = scene.thresholds.clone();
        s.histogram = Histogram::new(&scene.uncertainty);
        s.fibers = scene.fibers.len();
        s.triangles = scene.triangles_for(s.settings.tubes);
        s.bounds = scene.aabb;
        s.note = format!("loaded {name}");
        s.model = name;
        s.error = None;
        self.window.set_title(&format!("fiberpencil: {}", s.model));
        self.scene = scene;
        Ok(())
    }
}
