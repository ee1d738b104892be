//! The slices' unit tests: parsing, sampling, cropping, refusals.

use super::*;
use crate::volume::{AffineSource, Voxels};

fn volume(dims: [usize; 3], affine: DMat4, f: impl Fn(usize, usize, usize) -> f32) -> Volume {
    let mut data = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                data.push(f(i, j, k));
            }
        }
    }
    Volume {
        version: 1,
        dims: dims.to_vec(),
        affine,
        affine_source: AffineSource::Sform(1),
        datatype: "float32",
        voxels: Voxels::F32(data),
    }
}

#[test]
fn slices_are_parsed_with_reasons() {
    let list: SliceList = "axial:10,coronal:-20.5, sagittal : 0".parse().unwrap();
    assert_eq!(list.0[1], SliceAt { axis: Axis::Coronal, mm: -20.5 });
    assert_eq!("axial:1,axial:2".parse::<SliceList>().unwrap_err(), "the axial slice is given twice");
    assert!("oblique:3".parse::<SliceList>().unwrap_err().contains("not a plane"));
    assert!("axial".parse::<SliceList>().unwrap_err().contains("PLANE:MM"));
    assert!("axial:nan".parse::<SliceList>().unwrap_err().contains("not a position"));
    assert_eq!(parse_window("10:20.5"), Ok((10.0, 20.5)));
    assert!(parse_window("20:10").is_err());
}

#[test]
fn a_slice_samples_the_voxels_where_the_affine_puts_them() {
    // 2 mm voxels, origin (-10, 20, 5), values linear in i, j, k, a zero border.
    let affine = DMat4::from_cols(
        DVec4::new(2.0, 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 2.0, 0.0),
        DVec4::new(-10.0, 20.0, 5.0, 1.0),
    );
    let inside = |i: usize, j: usize, k: usize| (1..9).contains(&i) && (1..7).contains(&j) && (1..5).contains(&k);
    let v = volume([10, 8, 6], affine, |i, j, k| {
        if inside(i, j, k) {
            1.0 + i as f32 + 10.0 * j as f32 + 100.0 * k as f32
        } else {
            0.0
        }
    });
    let anatomy = Anatomy::new(v).unwrap();
    assert_eq!(anatomy.bounds, (Vec3::new(-11.0, 19.0, 4.0), Vec3::new(9.0, 35.0, 16.0)));
    // At a voxel centre, the voxel; between two, their mean; outside the data, none.
    assert_eq!(anatomy.sample(DVec3::new(-10.0 + 2.0 * 3.0, 20.0 + 2.0 * 2.0, 5.0 + 2.0 * 1.0)), Some(124.0));
    assert_eq!(anatomy.sample(DVec3::new(-3.0, 24.0, 7.0)), Some(124.5));
    assert_eq!(anatomy.sample(DVec3::new(-10.0, 20.0, 5.0)), None);
    assert_eq!(anatomy.sample(DVec3::new(100.0, 20.0, 5.0)), None);
    // Next to the zero border the zeros do not darken the value.
    assert_eq!(anatomy.sample(DVec3::new(-8.5, 22.0, 7.0)), Some(112.0));
    // An axial slice through k = 2 (z = 9 mm), windowed 100..900 in grey.
    let style = SliceStyle { window: Some((100.0, 900.0)), ..Default::default() };
    let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 9.0 }, &style).unwrap();
    // Cropped to voxels 1..8 x 1..6 plus a transparent texel each side.
    assert_eq!((slice.width, slice.height), (10, 8));
    assert_eq!(slice.origin, Vec3::new(-11.0, 19.0, 9.0));
    for (s, t) in [(1usize, 1usize), (4, 3), (8, 6)] {
        let expected = 1.0 + s as f32 + 10.0 * t as f32 + 200.0;
        let grey = ((expected - 100.0) / 800.0 * 255.0).round() as u8;
        assert_eq!(slice.texels[t * 10 + s], [grey, grey, grey, 255], "texel ({s}, {t})");
    }
    assert_eq!(slice.texels[0], [0; 4]);
    assert!(anatomy
        .slice(SliceAt { axis: Axis::Sagittal, mm: 30.0 }, &style)
        .unwrap_err()
        .contains("misses the volume"));
    assert!(anatomy.slice(SliceAt { axis: Axis::Axial, mm: 4.5 }, &style).unwrap_err().contains("holds no data"));
    // Opacity is the GPU's: the texels keep the colour map's colours.
    let faded = SliceStyle { opacity: 0.5, ..style };
    let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 9.0 }, &faded).unwrap();
    let grey = ((1.0 + 4.0 + 30.0 + 200.0 - 100.0) / 800.0f32 * 255.0).round() as u8;
    assert_eq!((slice.texels[3 * 10 + 4][0], slice.opacity), (grey, 0.5));
}

