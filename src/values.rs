//! Values of flags and keywords from text: each parser gives the value or
//! the sentence saying what it must be.

use crate::fibers::levels::MAX_LEVELS;

/// A number of GiB, as bytes.
pub fn parse_gib(s: &str) -> std::result::Result<u64, String> {
    match s.parse::<f64>() {
        Ok(g) if g.is_finite() && g > 0.0 && g <= 1e6 => Ok((g * (1u64 << 30) as f64) as u64),
        _ => Err("a memory budget is a number of GiB above 0".into()),
    }
}

/// A finite number.
pub fn finite(s: &str) -> std::result::Result<f32, String> {
    s.parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| "not a finite number".into())
}

/// A finite number of 0 or more.
pub fn non_negative(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if v >= 0.0 { Ok(v) } else { Err("must be 0 or more".into()) })
}

/// A finite number from 0 to 1.
pub fn unit(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if (0.0..=1.0).contains(&v) { Ok(v) } else { Err("must be 0 to 1".into()) })
}

/// A finite number above 0.
pub fn positive(s: &str) -> std::result::Result<f32, String> {
    finite(s).and_then(|v| if v > 0.0 { Ok(v) } else { Err("must be above 0".into()) })
}

/// A zoom: above 0, at most 10,000.
pub fn zoom(s: &str) -> std::result::Result<f32, String> {
    positive(s).and_then(|v| if v <= 1e4 { Ok(v) } else { Err("the zoom is at most 10000".into()) })
}

/// A level count, 1 to `MAX_LEVELS`.
pub fn parse_levels(s: &str) -> std::result::Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=MAX_LEVELS).contains(&n) => Ok(n),
        _ => Err(format!("the number of levels must be 1 to {MAX_LEVELS}")),
    }
}

pub fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("{s:?} is not a size like 1380x900");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h) = (w.parse::<u32>().map_err(|_| bad())?, h.parse::<u32>().map_err(|_| bad())?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("{s:?}: width and height must be 1 to 16384"));
    }
    Ok((w, h))
}

/// A colour of display values in 0..1.
#[derive(Clone, Copy, Debug)]
pub struct Rgb(pub [f32; 3]);

pub fn parse_rgb(s: &str) -> std::result::Result<Rgb, String> {
    let values: Vec<f32> = s.split(',').map(|v| v.trim().parse().unwrap_or(f32::NAN)).collect();
    match values[..] {
        [r, g, b] if values.iter().all(|v| (0.0..=1.0).contains(v)) => Ok(Rgb([r, g, b])),
        _ => Err("a colour is three numbers in 0..1 like 1,0.5,0".into()),
    }
}
