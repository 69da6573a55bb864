//! `granlat.Trajectory`: strobed displacements of an n x n lattice, its arrays numpy
//! views of the library's own buffers (no copy).

use crate::convert::{json, value_error};
use granlat::lattice::Boundary;
use granlat::trajectory;
use numpy::ndarray::{ArrayView2, ArrayView3};
use numpy::{
    PyArray, PyArray2, PyArray3, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyFileExistsError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// Strobed displacements of every site of an n x n lattice (units of the lattice
/// constant a, time in s), whatever made them: ``simulate``, ``track``, the DEM, a
/// trajectory folder, or your own arrays.
///
/// ``Trajectory(displacements, sample_hz=..., boundary="periodic", sites=None,
/// spacing=1.0, velocities=None)``: displacements (T, N, 2) with N = n², site index
/// ``ix * n + iy`` at ``(ix a, iy a)`` unless ``sites`` (N, 2) says otherwise; checked
/// as a trajectory folder is (finite, within range, sites a apart) and copied once.
/// ``displacements``, ``sites`` and ``velocities`` are read-only numpy views of the
/// trajectory's own memory: no copy is made when you read them or pass the trajectory
/// to ``fit``.
#[pyclass(frozen, module = "granlat")]
pub struct Trajectory {
    pub inner: Arc<trajectory::Trajectory>,
}

/// "periodic", "fixed" or "free" as a boundary, else the message naming the argument.
pub fn boundary(name: &str) -> PyResult<Boundary> {
    name.parse()
        .map_err(|why| value_error(format!("boundary = {name:?}: {why}")))
}

impl Trajectory {
    pub fn wrap(t: trajectory::Trajectory) -> Trajectory {
        Trajectory { inner: Arc::new(t) }
    }

    /// A read-only view of `data` (owned by `owner`) with `shape`.
    fn view<'py>(
        owner: &Bound<'py, Trajectory>,
        data: &[f64],
        shape: &[usize],
    ) -> PyResult<Bound<'py, PyAny>> {
        let array = if let [t, n, two] = *shape {
            let v = ArrayView3::from_shape((t, n, two), data).map_err(value_error)?;
            // SAFETY: the data belong to the frozen Trajectory `owner` (behind an Arc
            // that is never mutated), which the array keeps alive as its base.
            unsafe { PyArray3::borrow_from_array(&v, owner.clone().into_any()) }.into_any()
        } else {
            let v = ArrayView2::from_shape((shape[0], shape[1]), data).map_err(value_error)?;
            // SAFETY: as above.
            unsafe { PyArray2::borrow_from_array(&v, owner.clone().into_any()) }.into_any()
        };
        array.call_method1("setflags", (false,))?;
        Ok(array)
    }
}

