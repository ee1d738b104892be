//! The benchmark's cost model: what each full-screen or compute pass reads
//! per pixel, as its shader's loops fetch, beside its measured time.

use crate::passes::PassId;
use crate::settings::Settings;
use crate::shaders::interface::rule;

/// What a full-screen or compute pass reads per pixel it shades fully, as
/// its shader's loops fetch: (texture fetches, bytes), for G-buffers of
/// `gbuffer_bytes` a texel, with `settings` as the view's
/// (`Settings::for_view`). Pass 3 returns after 2 fetches on background;
/// pass 2 as compute loads its 16x16 tile with a 3-pixel apron once.
pub fn reads_per_pixel(pass: PassId, settings: &Settings, gbuffer_bytes: usize) -> Option<(f64, f64)> {
    let taps = (2 * settings.kernel_size + 1) as f64;
    let steps = settings.sweep_size.unwrap_or(settings.kernel_size);
    // The sweep's reads: a pixel a step, or with crossed pixels those its
    // line crosses within its reach either way, 4 / pi of a pixel per pixel
    // of length on average over directions.
    let sweep = if settings.rules.has(rule::CROSSED_PIXELS) {
        1.0 + 2.0 * (steps as f64 * settings.sweep_pixels as f64) * 4.0 / std::f64::consts::PI
    } else {
        (2 * steps + 1) as f64
    };
    let g = gbuffer_bytes as f64;
    // Pass 2's output, RGBA32F; the fiber runs pass's, RG32F.
    let (output, runs) = (16.0, 8.0);
    // The pencil style's checks of pass 3: lone pixels read pass 2's output
    // at the centre, G-buffer 0 (and in fused mode G-buffer 1) at the
    // centre and its 8 neighbours.
    let lone = settings.rules.any(rule::LONE_PIXELS | rule::LONE_OUTLINES);
    let (mut checks, mut checks_fused) = if lone { (1.0 + 9.0, 1.0 + 18.0) } else { (0.0, 0.0) };
    let (mut checks_bytes, mut checks_fused_bytes) =
        if lone { (output + 9.0 * g, output + 18.0 * g) } else { (0.0, 0.0) };
    // The fiber runs pass: G-buffer 0 and pass 2's output (and in fused
    // mode G-buffer 1) at the centre and at 4 pixels along the fiber.
    let (run, run_fused) = (5.0 * 2.0, 5.0 * 3.0);
    let (run_bytes, run_fused_bytes) = (5.0 * (g + output), 5.0 * (2.0 * g + output));
    // Pass 3 with fiber runs: the centre's run, and the 8 neighbours' pass
    // 2 output, G-buffer 0 (and 1) and run, for the SSAO factors they are
    // drawn with.
    if settings.rules.read_runs() {
        (checks, checks_fused) = (checks + 1.0 + 8.0 * 3.0, checks_fused + 1.0 + 8.0 * 4.0);
        checks_bytes += runs + 8.0 * (output + g + runs);
        checks_fused_bytes += runs + 8.0 * (output + 2.0 * g + runs);
    }
    // With crossed pixels too: the run and the depth of the pixel the dot
    // dragged lies on, and the 8 neighbours' pass 2 output, G-buffer 0
    // (and 1) and run, whose lines may cross that pixel. Left out, as fewer
    // pixels take it: the walk again where that pixel has no run or its
    // dot is drawn on this pixel alone.
    if settings.rules.has(rule::SHARED_DOTS | rule::CROSSED_PIXELS) {
        (checks, checks_fused) = (checks + 2.0 + 8.0 * 3.0, checks_fused + 2.0 + 8.0 * 4.0);
        checks_bytes += runs + g + 8.0 * (output + g + runs);
        checks_fused_bytes += runs + g + 8.0 * (output + 2.0 * g + runs);
    }
    // The G-buffers a tap of pass 2 reads: depth and direction, and the occluders with --ssao global.
    let per_tap = 2.0 + settings.global_occluders() as u8 as f64;
    let tile = ((16 + 2 * 3) * (16 + 2 * 3)) as f64 / 256.0;
    let (fetches, bytes) = match pass {
        PassId::Geometry | PassId::GeometryRound | PassId::Slices | PassId::SliceLayer | PassId::Floor => return None,
        // The slice layer, the fibers' depth, and the final colour read and written.
        PassId::SlicesOver => (3.0, 16.0 + 4.0 + 8.0),
        PassId::Neighbourhood => (2.0 + taps * taps * per_tap, (2.0 + taps * taps * per_tap) * g),
        PassId::NeighbourhoodFused => (2.0 + taps * taps * 2.0, (2.0 + taps * taps * 2.0) * g),
        PassId::NeighbourhoodCompute => (tile * per_tap, tile * per_tap * g),
        PassId::NeighbourhoodFusedCompute => (tile * 2.0, tile * 2.0 * g),
        PassId::Runs => (run, run_bytes),
        PassId::RunsFused => (run_fused, run_fused_bytes),
        // Centre: G-buffer 0 and pass 2's output; each step: G-buffer 0.
        PassId::Sweep => (checks + 2.0 + sweep, checks_bytes + (1.0 + sweep) * g + output),
        // Centre: also G-buffer 1's level; each step: G-buffer 0 and 1.
        PassId::SweepFused => (checks_fused + 3.0 + 2.0 * sweep, checks_fused_bytes + (2.0 + 2.0 * sweep) * g + output),
        // As the fragment passes, and the pass's own depth (4 bytes).
        PassId::SweepCompute => (checks + 3.0 + sweep, checks_bytes + (1.0 + sweep) * g + output + 4.0),
        PassId::SweepFusedCompute => {
            (checks_fused + 4.0 + 2.0 * sweep, checks_fused_bytes + (2.0 + 2.0 * sweep) * g + output + 4.0)
        }
    };
    Some((fetches, bytes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::Rules;

    #[test]
    fn pass_3_reads_its_sweep_and_the_pencil_checks() {
        // The thesis: the centre, pass 2's output and 2k + 1 = 7 taps of G-buffer 0.
        assert_eq!(reads_per_pixel(PassId::Sweep, &Settings::default(), 16), Some((9.0, 144.0)));
        // The pencil style's pixels crossed by 6.5 px of line either way (on
        // average 16.55 besides the centre) of G-buffers 0 and 1, its 3x3 check
        // (1 + 2 x 9 fetches), its run and its 8 neighbours' (pass 2's output,
        // G-buffers 0 and 1 and run each), the dot's pixel's run and depth,
        // and the 8 neighbours' again.
        let pencil = Settings { sweep_size: Some(13), sweep_pixels: 0.5, ..Settings::pencil() };
        let (fetches, bytes) = reads_per_pixel(PassId::SweepFused, &pencil, 16).unwrap();
        let crossed = 1.0 + 13.0 * 4.0 / std::f64::consts::PI;
        assert!((fetches - (19.0 + 33.0 + 34.0 + 3.0 + 2.0 * crossed)).abs() < 1e-9, "{fetches}");
        let checks = (16.0 + 18.0 * 16.0) + (8.0 + 8.0 * 56.0) + (24.0 + 8.0 * 56.0);
        assert!((bytes - (checks + (2.0 + 2.0 * crossed) * 16.0 + 16.0)).abs() < 1e-9, "{bytes}");
        // The fiber runs pass: G-buffers 0 and 1 and pass 2's output at the
        // centre and 4 pixels along the fiber.
        assert_eq!(reads_per_pixel(PassId::RunsFused, &pencil, 16), Some((15.0, 5.0 * 48.0)));
        // Without the checks, as the thesis's pass 3 with its sweep's length.
        let plain = Settings { rules: Rules::NONE, ..pencil };
        assert_eq!(
            reads_per_pixel(PassId::SweepFused, &plain, 16),
            Some((3.0 + 2.0 * 27.0, (2.0 + 2.0 * 27.0) * 16.0 + 16.0))
        );
    }
}
