//! Slabs and clip planes (`--slab`, `--clip`): only the parts of the
//! fibers inside the box they leave are drawn. Every plane is one of the
//! slices' (constant x, y or z in world RAS+ millimetres), so what is kept
//! is an axis-aligned box, unbounded where no plane bounds it. A fiber is
//! cut where it leaves the box, at the exact crossing; each part inside is
//! a tube of its own, with a cap at each end, the cut ends included.

use std::fmt;

use glam::Vec3;

use crate::slices::Axis;

/// The side of a plane a clip keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Coordinates above the plane's (`+`: right, anterior, superior).
    Above,
    /// Below it (`-`).
    Below,
}

/// `--clip PLANE:MM:+|-`: one side of a plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clip {
    pub axis: Axis,
    pub mm: f32,
    pub keep: Side,
}

/// `--slab PLANE:MM:THICKNESS`: the part within half the thickness of a
/// plane, on either side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slab {
    pub axis: Axis,
    pub mm: f32,
    pub thickness: f32,
}

/// The most clip planes a cut takes (`--clip`, up to one a plane's side).
pub const MOST_CLIPS: usize = 3;

/// What is kept of the fibers: a slab, clip planes, both or neither.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cut {
    pub slab: Option<Slab>,
    pub clips: Vec<Clip>,
}

fn axis(name: &str) -> Result<Axis, String> {
    match name.trim() {
        "axial" => Ok(Axis::Axial),
        "coronal" => Ok(Axis::Coronal),
        "sagittal" => Ok(Axis::Sagittal),
        other => Err(format!("'{other}' is not a plane: axial, coronal or sagittal")),
    }
}

fn mm(text: &str, what: &str) -> Result<f32, String> {
    text.trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("'{}' is not {what} in millimetres", text.trim()))
}

/// `PLANE:MM:THICKNESS`, e.g. `axial:-30:6`.
pub fn parse_slab(s: &str) -> Result<Slab, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [plane, at, thickness] = parts[..] else {
        return Err(format!("'{s}' is not PLANE:MM:THICKNESS (for example axial:-30:6)"));
    };
    let thickness = mm(thickness, "a thickness")?;
    if thickness <= 0.0 {
        return Err(format!("the slab's thickness is {thickness} mm: it must be above 0"));
    }
    Ok(Slab { axis: axis(plane)?, mm: mm(at, "a position")?, thickness })
}

/// `PLANE:MM:+` or `PLANE:MM:-`, e.g. `sagittal:0:-` (the left hemisphere).
pub fn parse_clip(s: &str) -> Result<Clip, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let [plane, at, side] = parts[..] else {
        return Err(format!("'{s}' is not PLANE:MM:+ or PLANE:MM:- (for example sagittal:0:-, the left side)"));
    };
    let keep = match side.trim() {
        "+" => Side::Above,
        "-" => Side::Below,
        other => return Err(format!("'{other}' is not a side: + keeps above the plane, - below")),
    };
    Ok(Clip { axis: axis(plane)?, mm: mm(at, "a position")?, keep })
}

impl fmt::Display for Slab {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.axis.name(), self.mm, self.thickness)
    }
}

impl fmt::Display for Clip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let side = if self.keep == Side::Above { '+' } else { '-' };
        write!(f, "{}:{}:{side}", self.axis.name(), self.mm)
    }
}

impl fmt::Display for Cut {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts: Vec<String> = self.slab.iter().map(|s| format!("slab {s}")).collect();
        parts.extend(self.clips.iter().map(|c| format!("clip {c}")));
        match parts.is_empty() {
            true => write!(f, "none"),
            false => write!(f, "{}", parts.join(", ")),
        }
    }
}

impl Cut {
    /// A cut of `slab` and `clips`; more than `MOST_CLIPS` clips, or
    /// planes that keep nothing between them, are refused.
    pub fn new(slab: Option<Slab>, clips: Vec<Clip>) -> Result<Cut, String> {
        if clips.len() > MOST_CLIPS {
            return Err(format!("{} --clip given: at most {MOST_CLIPS}", clips.len()));
        }
        let cut = Cut { slab, clips };
        let (lo, hi) = cut.bounds();
        if let Some(k) = (0..3).find(|&k| lo[k] > hi[k]) {
            let name = ["x", "y", "z"][k];
            return Err(format!(
                "the slab and clips keep nothing: {name} would be at least {} and at most {}",
                lo[k], hi[k]
            ));
        }
        Ok(cut)
    }

