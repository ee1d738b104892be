//! Cohort quality control: per subject, its contact sheet, its turntable
//! and its figures; for the cohort, one `index.html` (page.rs) with a row
//! a subject, flagging those far from the template or from the cohort.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::animation::Format;
use crate::pictures::{self, Turntable};
use crate::scene::{Scene, SceneOptions};
use crate::session::{Framing, Look, Session, Source, View};
use crate::slices::Anatomy;
use crate::style::LevelStyle;
use crate::{Error, Result};

pub mod page;

/// A subject's row of the cohort's page: its outputs and figures, or the
/// one sentence that says why it failed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Subject {
    /// The input file as given.
    pub file: String,
    /// Its file name: the subject's label and its outputs' stem.
    pub name: String,
    /// Why it failed; then there are no figures or pictures.
    pub error: Option<String>,
    pub figures: Option<Figures>,
    /// Its outputs, relative to the cohort's folder.
    pub sheet: Option<String>,
    pub turntable: Option<String>,
}

/// What a subject's fibers measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    pub fibers: usize,
    pub points: usize,
    /// The fibers' bounding box in world millimetres (RAS+): low, high corners.
    pub bounds: [[f32; 3]; 2],
    /// Least uncertain first: each level's fibers and uncertainty range.
    pub levels: Vec<LevelFigures>,
    /// Where the uncertainty came from (a scalar's name, a bundle distance...).
    pub uncertainty: String,
    pub histogram: Histogram,
    /// How far the bounding box's centre is from the template's (MNI152
    /// 2009 voxels' bounds), in millimetres: a subject shifted, or in
    /// another space, is far.
    pub template_distance_mm: f32,
}

/// One level's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelFigures {
    pub fibers: usize,
    /// The uncertainty range the level holds: [low, high) (the lowest and
    /// highest uncertainty at the ends).
    pub low: f32,
    pub high: f32,
}

/// The uncertainty's histogram: `counts.len()` equal bins from `low` to `high`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    pub low: f64,
    pub high: f64,
    pub counts: Vec<usize>,
}

/// What is made of every subject: how its scene is loaded, its sheet's
/// views, its turntable and how both look.
pub struct Plan {
    pub options: SceneOptions,
    pub style: LevelStyle,
    pub seed: u64,
    /// A volume drawn behind every subject (a template), if any.
    pub volume: Option<Arc<Anatomy>>,
    /// The sheet's views, each labelled.
    pub views: Vec<(String, View)>,
    pub look: Look,
    /// The turntable (of the first view) and its file's extension (gif or png).
    pub turntable: Option<(Turntable, &'static str)>,
    /// Keep pictures in which no fiber is in view.
    pub allow_empty: bool,
}

impl Plan {
    /// Refuses a blank picture, unless the plan allows empty ones.
    pub fn check(&self, picture: &crate::session::Picture) -> Result<()> {
        if self.allow_empty {
            return Ok(());
        }
        pictures::refuse_blank(picture, &self.look.settings, self.views.first().map_or(1.0, |(_, v)| v.zoom))
    }

    /// The background as 8-bit channels.
    pub fn background(&self) -> [u8; 3] {
        self.look.settings.background_u8()
    }

