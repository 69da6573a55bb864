//! `granlat.Scene`: a lattice scene from keyword arguments, a dict, TOML text or a file,
//! validated by the library with the command line's one-line messages.

use crate::convert::{to_json, value_error};
use granlat::scene;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// A lattice scene: the tables of a scene file (`granlat template` lists every key,
/// unit and range), validated as the command line validates a file.
///
/// ``Scene({"lattice": {"size": 34}, ...})``, ``Scene(lattice={"size": 34}, ...)`` (the
/// keyword arguments are the top-level tables and keys, e.g. ``name="demo"``),
/// ``Scene.from_toml(text)`` or ``Scene.read(path)``. A scene that does not validate
/// raises ``ValueError`` with the message the CLI prints (naming the key and the fix).
#[pyclass(frozen, module = "granlat")]
pub struct Scene {
    pub inner: scene::Scene,
    /// The scene as TOML text (what `granlat` would read).
    toml: String,
}

impl Scene {
    fn parse(text: String, file: &str) -> PyResult<Scene> {
        let inner = scene::Scene::from_toml_str(&text, file).map_err(value_error)?;
        Ok(Scene { inner, toml: text })
    }
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (tables = None, /, **kwargs))]
    fn new(
        tables: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let mut all = serde_json::Map::new();
        for d in [tables, kwargs].into_iter().flatten() {
            if let serde_json::Value::Object(m) = to_json(d.as_any(), "")? {
                all.extend(m);
            }
        }
        all.entry("name").or_insert_with(|| "python".into());
        let value = serde_json::Value::Object(all);
        let text = toml::to_string(&value).map_err(|e| value_error(format!("scene: {e}")))?;
        Scene::parse(text, granlat::schema::GENERATED)
    }

    /// A scene from TOML text (a scene file's contents).
    #[staticmethod]
    fn from_toml(text: String) -> PyResult<Scene> {
        Scene::parse(text, "<toml>")
    }

    /// A scene from a TOML file (e.g. ``models/tongues_fd32.toml``); a file that is not
    /// there raises ``FileNotFoundError``, one that cannot be read ``PermissionError`` or
    /// ``OSError`` (Python's own classes, with the path).
    #[staticmethod]
    fn read(path: PathBuf) -> PyResult<Scene> {
        let text =
            std::fs::read_to_string(&path).map_err(|e| crate::convert::os_error(&path, e))?;
        Scene::parse(text, &path.display().to_string())
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The scene as TOML text: `granlat` reads the same scene from it.
    #[getter]
    fn toml(&self) -> &str {
        &self.toml
    }

    /// n of the n x n lattice.
    #[getter]
    fn size(&self) -> usize {
        self.inner.lattice.size
    }

    /// "periodic", "fixed" or "free".
    #[getter]
    fn boundary(&self) -> String {
        granlat::lattice::Lattice::from_scene(&self.inner)
            .boundary
            .to_string()
    }

    /// The labels of its sweep's variants (empty without a `[sweep]`).
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.inner
            .variants
            .iter()
            .map(|v| v.label.clone())
            .collect()
    }

    fn __repr__(&self) -> String {
        let l = granlat::lattice::Lattice::from_scene(&self.inner);
        format!(
            "Scene(name={:?}, {n} x {n} {}, f_BZ = {} Hz)",
            self.inner.name,
            l.boundary,
            l.f_bz_hz(),
            n = l.size
        )
    }
}
