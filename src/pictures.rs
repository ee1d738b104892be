//! Many pictures of one session: a contact sheet's tiles (one a view) and
//! a turntable's frames, drawn one at a time on the session's device, the
//! scene uploaded once for all of them.

use std::path::Path;

use crate::animation::{self, Animation, Format};
use crate::image::Rgba;
use crate::scene::Scene;
use crate::session::{named_view, Look, Picture, Session, View};
use crate::{Error, Result};

/// What each picture must pass before it is kept: the command line's
/// refusal of a blank picture, or nothing.
pub type Check<'a> = &'a dyn Fn(&Picture) -> Result<()>;

/// The views a list of radiological names gives, each `base` with that
/// name's azimuth and elevation, labelled by the name.
pub fn named_views(names: &[String], base: &View) -> Result<Vec<(String, View)>> {
    names
        .iter()
        .map(|name| {
            let (azimuth, elevation) = named_view(name).ok_or_else(|| {
                Error::Usage(format!("{name:?} is not a view: left, right, superior, inferior, anterior or posterior"))
            })?;
            Ok((name.clone(), View { azimuth, elevation, ..base.clone() }))
        })
        .collect()
}

/// Refuses a picture of a scene with something to draw that came out
/// blank (every pixel the background).
pub fn refuse_blank(picture: &Picture, settings: &crate::settings::Settings, zoom: f32) -> Result<()> {
    if picture.is_blank(settings.background) {
        return Err(Error::Usage(format!(
            "the picture would be blank: no fiber is in view (at zoom {zoom} the model may be too small to see, or the camera inside it); pass --allow-empty to write it anyway"
        )));
    }
    Ok(())
}

/// One labelled tile a view of `scene`.
pub fn tiles(
    session: &mut Session,
    scene: &Scene,
    views: &[(String, View)],
    look: &Look,
    check: Check,
) -> Result<Vec<(String, Rgba)>> {
    let mut tiles = Vec::with_capacity(views.len());
    for (label, view) in views {
        let picture = session.render(scene, view, look)?;
        check(&picture)?;
        tiles.push((label.clone(), picture.into_image()));
    }
    Ok(tiles)
}

/// A turntable: how many frames over how many degrees, and how fast it plays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Turntable {
    pub frames: u32,
    pub degrees: f32,
    pub fps: f32,
}

/// Writes the turntable of `view` of `scene` to `path` in `format`, each
/// frame drawn as it is written (never all of them in memory); the
/// seconds spent drawing the frames (the rest went to encoding them).
pub fn write_turntable(
    session: &mut Session,
    scene: &Scene,
    view: &View,
    look: &Look,
    turntable: Turntable,
    (path, format, overwrite): (&Path, Format, bool),
    check: Check,
) -> Result<f64> {
    let views = view.turntable(scene, turntable.frames, turntable.degrees)?;
    let (width, height) = view.size;
    let animation = Animation { width, height, frames: turntable.frames, fps: turntable.fps };
    let mut drawing = 0.0;
    animation::write(path, overwrite, format, &animation, &mut |i| {
        let started = std::time::Instant::now();
        let picture = session.render(scene, &views[i as usize], look)?;
        drawing += started.elapsed().as_secs_f64();
        check(&picture)?;
        Ok(picture.into_image())
    })?;
    Ok(drawing)
}