    /// Where subject `name`'s outputs go in `dir`: its sheet, turntable and figures.
    pub fn outputs(&self, dir: &Path, name: &str) -> (PathBuf, Option<PathBuf>, PathBuf) {
        let stem = name.replace('/', "_");
        let turntable = self.turntable.map(|(_, ext)| dir.join(format!("{stem}.turntable.{ext}")));
        (dir.join(format!("{stem}.sheet.png")), turntable, dir.join(format!("{stem}.json")))
    }
}

/// The scene of `file` as `plan` loads it; refused where nothing would
/// be drawn (unless the plan allows empty pictures).
pub fn load(plan: &Plan, file: &Path) -> Result<Scene> {
    let mut scene = Scene::load(Source::File { path: file.to_path_buf(), tsf: None }, &plan.options)?;
    scene.style(&plan.style.colors, &plan.style.hidden)?;
    scene.seed = plan.seed;
    scene.volume = plan.volume.clone();
    if !plan.allow_empty && scene.drawn().is_empty() {
        return Err(Error::Usage(format!("{}: no shown level has a tube to draw", scene.name)));
    }
    Ok(scene)
}

/// A file's name (the last component of its path).
pub fn name_of(file: &Path) -> String {
    file.file_name().map_or_else(|| file.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// Each file's label and outputs' stem: the fewest last components of
/// its path that no other file shares (`sub-01/tracts.trx` where every
/// subject's file is `tracts.trx`); refused where two files are one path.
pub fn names(files: &[PathBuf]) -> Result<Vec<String>> {
    let suffixes = |file: &Path| {
        let parts: Vec<String> = file.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
        (1..=parts.len()).map(|k| parts[parts.len() - k..].join("/")).collect::<Vec<_>>()
    };
    let all: Vec<Vec<String>> = files.iter().map(|f| suffixes(f)).collect();
    // How many files end in each suffix (each file counted once).
    let mut ending = std::collections::HashMap::<&str, usize>::new();
    for file in &all {
        for suffix in file.iter().collect::<std::collections::HashSet<_>>() {
            *ending.entry(suffix.as_str()).or_default() += 1;
        }
    }
    files
        .iter()
        .zip(&all)
        .map(|(file, suffixes)| {
            let unique = suffixes.iter().find(|s| ending[s.as_str()] == 1).cloned();
            unique.ok_or_else(|| Error::Usage(format!("{} is given twice", file.display())))
        })
        .collect()
}

/// Where a subject's time went, in seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// Loading the file, its uncertainty and levels.
    pub load: f64,
    /// Drawing its pictures (each frame and its readback).
    pub pictures: f64,
    /// Everything: the above, encoding and writing its outputs.
    pub total: f64,
    /// How many pictures were drawn (none where its outputs were reused).
    pub drawn: u32,
}

/// The subject of `file`: its outputs in `dir` reused where they are all
/// newer than the file (a rerun), else drawn anew; a failure is its row's
/// sentence, not the end of the cohort. Also where its time went.
pub fn subject(session: &mut Session, plan: &Plan, file: &Path, name: &str, dir: &Path) -> (Subject, Timing) {
    let started = std::time::Instant::now();
    let name = name.to_string();
    let mut timing = Timing::default();
    if let Some(done) = up_to_date(plan, file, dir, &name) {
        return (done, Timing { total: started.elapsed().as_secs_f64(), ..timing });
    }
    let mut subject =
        Subject { file: file.display().to_string(), name, error: None, figures: None, sheet: None, turntable: None };
    if let Err(e) = draw(session, plan, file, dir, &mut subject, &mut timing) {
        subject = Subject { error: Some(e.to_string()), figures: None, sheet: None, turntable: None, ..subject };
    }
    let json = serde_json::to_string_pretty(&subject).expect("a subject serialises") + "\n";
    let (_, _, figures) = plan.outputs(dir, &subject.name);
    if let Err(e) = crate::output::write_text(&figures, true, &json) {
        subject.error.get_or_insert(e.to_string());
    }
    (subject, Timing { total: started.elapsed().as_secs_f64(), ..timing })
}

/// The subject as its figures file says, where that file, its sheet and
/// its turntable are all newer than `file` and it did not fail.
fn up_to_date(plan: &Plan, file: &Path, dir: &Path, name: &str) -> Option<Subject> {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let input = modified(file)?;
    let (sheet, turntable, figures) = plan.outputs(dir, name);
    let outputs = [Some(sheet), turntable, Some(figures.clone())];
    if !outputs.iter().flatten().all(|p| modified(p).is_some_and(|t| t >= input)) {
        return None;
    }
    let subject: Subject = serde_json::from_str(&std::fs::read_to_string(&figures).ok()?).ok()?;
    (subject.error.is_none() && subject.file == file.display().to_string()).then_some(subject)
}

/// Loads the subject, measures it, and writes its sheet and turntable.
fn draw(
    session: &mut Session,
    plan: &Plan,
    file: &Path,
    dir: &Path,
    subject: &mut Subject,
    timing: &mut Timing,
) -> Result<()> {
    let started = std::time::Instant::now();
    let scene = load(plan, file)?;
    timing.load = started.elapsed().as_secs_f64();
    subject.figures = Some(figures(&scene));
    let check = |picture: &crate::session::Picture| plan.check(picture);
    let (sheet_path, turntable_path, _) = plan.outputs(dir, &subject.name);
    let started = std::time::Instant::now();
    let tiles = pictures::tiles(session, &scene, &plan.views, &plan.look, &check)?;
    timing.pictures = started.elapsed().as_secs_f64();
    timing.drawn = plan.views.len() as u32;
    let sheet = crate::sheet::compose(&[crate::sheet::Row { label: None, tiles }], plan.background())?;
    crate::image::write_png(&sheet_path, true, sheet.image.width, sheet.image.height, &sheet.image.pixels)?;
    subject.sheet = Some(name_of(&sheet_path));
    if let (Some((turntable, _)), Some(path), Some((_, view))) = (plan.turntable, turntable_path, plan.views.first()) {
        let format = crate::animation::format_of(&path, false)?;
        debug_assert!(matches!(format, Format::Gif | Format::Apng));
        timing.pictures +=
            pictures::write_turntable(session, &scene, view, &plan.look, turntable, (&path, format, true), &check)?;
        timing.drawn += turntable.frames;
        subject.turntable = Some(name_of(&path));
    }
    Ok(())
}

/// The figures of `scene`'s fibers.
pub fn figures(scene: &Scene) -> Figures {
    let fibers = &scene.fibers;
    let (lo, hi) = fibers.bounds();
    let thresholds = &scene.thresholds.values;
    let (low, high, counts) = crate::fibers::uncertainty::bin(&scene.uncertainty, 20);
    let levels = scene
        .levels
        .iter()
        .enumerate()
        .map(|(i, level)| LevelFigures {
            fibers: level.fibers,
            low: if i == 0 { low as f32 } else { thresholds[i - 1] },
            high: thresholds.get(i).copied().unwrap_or(high as f32),
        })
        .collect();
    let Framing::Box(t_lo, t_hi) = Framing::MNI else { unreachable!("the template's frame is a box") };
    Figures {
        fibers: fibers.len(),
        points: fibers.points.len(),
        bounds: [lo.to_array(), hi.to_array()],
        levels,
        uncertainty: scene.source.to_string(),
        histogram: Histogram { low, high, counts },
        template_distance_mm: ((lo + hi) * 0.5).distance((t_lo + t_hi) * 0.5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_fewest_last_components_no_other_file_shares() {
        let files: Vec<PathBuf> =
            ["study/sub-01/dwi/tracts.trx", "study/sub-02/dwi/tracts.trx", "other/a.trk", "b.trk"]
                .map(PathBuf::from)
                .to_vec();
        assert_eq!(names(&files).unwrap(), ["sub-01/dwi/tracts.trx", "sub-02/dwi/tracts.trx", "a.trk", "b.trk"]);
        let twice = [PathBuf::from("x/a.trk"), PathBuf::from("x/a.trk")];
        assert_eq!(names(&twice).unwrap_err().to_string(), "x/a.trk is given twice");
    }
}