    /// Whether it keeps everything.
    pub fn is_empty(&self) -> bool {
        self.slab.is_none() && self.clips.is_empty()
    }

    /// The box kept: its least and greatest corner (infinite where no
    /// plane bounds it).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let (mut lo, mut hi) = (Vec3::NEG_INFINITY, Vec3::INFINITY);
        if let Some(s) = self.slab {
            let k = s.axis.index();
            lo[k] = lo[k].max(s.mm - s.thickness / 2.0);
            hi[k] = hi[k].min(s.mm + s.thickness / 2.0);
        }
        for c in &self.clips {
            let k = c.axis.index();
            match c.keep {
                Side::Above => lo[k] = lo[k].max(c.mm),
                Side::Below => hi[k] = hi[k].min(c.mm),
            }
        }
        (lo, hi)
    }

    /// Appends the parts of `line` inside the box to `out`, one after the
    /// other, and each part's number of points to `lengths`; a part ends
    /// where the line leaves the box, on its face. Parts of a single
    /// point (the line touching the box) are left out.
    pub fn pieces(&self, line: &[Vec3], out: &mut Vec<Vec3>, lengths: &mut Vec<u32>) {
        let (lo, hi) = self.bounds();
        let mut open = 0u32;
        for s in line.windows(2) {
            let Some((enter, leave)) = segment(s[0], s[1], lo, hi) else {
                close(&mut open, out, lengths);
                continue;
            };
            if enter.is_some() || open == 0 {
                close(&mut open, out, lengths);
                out.push(enter.map_or(s[0], |c| c.point(s[0], s[1])));
                open = 1;
            }
            out.push(leave.map_or(s[1], |c| c.point(s[0], s[1])));
            open += 1;
            if leave.is_some() {
                close(&mut open, out, lengths);
            }
        }
        close(&mut open, out, lengths);
    }
}

/// Ends the part of `open` points at the end of `out`.
fn close(open: &mut u32, out: &mut Vec<Vec3>, lengths: &mut Vec<u32>) {
    match *open {
        0 => {}
        1 => {
            out.pop();
        }
        n => lengths.push(n),
    }
    *open = 0;
}

/// Where a segment crosses a face: at `t`, onto coordinate `axis` = `at`.
#[derive(Clone, Copy)]
struct Crossing {
    t: f32,
    axis: usize,
    at: f32,
}

impl Crossing {
    /// The point on the face, exactly.
    fn point(self, a: Vec3, b: Vec3) -> Vec3 {
        let mut p = a.lerp(b, self.t);
        p[self.axis] = self.at;
        p
    }
}

