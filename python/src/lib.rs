//! `fiberpencil._fiberpencil`: the library's session, scenes and pictures
//! for the Python package (python/fiberpencil), whose keywords are read as
//! the command line's flags (`fiberpencil::cli::keywords`), so that the
//! same inputs give the same picture; refusals are the command line's
//! sentences worded as the package's keywords (`python_words`). Fibers come
//! as one (M, 3) float32 array with each streamline's offset and length
//! (nibabel's ArraySequence as it is) or as a list of (N, 3) arrays, read
//! in place and copied once, into the renderer's fibers.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, RwLock};

use fiberpencil::cli::keywords;
use fiberpencil::fibers::{Fibers, Points, Scalar};
use fiberpencil::gpu::GpuOptions;
use fiberpencil::slices::Anatomy;
use fiberpencil::volume::{AffineSource, Volume, Voxels};
use glam::{DMat4, DVec4, Vec3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

pyo3::create_exception!(fiberpencil, Error, PyException, "What fiberpencil refused, in one sentence.");

/// The command line's words in the package's: `--kernel` is `kernel=`,
/// `--color` is `colors=`, `--style thesis` is `style='thesis'`, and the
/// help is Python's.
fn python_words(sentence: &str) -> String {
    let renamed = |flag: &str| match flag {
        "color" => "colors".to_string(),
        "disable-level" => "disabled_levels".to_string(),
        "ssao" => "ssao_scope".to_string(),
        "thresholds" => "thresholds".to_string(),
        other => other.replace('-', "_"),
    };
    let sentence = sentence
        .replace(" (see fiberpencil render --help)", " (see help(fiberpencil.Session.render))")
        .replace(" (see fiberpencil bench --help)", " (see help(fiberpencil.bench))")
        .replace("--style thesis", "style='thesis'")
        .replace("--style pencil", "style='pencil'");
    let mut out = String::new();
    let mut rest = sentence.as_str();
    while let Some(at) = rest.find("--") {
        // clap quotes a flag with its value name: '--levels <LEVELS>'.
        let quoted = rest[..at].ends_with('\'');
        out.push_str(&rest[..if quoted { at - 1 } else { at }]);
        let after = &rest[at + 2..];
        let end =
            after.find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-')).unwrap_or(after.len());
        if end == 0 {
            out.push_str(if quoted { "'--" } else { "--" });
            rest = after;
            continue;
        }
        out.push_str(&renamed(&after[..end]));
        out.push('=');
        rest = &after[end..];
        // clap's value name after the flag says nothing more.
        if let Some(tail) = rest.strip_prefix(" <") {
            if let Some(close) = tail.find('>') {
                rest = &tail[close + 1..];
            }
        }
        if quoted {
            rest = rest.strip_prefix('\'').unwrap_or(rest);
        }
    }
    out.push_str(rest);
    out
}

fn error(e: fiberpencil::Error) -> PyErr {
    Error::new_err(python_words(&e.to_string()))
}

fn refuse(sentence: String) -> PyErr {
    Error::new_err(sentence)
}

/// Fibers handed over to load or bench, which take them (once).
#[pyclass]
struct Streamlines(Option<Fibers>);

/// The 4x4 `t` as a matrix.
fn matrix(t: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<DMat4> {
    let t = t.as_array();
    if t.shape() != [4, 4] {
        return Err(refuse(format!("{what} is {:?}, not 4 x 4", t.shape())));
    }
    Ok(DMat4::from_cols_array_2d(&std::array::from_fn(|c| std::array::from_fn(|r| t[[r, c]]))))
}

/// The points of `points[offsets[i]..offsets[i] + lengths[i]]`, or of
/// `pieces`, through `place`; and each streamline's first point.
fn gather(
    points: Option<PyReadonlyArray2<'_, f32>>,
    offsets: Option<PyReadonlyArray1<'_, i64>>,
    lengths: Option<PyReadonlyArray1<'_, i64>>,
    pieces: Option<Vec<PyReadonlyArray2<'_, f32>>>,
    place: impl Fn([f32; 3]) -> Vec3,
) -> PyResult<(Vec<Vec3>, Vec<usize>)> {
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
            let total = lengths.iter().try_fold(0usize, |sum, &l| sum.checked_add(usize::try_from(l).ok()?));
            out.reserve(total.unwrap_or(0).min(all.shape()[0]));
            for (i, (&o, &l)) in offsets.iter().zip(lengths.iter()).enumerate() {
                let end = o.checked_add(l).filter(|&e| o >= 0 && l >= 0 && e as usize <= all.shape()[0]);
                let Some(end) = end else {
                    return Err(refuse(format!(
                        "streamline {i} (offset {o}, length {l}) lies outside the {} points",
                        all.shape()[0]
                    )));
                };
                for k in o as usize..end as usize {
                    out.push(place([all[[k, 0]], all[[k, 1]], all[[k, 2]]]));
                }
                starts.push(out.len());
            }
        }
        (None, None, None, Some(pieces)) => {
            for (i, piece) in pieces.iter().enumerate() {
                if piece.ndim() != 2 || piece.shape()[1] != 3 {
                    return Err(refuse(format!("streamline {i} is an array of shape {:?}, not (N, 3)", piece.shape())));
                }
                out.extend(piece.as_array().rows().into_iter().map(|r| place([r[0], r[1], r[2]])));
                starts.push(out.len());
            }
        }
        _ => return Err(refuse("give the points with their offsets and lengths, or a list of arrays".into())),
    }
    Ok((out, starts))
}

