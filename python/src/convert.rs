//! Python values into the library's, checked: vectors, matrices, arrays of rows, materials
//! and `[render]` values.

use glam::{Mat4, Vec3};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pbr_gl::scene::{ColorMap, ScalarMap};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};

/// A 3-vector from any sequence of three numbers.
pub fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// A 4x4 matrix from rows (numpy's and OpenCV's order).
pub fn mat4_from_rows(rows: &[Vec<f64>], what: &str) -> PyResult<Mat4> {
    if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
        return Err(PyValueError::new_err(format!(
            "{what}: give a 4x4 matrix (rows of four numbers)"
        )));
    }
    let a: Vec<f32> = (0..4)
        .flat_map(|c| rows.iter().map(move |r| r[c] as f32))
        .collect();
    let m = Mat4::from_cols_slice(&a);
    if !m.is_finite() {
        return Err(PyValueError::new_err(format!(
            "{what}: every entry must be finite"
        )));
    }
    Ok(m)
}

/// A 4x4 matrix as rows.
pub fn rows_of(m: Mat4) -> [[f64; 4]; 4] {
    let r = m.transpose().to_cols_array_2d();
    r.map(|row| row.map(f64::from))
}

/// An (N, k) float32 array from any array-like.
pub fn rows_f32<'py, const K: usize>(a: &Bound<'py, PyAny>, what: &str) -> PyResult<Vec<[f32; K]>> {
    let np = a.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (a, "float32"))?;
    let arr = arr
        .cast::<PyArray2<f32>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: give an (N, {K}) array of numbers")))?;
    if arr.shape()[1] != K {
        return Err(PyValueError::new_err(format!(
            "{what}: shape {:?}, give (N, {K})",
            arr.shape()
        )));
    }
    let ro = arr.readonly();
    let flat = ro.as_slice()?;
    if flat.iter().any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: every value must be finite"
        )));
    }
    Ok(flat
        .chunks_exact(K)
        .map(|c| std::array::from_fn(|i| c[i]))
        .collect())
}

/// Triangle indices from an (M, 3) integer array.
pub fn faces(a: &Bound<'_, PyAny>, vertices: usize) -> PyResult<Vec<u32>> {
    let np = a.py().import("numpy")?;
    let arr = np.call_method1("ascontiguousarray", (a, "int64"))?;
    let arr = arr
        .cast::<PyArray2<i64>>()
        .map_err(|_| PyValueError::new_err("faces: give an (M, 3) array of vertex indices"))?;
    if arr.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "faces: shape {:?}, give (M, 3): three vertex indices a triangle",
            arr.shape()
        )));
    }
    let ro = arr.readonly();
    ro.as_slice()?
        .iter()
        .map(|&i| {
            if i < 0 || i as usize >= vertices {
                Err(PyValueError::new_err(format!(
                    "faces: index {i} is not a vertex (there are {vertices})"
                )))
            } else {
                Ok(i as u32)
            }
        })
        .collect()
}

/// The material of new objects and of `set_material`: each value replaces the map.
pub fn set_material(
    material: &mut pbr_gl::Material,
    albedo: Option<[f64; 3]>,
    metalness: Option<f64>,
    roughness: Option<f64>,
    emissive: Option<[f64; 3]>,
) -> PyResult<()> {
    // Changed on a copy, so that a refused value leaves the material as it was.
    let mut m = material.clone();
    let unit = |v: f64, what: &str| {
        if (0.0..=1.0).contains(&v) {
            Ok(v as f32)
        } else {
            Err(PyValueError::new_err(format!("{what} {v}: give 0 to 1")))
        }
    };
    if let Some(a) = albedo {
        for c in a {
            unit(c, "albedo")?;
        }
        m.albedo = ColorMap::Constant(vec3(a).to_array());
        m.factors.albedo = [1.0; 3];
    }
    if let Some(v) = metalness {
        m.metalness = ScalarMap::Constant(unit(v, "metalness")?);
        m.factors.metalness = 1.0;
    }
    if let Some(v) = roughness {
        m.roughness = ScalarMap::Constant(unit(v, "roughness")?);
        m.factors.roughness = 1.0;
    }
    if let Some(e) = emissive {
        if e.iter().any(|c| !(c.is_finite() && *c >= 0.0)) {
            return Err(PyValueError::new_err(format!(
                "emissive {e:?}: give finite values >= 0 (linear radiance)"
            )));
        }
        m.emissive = ColorMap::Constant(vec3(e).to_array());
        m.factors.emissive = [1.0; 3];
    }
    *material = m;
    Ok(())
}

/// A Python value as a scene-file value (for `set_render`).
pub fn toml_of(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract()?, toml_of(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if let Ok(l) = v.cast::<PyList>() {
        return Ok(toml::Value::Array(
            l.iter().map(|x| toml_of(&x)).collect::<PyResult<_>>()?,
        ));
    }
    if let Ok(t) = v.cast::<pyo3::types::PyTuple>() {
        return Ok(toml::Value::Array(
            t.iter().map(|x| toml_of(&x)).collect::<PyResult<_>>()?,
        ));
    }
    Err(PyTypeError::new_err(format!(
        "{}: give a bool, number, string, list or dict (as the scene file's [render] table would)",
        v.repr()?
    )))
}
