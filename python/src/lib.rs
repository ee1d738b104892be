//! `fiberpencil._fiberpencil`: the command line's `render` and `bench`
//! (fiberpencil::cli) for the Python package (python/fiberpencil), which
//! turns its arguments into the same flags, so that the same inputs give
//! the same picture and the same sentences. Fibers come as one (M, 3)
//! float32 array with each streamline's offset and length (nibabel's
//! ArraySequence as it is) or as a list of (N, 3) arrays, read in place
//! and copied once, into the renderer's fibers.

use fiberpencil::fibers::{Fibers, Points, Scalar};
use glam::{DMat4, DVec4, Vec3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

pyo3::create_exception!(_fiberpencil, Error, PyException, "What fiberpencil refused, in the command line's words.");

fn error(e: fiberpencil::Error) -> PyErr {
    Error::new_err(e.to_string())
}

fn refuse(sentence: String) -> PyErr {
    Error::new_err(sentence)
}

/// Fibers handed over to render or bench, which take them (once).
#[pyclass]
struct Streamlines(Option<Fibers>);

/// The fibers of `points[offsets[i]..offsets[i] + lengths[i]]`, or of
/// `pieces`, through `transform` (4x4, to RAS+ millimetres), with
/// `uncertainty` per streamline.
#[pyfunction]
#[pyo3(signature = (points=None, offsets=None, lengths=None, pieces=None, uncertainty=None, transform=None))]
fn streamlines(
    points: Option<PyReadonlyArray2<'_, f32>>,
    offsets: Option<PyReadonlyArray1<'_, i64>>,
    lengths: Option<PyReadonlyArray1<'_, i64>>,
    pieces: Option<Vec<PyReadonlyArray2<'_, f32>>>,
    uncertainty: Option<PyReadonlyArray1<'_, f32>>,
    transform: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Streamlines> {
    let matrix = match &transform {
        Some(t) => {
            let t = t.as_array();
            if t.shape() != [4, 4] {
                return Err(refuse(format!("the transform is {:?}, not 4 x 4", t.shape())));
            }
            Some(DMat4::from_cols_array_2d(&std::array::from_fn(|c| std::array::from_fn(|r| t[[r, c]]))))
        }
        None => None,
    };
    let place = |p: [f32; 3]| match matrix {
        Some(m) => (m * DVec4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0)).truncate().as_vec3(),
        None => Vec3::from_array(p),
    };
    let mut out: Vec<Vec3> = Vec::new();
    let mut starts = vec![0usize];
    match (points, offsets, lengths, pieces) {
        (Some(points), Some(offsets), Some(lengths), None) => {
            let all = points.as_array();
            if all.shape()[1] != 3 {
                return Err(refuse(format!("the points are an array of shape {:?}, not (N, 3)", all.shape())));
            }
            let (offsets, lengths) = (offsets.as_array(), lengths.as_array());
            if offsets.len() != lengths.len() {
                return Err(refuse(format!("{} offsets for {} lengths", offsets.len(), lengths.len())));
            }
            out.reserve(lengths.iter().map(|&l| l.max(0) as usize).sum());
            for (i, (&o, &l)) in offsets.iter().zip(lengths.iter()).enumerate() {
                if o < 0 || l < 0 || (o + l) as usize > all.shape()[0] {
                    return Err(refuse(format!(
                        "streamline {i} (offset {o}, length {l}) lies outside the {} points",
                        all.shape()[0]
                    )));
                }
                for k in o as usize..(o + l) as usize {
                    out.push(place([all[[k, 0]], all[[k, 1]], all[[k, 2]]]));
                }
                starts.push(out.len());
            }
        }
        (None, None, None, Some(pieces)) => {
            for (i, piece) in pieces.iter().enumerate() {
                if piece.shape()[1] != 3 {
                    return Err(refuse(format!("streamline {i} is an array of shape {:?}, not (N, 3)", piece.shape())));
                }
                out.extend(piece.as_array().rows().into_iter().map(|r| place([r[0], r[1], r[2]])));
                starts.push(out.len());
            }
        }
        _ => return Err(refuse("give the points with their offsets and lengths, or a list of arrays".into())),
    }
    let mut fibers = Fibers { points: Points::Owned(out), offsets: starts, ..Default::default() };
    if let Some(u) = uncertainty {
        let values: Vec<f32> = u.as_array().iter().copied().collect();
        if values.len() != fibers.len() {
            return Err(refuse(format!(
                "the uncertainty has {} values for {} streamlines",
                values.len(),
                fibers.len()
            )));
        }
        fibers.fiber_scalars.push(Scalar { name: "uncertainty".into(), values });
    }
    fibers.validate(std::path::Path::new("the streamlines")).map_err(error)?;
    Ok(Streamlines(Some(fibers)))
}

/// The handed-over fibers, named, for the command line's FILE.
fn take(given: Option<PyRefMut<'_, Streamlines>>) -> PyResult<Option<(Fibers, String)>> {
    match given {
        None => Ok(None),
        Some(mut s) => match s.0.take() {
            Some(f) => Ok(Some((f, "streamlines".to_string()))),
            None => Err(refuse("these streamlines were drawn already: make them again".into())),
        },
    }
}

/// `fiberpencil render ARGS` as an (H, W, 4) uint8 array; the
/// streamlines, when given, stand for FILE.
#[pyfunction(name = "render")]
#[pyo3(signature = (args, streamlines=None))]
fn render_run<'py>(
    py: Python<'py>,
    args: Vec<String>,
    streamlines: Option<PyRefMut<'py, Streamlines>>,
) -> PyResult<Bound<'py, PyAny>> {
    let given = take(streamlines)?;
    let (w, h, pixels) = py.detach(|| fiberpencil::cli::render_image(&args, given)).map_err(error)?;
    let image = PyArray1::from_vec(py, pixels).reshape([h as usize, w as usize, 4])?;
    Ok(image.into_any())
}

/// `fiberpencil bench ARGS` (with --json FILE); the streamlines, when
/// given, stand for FILE.
#[pyfunction(name = "bench")]
#[pyo3(signature = (args, streamlines=None))]
fn bench_run(py: Python<'_>, args: Vec<String>, streamlines: Option<PyRefMut<'_, Streamlines>>) -> PyResult<()> {
    let given = take(streamlines)?;
    py.detach(|| fiberpencil::cli::bench(&args, given)).map_err(error)
}

#[pymodule]
fn _fiberpencil(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<Streamlines>()?;
    m.add_function(wrap_pyfunction!(streamlines, m)?)?;
    m.add_function(wrap_pyfunction!(render_run, m)?)?;
    m.add_function(wrap_pyfunction!(bench_run, m)?)?;
    Ok(())
}
