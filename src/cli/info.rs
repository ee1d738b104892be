//! `fiberpencil info`: what a fiber file or a NIfTI volume holds.

use std::path::Path;

use crate::fibers::{synthetic, uncertainty};
use crate::Result;

/// What `info` says of a NIfTI volume: its whole shape, and the values
/// of its first 3-D volume (only that one is held, so that a 4-D series
/// costs one volume of memory).
fn volume_info(path: &Path) -> Result<()> {
    let v = crate::volume::load_index(path, 0)?;
    say!("{}", path.display());
    say!("  NIfTI-{} volume, {}", v.version, v.datatype);
    let dims: Vec<String> = v.dims.iter().map(|d| d.to_string()).collect();
    say!("  voxels: {}", dims.join(" x "));
    let count = v.volume_count();
    if count > 1 {
        say!("  holds {} (render's --volume-index N picks one)", crate::volume::volumes(count));
    }
    let m = v.affine;
    let size = [m.x_axis, m.y_axis, m.z_axis].map(|c| c.truncate().length());
    say!("  voxel size: {:.4} x {:.4} x {:.4} mm", size[0], size[1], size[2]);
    say!("  voxel to world (RAS+ mm), from the {:?}:", v.affine_source);
    for r in 0..3 {
        let row = m.row(r);
        say!("    {:>10.4} {:>10.4} {:>10.4} {:>10.4}", row.x, row.y, row.z, row.w);
    }
    let p = v.percentiles(&[0.0, 1.0, 0.02, 0.98]);
    let of = if count > 1 { " of volume 0" } else { "" };
    say!("  values{of}: {} to {}; 2nd and 98th percentiles {} and {}", p[0], p[1], p[2], p[3]);
    Ok(())
}

pub fn run(
    file: Option<&Path>,
    scalar: Option<&str>,
    tsf: Option<&Path>,
    model: Option<(synthetic::Model, u64)>,
) -> Result<()> {
    if let Some(path) = file.filter(|p| crate::volume::sniff(p)) {
        return volume_info(path);
    }
    let step = crate::progress::Step::start(
        &format!("loading {}", file.map_or("the fibers".into(), |p| p.display().to_string())),
        None,
    );
    let (fibers, name) = crate::fibers::load_named(file, tsf, model)?;
    step.finish();
    for w in &fibers.warnings {
        eprintln!("fiberpencil: warning: {w}");
    }
    let (lo, hi) = fibers.bounds();
    say!("{name}");
    say!("  fibers: {}", fibers.len());
    say!("  points: {}", fibers.points.len());
    say!("  bounding box: ({:.1}, {:.1}, {:.1}) to ({:.1}, {:.1}, {:.1}) mm", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    let range = |v: &[f32]| {
        let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        format!("{lo} to {hi}")
    };
    if fibers.fiber_scalars.is_empty() && fibers.point_scalars.is_empty() {
        say!("  scalars: none");
    }
    for s in &fibers.fiber_scalars {
        say!("  per-fiber scalar {:?}: {}", s.name, range(&s.values));
    }
    for s in &fibers.point_scalars {
        say!("  per-point scalar {:?}: {}", s.name, range(&s.values));
    }
    for (name, members) in &fibers.groups {
        say!("  group {name:?}: {} fibers", members.len());
    }
    for note in &fibers.notes {
        say!("  {note}");
    }
    let (values, source) = uncertainty::uncertainty(&fibers, scalar)?;
    say!("  uncertainty: {source}");
    say!("{}", uncertainty::histogram(&values, 12));
    Ok(())
}