/// The fibers of the points (see `gather`) through `transform` (4x4, to
/// RAS+ millimetres), with their scalars: per streamline and per point,
/// each a name and its values.
#[pyfunction]
#[pyo3(signature = (points=None, offsets=None, lengths=None, pieces=None, transform=None, fiber_scalars=Vec::new(), point_scalars=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn streamlines(
    points: Option<PyReadonlyArray2<'_, f32>>,
    offsets: Option<PyReadonlyArray1<'_, i64>>,
    lengths: Option<PyReadonlyArray1<'_, i64>>,
    pieces: Option<Vec<PyReadonlyArray2<'_, f32>>>,
    transform: Option<PyReadonlyArray2<'_, f64>>,
    fiber_scalars: Vec<(String, PyReadonlyArray1<'_, f32>)>,
    point_scalars: Vec<(String, PyReadonlyArray1<'_, f32>)>,
) -> PyResult<Streamlines> {
    let m = transform.as_ref().map(|t| matrix(t, "affine=")).transpose()?;
    let place = |p: [f32; 3]| match m {
        Some(m) => (m * DVec4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0)).truncate().as_vec3(),
        None => Vec3::from_array(p),
    };
    let (out, starts) = gather(points, offsets, lengths, pieces, place)?;
    let mut fibers = Fibers { points: Points::Owned(out), offsets: starts, ..Default::default() };
    let (n, m) = (fibers.len(), fibers.points.len());
    for (scalars, each, count, into) in [
        (fiber_scalars, "streamline", n, &mut fibers.fiber_scalars),
        (point_scalars, "point", m, &mut fibers.point_scalars),
    ] {
        for (name, values) in scalars {
            let values: Vec<f32> = values.as_array().iter().copied().collect();
            if values.len() != count {
                return Err(refuse(format!("{name} has {} values for {count} {each}s", values.len())));
            }
            into.push(Scalar { name, values });
        }
    }
    fibers.validate(std::path::Path::new("the streamlines")).map_err(error)?;
    Ok(Streamlines(Some(fibers)))
}

/// The handed-over fibers, named.
fn take(given: Option<PyRefMut<'_, Streamlines>>) -> PyResult<Option<(Fibers, String)>> {
    match given {
        None => Ok(None),
        Some(mut s) => match s.0.take() {
            Some(f) => Ok(Some((f, "the streamlines".to_string()))),
            None => Err(refuse("these streamlines were loaded already: make them again".into())),
        },
    }
}

/// A volume of `data` (its voxels, i fastest) of `dims`, placed by `affine`.
fn volume(data: PyReadonlyArray1<'_, f32>, dims: Vec<usize>, affine: PyReadonlyArray2<'_, f64>) -> PyResult<Anatomy> {
    let affine = matrix(&affine, "the volume's affine")?;
    let data: Vec<f32> = data.as_array().iter().copied().collect();
    if dims.iter().product::<usize>() != data.len() {
        return Err(refuse(format!("the volume's {} values do not fill {dims:?}", data.len())));
    }
    let v = Volume {
        version: 1,
        dims,
        affine,
        affine_source: AffineSource::Sform(0),
        datatype: "float32",
        voxels: Voxels::F32(data),
    };
    Anatomy::new(v).map_err(|why| refuse(format!("volume=: {why}")))
}