/// An oblique volume (30 degrees about z, 1.5 mm voxels, shifted) whose
/// values are linear in the voxel indices, which trilinear sampling
/// keeps exactly: every texel of an axial slice holds the value at its
/// centre's voxel coordinates, worked out here by hand.
#[test]
fn an_oblique_volume_is_sliced_where_its_affine_puts_it() {
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let h = 1.5;
    let affine = DMat4::from_cols(
        DVec4::new(h * c, h * s, 0.0, 0.0),
        DVec4::new(-h * s, h * c, 0.0, 0.0),
        DVec4::new(0.0, 0.0, h, 0.0),
        DVec4::new(5.0, -3.0, 2.0, 1.0),
    );
    let f = |i: f64, j: f64, k: f64| 100.0 + 3.0 * i + 5.0 * j + 7.0 * k;
    let v = volume([20, 16, 6], affine, |i, j, k| f(i as f64, j as f64, k as f64) as f32);
    let anatomy = Anatomy::new(v).unwrap();
    let style = SliceStyle { window: Some((0.0, 400.0)), ..Default::default() };
    let z = 2.0 + h * 2.0;
    let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: z as f32 }, &style).unwrap();
    let (mut checked, mut inside) = (0, 0);
    for t in 0..slice.height as usize {
        for s_ in 0..slice.width as usize {
            let texel = slice.texels[t * slice.width as usize + s_];
            let p = slice.origin.as_dvec3()
                + slice.u.as_dvec3() * ((s_ as f64 + 0.5) / slice.width as f64)
                + slice.v.as_dvec3() * ((t as f64 + 0.5) / slice.height as f64);
            // World to voxel by hand: undo the shift, the rotation, the size.
            let (x, y) = (p.x - 5.0, p.y + 3.0);
            let (i, j, k) = ((c * x + s * y) / h, (-s * x + c * y) / h, (p.z - 2.0) / h);
            let held = [i, j, k].iter().zip([20.0, 16.0, 6.0]).all(|(v, n)| v.round() >= 0.0 && v.round() < n);
            if !held {
                assert_eq!(texel[3], 0, "texel ({s_}, {t}) outside the volume holds data");
                continue;
            }
            inside += 1;
            // Clamped at the edges as sampling does; inside, exact.
            if [i, j].iter().zip([19.0, 15.0]).all(|(v, n)| *v >= 0.0 && *v <= n) {
                let grey = (f(i, j, k) / 400.0 * 255.0).round() as i32;
                assert!((texel[0] as i32 - grey).abs() <= 1, "texel ({s_}, {t}): {} for {grey}", texel[0]);
                checked += 1;
            }
        }
    }
    assert!(checked > 250 && inside >= checked, "{checked} of {inside} texels checked");
}

#[test]
fn volumes_that_cannot_be_sliced_say_why() {
    let v = volume([4, 4, 4], DMat4::IDENTITY, |_, _, _| 0.0);
    assert!(Anatomy::new(v.clone()).unwrap_err().contains("every voxel is 0"));
    let short = Volume { dims: vec![4, 4, 2, 3], ..v.clone() };
    assert_eq!(
        Anatomy::new(short).unwrap_err(),
        "its 64 voxels are neither one 3-D volume of [4, 4, 2, 3] nor all of them"
    );
    let flat = Volume { dims: vec![16, 4], ..v };
    assert!(Anatomy::new(flat).unwrap_err().contains("need a 3-D volume"));
}

