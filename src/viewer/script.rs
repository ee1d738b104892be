//! `view --script FILE`: a session of input events, panel actions and
//! waits, one command per line (`#` starts a comment). The viewer runs
//! them in order between frames, and only while no background work
//! (loading a model) is running:
//!
//! ```text
//! wait N [MS]                 draw N frames; fail if they take over MS milliseconds (60000)
//! sleep MS                    let MS milliseconds pass (frames or not)
//! resize W H                  ask for a W x H window and wait until a frame has that size
//! minimize | restore          minimise the window, or restore it
//! drag X0 Y0 X1 Y1 [shift|ctrl]   a left-button drag in window pixels, in 8 moves
//! scroll LINES                the mouse wheel (positive zooms in)
//! key K                       a key, as on the keyboard (see --help)
//! levels N                    the number of levels
//! threshold I VALUE           moves threshold I (1-based)
//! load PATH                   loads a model
//! volume PATH                 loads a volume and shows its three centre slices
//! volume-index N              shows 3-D volume N of the loaded 4-D (to 7-D) volume
//! slice PLANE MM|off          shows the axial, coronal or sagittal slice at MM, or hides it
//! slice-window LOW HIGH       the slices' window
//! slab PLANE:MM:THICKNESS|off  cuts the fibers to a slab (as --slab), or turns it off
//! clip PLANE:MM:+|-|off       turns on a clip plane (as --clip; 3 at most), or every clip off
//! sphere include|exclude|off  places the selection sphere by the next click (keeping or dropping
//!                             what passes through it), or removes it
//! sphere-radius MM            the sphere's radius
//! click X Y                   a left click in window pixels
//! reload-shaders              compiles shaders-glsl/ again
//! screenshot PATH [WxH]       the view as PNG; at WxH offscreen
//! window-screenshot PATH      the whole window, panel included
//! report PATH                 what the panel shows, as JSON
//! quit
//! ```

use std::path::{Path, PathBuf};

use glam::Vec2;

use crate::error::{Error, Result};

/// How long `wait N` lets N frames take.
pub const DEFAULT_WAIT_MS: u64 = 60_000;

/// The keys the viewer acts on, by the names `key` takes.
pub const KEYS: &[&str] = &["r", "s", "k", "m", "1", "2", "3", "4", "+", "=", "-", "f5", "f12", "h", "q", "escape"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Modifier {
    None,
    Shift,
    Ctrl,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Frames, and the milliseconds they may take at most.
    Wait(u32, u64),
    Sleep(u64),
    Resize(u32, u32),
    Minimize,
    Restore,
    Drag {
        from: Vec2,
        to: Vec2,
        modifier: Modifier,
    },
    Scroll(f32),
    Key(String),
    Levels(usize),
    Threshold(usize, f32),
    Load(PathBuf),
    Volume(PathBuf),
    VolumeIndex(usize),
    Slice(crate::slices::Axis, Option<f32>),
    SliceWindow(f32, f32),
    Slab(Option<crate::fibers::cut::Slab>),
    /// The sphere's kind (None: removed).
    Sphere(Option<super::select::Kind>),
    SphereRadius(f32),
    Click(Vec2),
    Clip(Option<crate::fibers::cut::Clip>),
    ReloadShaders,
    Screenshot(PathBuf, Option<(u32, u32)>),
    WindowScreenshot(PathBuf),
    Report(PathBuf),
    Quit,
}

/// Reads a script; an unknown command or a bad argument names its line.
pub fn load(path: &Path) -> Result<Vec<Command>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        action: "read",
        source,
    })?;
    parse(&text).map_err(|(line, e)| Error::Usage(format!("{}:{line}: {e}", path.display())))
}

pub fn parse(text: &str) -> std::result::Result<Vec<Command>, (usize, String)> {
    let mut commands = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        commands.push(parse_line(line).map_err(|e| (n + 1, e))?);
    }
    Ok(commands)
}

/// The largest window a script may ask for, each way.
const MAX_WINDOW: u32 = 8192;

fn number<T: std::str::FromStr>(word: Option<&str>, what: &str) -> std::result::Result<T, String> {
    let word = word.ok_or_else(|| format!("{what} is missing"))?;
    if word.parse::<f64>().is_ok_and(|v| !v.is_finite()) {
        return Err(format!("{word:?} is not a finite {what}"));
    }
    word.parse().map_err(|_| format!("{word:?} is not a valid {what}"))
}