/// A scene: its fibers, uncertainty, levels and volume, and the flags it
/// was loaded with (each picture of it parses them with its own).
#[pyclass(frozen)]
struct Scene {
    scene: RwLock<fiberpencil::scene::Scene>,
    args: Vec<String>,
}

#[pymethods]
impl Scene {
    /// What it is called: its file, or "the streamlines".
    #[getter]
    fn name(&self) -> String {
        self.read().name.clone()
    }

    /// Streamlines and points.
    #[getter]
    fn counts(&self) -> (usize, usize) {
        let s = self.read();
        (s.fibers.len(), s.fibers.points.len())
    }

    /// Each streamline's uncertainty, as the levels split it.
    #[getter]
    fn uncertainty<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.read().uncertainty)
    }

    /// Where the uncertainty came from.
    #[getter]
    fn uncertainty_source(&self) -> String {
        self.read().source.to_string()
    }

    /// The levels' fiber counts, least uncertain first.
    #[getter]
    fn level_fibers(&self) -> Vec<usize> {
        self.read().levels.iter().map(|l| l.fibers).collect()
    }

    /// The thresholds between the levels.
    #[getter]
    fn thresholds(&self) -> Vec<f32> {
        self.read().thresholds.values.clone()
    }

    /// The file's indices of the streamlines include= and exclude= kept
    /// (None: no selection, all of them).
    #[getter]
    fn kept<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<usize>>> {
        self.read().kept.as_ref().map(|k| PyArray1::from_slice(py, &k.indices))
    }

    /// What the loader worked around, and the levels that hold nothing.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let s = self.read();
        let mut w = s.fibers.warnings.clone();
        w.extend(s.empty_levels().into_iter().map(|i| format!("level {} holds no tube: it is not drawn", i + 1)));
        w
    }
}

impl Scene {
    fn read(&self) -> std::sync::RwLockReadGuard<'_, fiberpencil::scene::Scene> {
        self.scene.read().unwrap_or_else(|e| e.into_inner())
    }
}

/// The scene of `render`'s load flags `args`; `streamlines` stand for
/// FILE, and a volume given as its voxels (`volume_data`, i fastest, of
/// `volume_dims`, placed by `volume_affine`) for --volume.
#[pyfunction]
#[pyo3(signature = (args, streamlines=None, volume_data=None, volume_dims=None, volume_affine=None))]
fn load(
    py: Python<'_>,
    args: Vec<String>,
    streamlines: Option<PyRefMut<'_, Streamlines>>,
    volume_data: Option<PyReadonlyArray1<'_, f32>>,
    volume_dims: Option<Vec<usize>>,
    volume_affine: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Scene> {
    let given = take(streamlines)?;
    let anatomy = match (volume_data, volume_dims, volume_affine) {
        (Some(d), Some(dims), Some(a)) => Some(volume(d, dims, a)?),
        _ => None,
    };
    let scene = py.detach(|| keywords::load(&args, given, anatomy)).map_err(error)?;
    Ok(Scene { scene: RwLock::new(scene), args })
}

/// A device and its pipelines, drawing any number of pictures.
#[pyclass(frozen)]
struct Session(Mutex<Option<fiberpencil::session::Session>>, Mutex<Option<QcPlan>>);

/// The qc plan last made (its flags, its folder and the plan), so that a
/// worker's subjects after its first neither parse the flags again nor
/// load their --volume again.
type QcPlan = (Vec<String>, PathBuf, Arc<fiberpencil::qc::Plan>);

impl Session {
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut fiberpencil::session::Session) -> fiberpencil::Result<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut guard = self.0.lock().unwrap_or_else(|e| e.into_inner());
            match guard.as_mut() {
                Some(session) => f(session).map_err(Some),
                None => Err(None),
            }
        })
        .map_err(|e| match e {
            Some(e) => error(e),
            None => refuse("this session is closed".into()),
        })
    }
}