/// The part of segment a-b inside the box lo-hi: where it enters (None:
/// at a) and leaves (None: at b), or None where it is empty or a single
/// point.
fn segment(a: Vec3, b: Vec3, lo: Vec3, hi: Vec3) -> Option<(Option<Crossing>, Option<Crossing>)> {
    let (mut enter, mut leave): (Option<Crossing>, Option<Crossing>) = (None, None);
    let d = b - a;
    for k in 0..3 {
        if d[k] == 0.0 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return None;
            }
            continue;
        }
        let (near, far) = if d[k] > 0.0 { (lo[k], hi[k]) } else { (hi[k], lo[k]) };
        let (tn, tf) = ((near - a[k]) / d[k], (far - a[k]) / d[k]);
        if tn > enter.map_or(0.0, |c| c.t) {
            enter = Some(Crossing { t: tn, axis: k, at: near });
        }
        if tf < leave.map_or(1.0, |c| c.t) {
            leave = Some(Crossing { t: tf, axis: k, at: far });
        }
    }
    let (t0, t1) = (enter.map_or(0.0, |c| c.t), leave.map_or(1.0, |c| c.t));
    (t0 < t1).then_some((enter, leave))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cut(slab: &str, clips: &[&str]) -> Cut {
        let slab = (!slab.is_empty()).then(|| parse_slab(slab).unwrap());
        Cut::new(slab, clips.iter().map(|c| parse_clip(c).unwrap()).collect()).unwrap()
    }

    fn pieces(cut: &Cut, line: &[Vec3]) -> Vec<Vec<Vec3>> {
        let (mut out, mut lengths) = (Vec::new(), Vec::new());
        cut.pieces(line, &mut out, &mut lengths);
        let mut at = 0;
        lengths
            .iter()
            .map(|&n| {
                at += n as usize;
                out[at - n as usize..at].to_vec()
            })
            .collect()
    }

    #[test]
    fn flags_parse_and_refuse_in_one_sentence() {
        assert_eq!(parse_slab("axial:-30:6"), Ok(Slab { axis: Axis::Axial, mm: -30.0, thickness: 6.0 }));
        assert_eq!(parse_clip("sagittal:0:-"), Ok(Clip { axis: Axis::Sagittal, mm: 0.0, keep: Side::Below }));
        assert_eq!(parse_slab("axial:-30:6").unwrap().to_string(), "axial:-30:6");
        assert_eq!(parse_clip("coronal:2.5:+").unwrap().to_string(), "coronal:2.5:+");
        for (bad, says) in [
            ("axial:-30", "is not PLANE:MM:THICKNESS"),
            ("axial:-30:0", "must be above 0"),
            ("oblique:1:2", "is not a plane"),
            ("axial:x:2", "is not a position"),
            ("axial:1:inf", "is not a thickness"),
        ] {
            let e = parse_slab(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
        for (bad, says) in
            [("axial:0", "is not PLANE:MM:+"), ("axial:0:up", "is not a side"), ("axial:nan:+", "position")]
        {
            let e = parse_clip(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
        let four = vec![parse_clip("axial:0:+").unwrap(); 4];
        assert!(Cut::new(None, four).unwrap_err().contains("at most 3"));
        let apart = [parse_clip("axial:10:+").unwrap(), parse_clip("axial:-10:-").unwrap()];
        assert!(Cut::new(None, apart.to_vec()).unwrap_err().contains("keep nothing: z would be at least 10"));
    }

    #[test]
    fn slabs_and_clips_make_one_box() {
        let c = cut("axial:-30:6", &["sagittal:0:-", "axial:-28:-"]);
        let (lo, hi) = c.bounds();
        assert_eq!((lo.z, hi.z), (-33.0, -28.0));
        assert_eq!((lo.x, hi.x), (f32::NEG_INFINITY, 0.0));
        assert_eq!((lo.y, hi.y), (f32::NEG_INFINITY, f32::INFINITY));
        assert!(Cut::default().is_empty() && !c.is_empty());
    }

    /// A zigzag through a slab is cut where it crosses the faces: each
    /// part starts and ends on a face (or at the line's end inside), holds
    /// the line's points inside in order, and nothing of it lies outside.
    #[test]
    fn a_line_is_cut_on_the_faces() {
        let c = cut("axial:0:4", &[]);
        let line: Vec<Vec3> = (0..40).map(|i| Vec3::new(i as f32, 0.0, (i as f32 * 0.7).sin() * 5.0)).collect();
        let parts = pieces(&c, &line);
        assert!(parts.len() > 3, "{} parts", parts.len());
        let inside: Vec<Vec3> = line.iter().copied().filter(|p| p.z.abs() <= 2.0).collect();
        let kept: Vec<Vec3> = parts.iter().flatten().copied().filter(|p| line.contains(p)).collect();
        assert_eq!(kept, inside, "every point inside is kept, in order, once");
        for part in &parts {
            assert!(part.len() >= 2);
            assert!(part.iter().all(|p| p.z.abs() <= 2.0 + 1e-5), "{part:?}");
            for end in [part[0], *part.last().unwrap()] {
                assert!(
                    line.contains(&end) || (end.z.abs() - 2.0).abs() < 1e-5,
                    "{end} is neither a point nor on a face"
                );
            }
        }
        // A part's ends off the line's points lie on its segments: the cut adds no new direction.
        for part in &parts {
            let first = part[0];
            let i = line.iter().position(|p| p.x > first.x).unwrap();
            let (a, b) = (line[i - 1], line[i]);
            assert!((first - a).cross(b - a).length() < 1e-3, "{first} is on segment {a}-{b}");
        }
    }

    #[test]
    fn lines_outside_touching_or_along_a_face() {
        let c = cut("", &["axial:0:+"]);
        let below = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, -2.0)];
        assert!(pieces(&c, &below).is_empty());
        let touching = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, -1.0)];
        assert!(pieces(&c, &touching).is_empty(), "a single point on the face is no part");
        let along = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 3.0)];
        assert_eq!(pieces(&c, &along), vec![along.to_vec()]);
        let crossing = [Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0)];
        assert_eq!(pieces(&c, &crossing), vec![vec![Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)]]);
        let through = [Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 3.0)];
        let slab = cut("axial:0:2", &[]);
        assert_eq!(pieces(&slab, &through), vec![vec![Vec3::new(0.0, 0.0, -1.0), Vec3::new(0.0, 0.0, 1.0)]]);
    }
}