/// A 4-D (or 5-D) volume shows the 3-D volume its index picks, whether
/// its voxels are every volume's or that volume's alone, and says so; an
/// index past the last is refused.
#[test]
fn a_4d_volume_shows_the_volume_its_index_picks() {
    // 4 x 4 x 2 voxels a volume, 3 volumes: volume v holds v + 1 everywhere.
    let all = volume([4, 4, 6], DMat4::IDENTITY, |_, _, k| (k / 2 + 1) as f32);
    for dims in [vec![4, 4, 2, 3], vec![4, 4, 2, 1, 3]] {
        let series = Volume { dims: dims.clone(), ..all.clone() };
        let shape = if dims.len() == 4 { "4-D, 4x4x2x3" } else { "5-D, 4x4x2x1x3" };
        for index in 0..3 {
            let shown = Anatomy::with_index(series.clone(), index).unwrap();
            assert_eq!((shown.index, shown.volume.voxels.len()), (index, 32));
            assert_eq!(shown.sample(DVec3::new(1.0, 2.0, 1.0)), Some(index as f32 + 1.0));
            let note = format!("the volume holds 3 volumes ({shape}): showing volume {index}");
            assert_eq!(shown.note(), Some(note));
            let alone = Volume { voxels: shown.volume.voxels.clone(), ..series.clone() };
            let alone = Anatomy::with_index(alone, index).unwrap();
            assert_eq!(alone.sample(DVec3::new(3.0, 0.0, 0.0)), Some(index as f32 + 1.0));
        }
        let past = Anatomy::with_index(series, 3).unwrap_err();
        assert_eq!(past, "it holds 3 volumes, 0 to 2, so it has no volume 3");
    }
    assert_eq!(Anatomy::new(volume([4, 4, 4], DMat4::IDENTITY, |_, _, _| 1.0)).unwrap().note(), None);
}

/// A volume turned 45 degrees about z meets the sagittal plane at its
/// bounds' edge along one line only, between the texels' centres; a
/// constant volume of 1e8 is its colour map's middle.
#[test]
fn grazing_slices_and_constant_volumes_say_what_they_are() {
    let (c, s) = (45f64.to_radians().cos(), 45f64.to_radians().sin());
    let turned = DMat4::from_cols(
        DVec4::new(c, s, 0.0, 0.0),
        DVec4::new(-s, c, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 1.0, 0.0),
        DVec4::W,
    );
    let anatomy = Anatomy::new(volume([10, 10, 4], turned, |_, _, _| 5.0)).unwrap();
    let at = SliceAt { axis: Axis::Sagittal, mm: anatomy.bounds.1.x };
    let err = anatomy.slice(at, &SliceStyle::default()).unwrap_err();
    assert!(err.contains("only grazes the volume, which spans x = "), "{err}");
    let anatomy = Anatomy::new(volume([4, 4, 4], DMat4::IDENTITY, |_, _, _| 1e8)).unwrap();
    assert_eq!(colour::level(1e8, anatomy.default_window), 0.5);
    assert_eq!(colour::level(1e8, (1e8, 1e8)), 0.5);
    let slice = anatomy.slice(SliceAt { axis: Axis::Axial, mm: 3.5 }, &SliceStyle::default()).unwrap();
    assert!(slice.texels.iter().all(|t| t[3] == 0 || *t == [128, 128, 128, 255]));
}

#[test]
fn colour_maps_run_from_dark_to_light() {
    for map in [Colormap::Grey, Colormap::Hot, Colormap::Viridis] {
        let luma = |t: f32| {
            let c = map.color(t);
            0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
        };
        for i in 0..16 {
            assert!(luma(i as f32 / 16.0) < luma((i + 1) as f32 / 16.0), "{map:?} at {i}");
        }
    }
    assert_eq!(Colormap::Viridis.color(1.0), colour::VIRIDIS[8]);
}