/// What a picture is, for the package's Picture: (height, width, 4) RGBA8
/// pixels, each timed step's (name, ms), the frame's GPU and wall ms, the
/// triangles drawn, and its stats as JSON when asked.
type Drawn<'py> = (Bound<'py, PyAny>, Vec<(String, f64)>, Option<f64>, f64, usize, Option<String>);

#[pymethods]
impl Session {
    /// A session on the device `device` names a part of (none: the first
    /// GPU, else lavapipe; FIBERPENCIL_DEVICE), with the validation layer
    /// where `validation` (none: FIBERPENCIL_VALIDATION=1).
    #[new]
    #[pyo3(signature = (device=None, validation=None))]
    fn new(py: Python<'_>, device: Option<String>, validation: Option<bool>) -> PyResult<Session> {
        let session = py
            .detach(|| {
                let mut options = GpuOptions::from_env();
                options.device = device.or(options.device);
                options.validation = validation.unwrap_or(options.validation);
                fiberpencil::session::Session::new(&options)
            })
            .map_err(error)?;
        Ok(Session(Mutex::new(Some(session)), Mutex::new(None)))
    }

    /// The device's name.
    #[getter]
    fn device(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |s| Ok(s.device().name.clone()))
    }

    /// Gives the device back; the session draws nothing more.
    fn close(&self, py: Python<'_>) {
        let session = py.detach(|| self.0.lock().unwrap_or_else(|e| e.into_inner()).take());
        py.detach(move || drop(session));
    }

    /// `fiberpencil qc`'s work for one subject: `file`'s sheet, turntable
    /// and figures in `out` (as `qc ARGS --out OUT` makes them), kept where
    /// they are newer than the file; its row as JSON (a failure is its
    /// sentence there, not an exception).
    fn qc_subject(
        &self,
        py: Python<'_>,
        args: Vec<String>,
        file: PathBuf,
        name: String,
        out: PathBuf,
    ) -> PyResult<String> {
        let plan = py.detach(|| {
            let mut last = self.1.lock().unwrap_or_else(|e| e.into_inner());
            match last.as_ref() {
                Some((a, o, plan)) if *a == args && *o == out => Ok(plan.clone()),
                _ => {
                    let plan = Arc::new(keywords::qc_plan(&args, &out)?);
                    *last = Some((args.clone(), out.clone(), plan.clone()));
                    Ok(plan)
                }
            }
        });
        let plan = plan.map_err(error)?;
        std::fs::create_dir_all(&out).map_err(|e| refuse(format!("{}: {e}", out.display())))?;
        let (subject, _) = self.with(py, |session| Ok(fiberpencil::qc::subject(session, &plan, &file, &name, &out)))?;
        Ok(serde_json::to_string(&subject).expect("a subject serialises"))
    }

    /// The picture `render` ARGS gives of `scene` (the scene's load flags
    /// and `args` together); with `stats`, what it achieves too.
    #[pyo3(signature = (scene, args, stats=false))]
    fn render<'py>(&self, py: Python<'py>, scene: &Scene, args: Vec<String>, stats: bool) -> PyResult<Drawn<'py>> {
        let all: Vec<String> = scene.args.iter().cloned().chain(args).collect();
        let (picture, measured) = self.with(py, |session| {
            let request = {
                let s = scene.read();
                keywords::request(&all, &s)?
            };
            set_tubes(scene, &request)?;
            let s = scene.read();
            keywords::refuse_nothing_drawn(&s, &request)?;
            let picture = session.render(&s, &request.view, &request.look)?;
            keywords::refuse_blank(&request, &picture)?;
            let measured = match stats {
                true => Some(session.measure(&s, &request.view, &request.look, &picture)?),
                false => None,
            };
            Ok((picture, measured))
        })?;
        let (w, h) = (picture.width as usize, picture.height as usize);
        let pixels = PyArray1::from_vec(py, picture.rgba).reshape([h, w, 4])?.into_any();
        let passes = picture.report.passes.iter().map(|p| (p.name.clone(), p.ms)).collect();
        let stats = measured.map(|m| serde_json::to_string(&m).expect("stats serialise"));
        Ok((pixels, passes, picture.report.gpu_ms, picture.report.wall_ms, picture.report.triangles, stats))
    }
}