#[pymethods]
impl Trajectory {
    #[new]
    #[pyo3(signature = (displacements, *, sample_hz, boundary = "periodic", sites = None, spacing = 1.0, velocities = None, source = "python"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        displacements: PyReadonlyArray3<'_, f64>,
        sample_hz: f64,
        boundary: &str,
        sites: Option<PyReadonlyArray2<'_, f64>>,
        spacing: f64,
        velocities: Option<PyReadonlyArray3<'_, f64>>,
        source: &str,
    ) -> PyResult<Trajectory> {
        let b = self::boundary(boundary)?;
        let shape = displacements.shape().to_vec();
        let n = shape[1];
        let size = (n as f64).sqrt().round() as usize;
        if shape[2] != 2 || size * size != n || n == 0 {
            return Err(value_error(format!(
                "displacements of shape {shape:?}: give (T, N, 2) with N = n² sites of an n x n lattice"
            )));
        }
        let flat =
            |a: &PyReadonlyArray3<'_, f64>| a.as_array().iter().copied().collect::<Vec<f64>>();
        let d = flat(&displacements);
        let v = velocities.as_ref().map(flat);
        let s = match &sites {
            Some(s) if s.shape() != [n, 2] => {
                return Err(value_error(format!(
                    "sites of shape {:?}: give ({n}, 2), one (x, y) per site",
                    s.shape()
                )))
            }
            Some(s) => Some(s.as_array().iter().copied().collect()),
            None => None,
        };
        let t = py
            .detach(|| {
                trajectory::Trajectory::from_arrays(size, spacing, b, sample_hz, source, s, d, v)
            })
            .map_err(value_error)?;
        Ok(Trajectory::wrap(t))
    }

    /// Read a trajectory folder (meta.json, sites.npy, displacements.npy[, velocities.npy]).
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Trajectory> {
        crate::convert::existing(&path)?;
        let t = py
            .detach(|| trajectory::Trajectory::read(&path))
            .map_err(value_error)?;
        Ok(Trajectory::wrap(t))
    }

    /// Write the trajectory folder `path` (the CLI's format, every file atomically). A
    /// folder that exists is replaced only with ``overwrite=True``.
    #[pyo3(signature = (path, *, overwrite = false))]
    fn write(&self, py: Python<'_>, path: PathBuf, overwrite: bool) -> PyResult<()> {
        if path.exists() && !overwrite {
            return Err(PyFileExistsError::new_err(format!(
                "{}: exists; give overwrite=True to replace it, or a new folder",
                path.display()
            )));
        }
        let t = self.inner.clone();
        py.detach(|| t.write(&path)).map_err(value_error)
    }

    /// u(t_k): (T, N, 2) in units of a, a read-only view (no copy).
    #[getter]
    fn displacements<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let t = slf.get().inner.clone();
        Trajectory::view(slf, &t.displacements, &[t.samples(), t.sites_count(), 2])
    }

    /// u̇(t_k): (T, N, 2) in a/s when the source knows them, else None (a view).
    #[getter]
    fn velocities<'py>(slf: &Bound<'py, Self>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let t = slf.get().inner.clone();
        match &t.velocities {
            Some(v) => Ok(Some(Trajectory::view(
                slf,
                v,
                &[t.samples(), t.sites_count(), 2],
            )?)),
            None => Ok(None),
        }
    }

    /// Equilibrium sites: (N, 2) in units of a, index ``ix * n + iy`` (a view).
    #[getter]
    fn sites<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let t = slf.get().inner.clone();
        let flat = t.sites.as_flattened();
        Trajectory::view(slf, flat, &[t.sites_count(), 2])
    }

    /// Sample times t_k = k / sample_hz (s).
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray<f64, numpy::Ix1>> {
        let t = &self.inner;
        PyArray::from_iter(py, (0..t.samples()).map(|k| t.time(k)))
    }

    /// Sample rate (Hz).
    #[getter]
    fn sample_hz(&self) -> f64 {
        self.inner.sample_hz
    }

    /// n of the n x n lattice.
    #[getter]
    fn size(&self) -> usize {
        self.inner.size
    }

    /// The lattice constant a (the unit of lengths).
    #[getter]
    fn spacing(&self) -> f64 {
        self.inner.spacing
    }

    /// "periodic", "fixed" or "free".
    #[getter]
    fn boundary(&self) -> String {
        self.inner.boundary.to_string()
    }

    /// What made it ("lattice:dop853_nystrom", "camera", "dem", "python", ...).
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// Further meta.json keys (the model's parameters, the scene's name, ...).
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &serde_json::Value::Object(self.inner.extra.clone()))
    }

    /// The number of samples T.
    fn __len__(&self) -> usize {
        self.inner.samples()
    }

    fn __repr__(&self) -> String {
        let t = &self.inner;
        format!(
            "Trajectory({n} x {n} {}, {} samples at {} Hz, source {:?})",
            t.boundary,
            t.samples(),
            t.sample_hz,
            t.source,
            n = t.size
        )
    }
}