/// One line of a script as its command. One of the two functions over 80
/// lines: an arm per command, in the order the module's doc lists them.
fn parse_line(line: &str) -> std::result::Result<Command, String> {
    let mut words = line.split_whitespace();
    let command = words.next().unwrap_or_default();
    let mut rest = || words.next();
    let path = |w: Option<&str>| w.map(PathBuf::from).ok_or_else(|| "a path is missing".to_string());
    let parsed = match command {
        "wait" => {
            let frames = number(rest(), "frame count")?;
            let deadline = match rest() {
                Some(ms) => number(Some(ms), "number of milliseconds")?,
                None => DEFAULT_WAIT_MS,
            };
            Command::Wait(frames, deadline)
        }
        "sleep" => Command::Sleep(number(rest(), "number of milliseconds")?),
        "resize" => {
            let (w, h) = (number(rest(), "width")?, number(rest(), "height")?);
            if w == 0 || h == 0 {
                return Err("a window is at least 1x1 (use minimize)".into());
            }
            if w > MAX_WINDOW || h > MAX_WINDOW {
                return Err(format!("a window is at most {MAX_WINDOW}x{MAX_WINDOW}"));
            }
            Command::Resize(w, h)
        }
        "minimize" | "minimise" => Command::Minimize,
        "restore" => Command::Restore,
        "drag" => {
            let from = Vec2::new(number(rest(), "x")?, number(rest(), "y")?);
            let to = Vec2::new(number(rest(), "x")?, number(rest(), "y")?);
            let modifier = match rest() {
                None => Modifier::None,
                Some("shift") => Modifier::Shift,
                Some("ctrl") => Modifier::Ctrl,
                Some(m) => return Err(format!("{m:?}: a drag's modifier is shift or ctrl")),
            };
            Command::Drag { from, to, modifier }
        }
        "scroll" => Command::Scroll(number(rest(), "number of lines")?),
        "key" => {
            let key = rest().ok_or("a key is missing")?.to_lowercase();
            if !KEYS.contains(&key.as_str()) {
                return Err(format!("{key:?} is not one of the viewer's keys ({})", KEYS.join(" ")));
            }
            Command::Key(key)
        }
        "levels" => Command::Levels(number(rest(), "number of levels")?),
        "threshold" => Command::Threshold(number(rest(), "threshold index")?, number(rest(), "threshold value")?),
        "load" => Command::Load(path(rest())?),
        "volume" => Command::Volume(path(rest())?),
        "volume-index" => Command::VolumeIndex(number(rest(), "volume index")?),
        "sphere" => match rest() {
            Some("include") => Command::Sphere(Some(super::select::Kind::Include)),
            Some("exclude") => Command::Sphere(Some(super::select::Kind::Exclude)),
            Some("off") => Command::Sphere(None),
            other => return Err(format!("{other:?}: sphere takes include, exclude or off")),
        },
        "sphere-radius" => Command::SphereRadius(number(rest(), "radius in millimetres")?),
        "click" => Command::Click(Vec2::new(number(rest(), "x")?, number(rest(), "y")?)),
        "slab" => match rest().ok_or("slab takes PLANE:MM:THICKNESS or off")? {
            "off" => Command::Slab(None),
            slab => Command::Slab(Some(crate::fibers::cut::parse_slab(slab)?)),
        },
        "clip" => match rest().ok_or("clip takes PLANE:MM:+, PLANE:MM:- or off")? {
            "off" => Command::Clip(None),
            clip => Command::Clip(Some(crate::fibers::cut::parse_clip(clip)?)),
        },
        "slice" => {
            use crate::slices::Axis;
            let axis = match rest() {
                Some("axial") => Axis::Axial,
                Some("coronal") => Axis::Coronal,
                Some("sagittal") => Axis::Sagittal,
                other => return Err(format!("{other:?}: a slice is axial, coronal or sagittal")),
            };
            match rest() {
                Some("off") => Command::Slice(axis, None),
                mm => Command::Slice(axis, Some(number(mm, "position in millimetres")?)),
            }
        }
        "slice-window" => {
            let (lo, hi): (f32, f32) = (number(rest(), "low value")?, number(rest(), "high value")?);
            if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
                return Err(format!("the window {lo} {hi} must be LOW below HIGH"));
            }
            Command::SliceWindow(lo, hi)
        }
        "reload-shaders" => Command::ReloadShaders,
        "screenshot" => {
            let file = path(rest())?;
            let size = match rest() {
                None => None,
                Some(s) => {
                    let bad = || format!("{s:?} is not a size like 1920x1080");
                    let (w, h) = s.split_once('x').ok_or_else(bad)?;
                    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
                    if w == 0 || h == 0 || w > 16384 || h > 16384 {
                        return Err(bad());
                    }
                    Some((w, h))
                }
            };
            Command::Screenshot(file, size)
        }
        "window-screenshot" => Command::WindowScreenshot(path(rest())?),
        "report" => Command::Report(path(rest())?),
        "quit" => Command::Quit,
        other => return Err(format!("unknown command {other:?}")),
    };
    if let Some(extra) = words.next() {
        return Err(format!("{extra:?} is one argument too many for {command}"));
    }
    Ok(parsed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_command_and_names_the_bad_line() {
        let script = "wait 3 # frames\n\nresize 640 480\ndrag 1 2 3.5 4 shift\nscreenshot a.png 800x600\nthreshold 1 0.25\nquit\n";
        let commands = parse(script).unwrap();
        assert_eq!(commands.len(), 6);
        assert_eq!(commands[0], Command::Wait(3, DEFAULT_WAIT_MS));
        assert_eq!(parse("wait 2 500").unwrap(), [Command::Wait(2, 500)]);
        assert_eq!(
            commands[2],
            Command::Drag { from: Vec2::new(1.0, 2.0), to: Vec2::new(3.5, 4.0), modifier: Modifier::Shift }
        );
        assert_eq!(commands[3], Command::Screenshot("a.png".into(), Some((800, 600))));
        assert_eq!(parse("wait 1\nfly 3\n").unwrap_err().0, 2);
        assert!(parse("resize 0 10").is_err());
        assert!(parse("wait 1 2 3").is_err());
        assert!(parse("drag 1 2 3 4 alt").is_err());
        assert_eq!(parse("key F5").unwrap(), [Command::Key("f5".into())]);
        assert!(parse("key x").is_err());
        assert_eq!(parse("scroll nan").unwrap_err().1, "\"nan\" is not a finite number of lines");
        assert!(parse("drag 1 2 nan nan").unwrap_err().1.contains("is not a finite"));
        assert!(parse("resize 16384 16384").unwrap_err().1.contains("at most 8192x8192"));
    }
}