/// Drops the points the request's level of detail asks to and cuts the
/// tubes by its slab and clips (or puts them back without them).
fn set_tubes(scene: &Scene, request: &keywords::Request) -> fiberpencil::Result<()> {
    let mut s = scene.scene.write().unwrap_or_else(|e| e.into_inner());
    let tolerance = match request.lod {
        Some(pixels) => pixels * request.view.camera(&s)?.pixel_mm(request.view.size.0, request.view.size.1),
        None => 0.0,
    };
    s.set_tubes(tolerance, request.cut.clone());
    Ok(())
}

/// `fiberpencil bench ARGS`'s report as JSON; the streamlines, when
/// given, stand for FILE.
#[pyfunction(name = "bench")]
#[pyo3(signature = (args, streamlines=None))]
fn bench_run(py: Python<'_>, args: Vec<String>, streamlines: Option<PyRefMut<'_, Streamlines>>) -> PyResult<String> {
    let given = take(streamlines)?;
    let report = py.detach(|| keywords::bench(&args, given)).map_err(error)?;
    Ok(serde_json::to_string(&report).expect("the report serialises"))
}

/// Checks `qc ARGS --out OUT`'s flags, as each subject would read them.
#[pyfunction]
fn qc_plan(args: Vec<String>, out: PathBuf) -> PyResult<()> {
    keywords::qc_plan(&args, &out).map(drop).map_err(error)
}

/// Each file's label in the cohort: the fewest last components of its
/// path that no other file shares.
#[pyfunction]
fn qc_names(files: Vec<PathBuf>) -> PyResult<Vec<String>> {
    fiberpencil::qc::names(&files).map_err(error)
}

/// Writes the cohort's page `out`/index.html of its subjects' rows (JSON,
/// from `Session.qc_subject`); its path.
#[pyfunction]
fn qc_page(out: PathBuf, subjects: Vec<String>) -> PyResult<PathBuf> {
    let rows = subjects
        .iter()
        .map(|j| {
            serde_json::from_str(j).map_err(|e| refuse(format!("a subject's row is not one qc_subject made: {e}")))
        })
        .collect::<PyResult<Vec<fiberpencil::qc::Subject>>>()?;
    fiberpencil::qc::page::write(&out, &rows).map_err(error)
}

/// The (H, W, 4) uint8 `rgba` as the bytes of a PNG file.
#[pyfunction]
fn png<'py>(py: Python<'py>, rgba: numpy::PyReadonlyArray3<'py, u8>) -> PyResult<Bound<'py, PyBytes>> {
    let (h, w) = (rgba.shape()[0], rgba.shape()[1]);
    if rgba.shape()[2] != 4 {
        return Err(refuse(format!("a picture is (H, W, 4), not {:?}", rgba.shape())));
    }
    let bytes = fiberpencil::image::png_bytes(w as u32, h as u32, rgba.as_slice()?).map_err(error)?;
    Ok(PyBytes::new(py, &bytes))
}

/// Writes the (H, W, 4) uint8 `rgba` as a PNG file at `path` (through a
/// temporary file; an existing one only with `overwrite`).
#[pyfunction]
#[pyo3(signature = (rgba, path, overwrite=false))]
fn save_png(rgba: numpy::PyReadonlyArray3<'_, u8>, path: PathBuf, overwrite: bool) -> PyResult<()> {
    let (h, w) = (rgba.shape()[0], rgba.shape()[1]);
    fiberpencil::image::write_png(&path, overwrite, w as u32, h as u32, rgba.as_slice()?).map_err(error)
}

/// The command line with `argv` (its first the program's name); its exit status.
#[pyfunction]
fn main(py: Python<'_>, argv: Vec<String>) -> i32 {
    py.detach(|| fiberpencil::cli::main_from(argv))
}

#[pymodule]
fn _fiberpencil(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Streamlines>()?;
    m.add_class::<Scene>()?;
    m.add_class::<Session>()?;
    for f in [
        wrap_pyfunction!(streamlines, m)?,
        wrap_pyfunction!(load, m)?,
        wrap_pyfunction!(bench_run, m)?,
        wrap_pyfunction!(png, m)?,
        wrap_pyfunction!(save_png, m)?,
        wrap_pyfunction!(qc_plan, m)?,
        wrap_pyfunction!(qc_names, m)?,
        wrap_pyfunction!(qc_page, m)?,
        wrap_pyfunction!(main, m)?,
    ] {
        m.add_function(f)?;
    }
    Ok(())
}
