//! NPZ files (numpy's `savez` format): a zip archive of `.npy` arrays, entries stored
//! uncompressed as `numpy.savez` writes them. Arrays are little-endian `float64` (`<f8`) in C
//! order, or unicode strings (`<U`); `numpy.load(path)` reads them.

use std::io::{Cursor, Write};
use std::path::Path;

use npyz::WriterBuilder;

use crate::error::InteropError;

/// An NPZ archive being assembled in memory.
#[derive(Clone, Debug, Default)]
pub struct NpzWriter {
    entries: Vec<(String, Vec<u8>)>,
}

fn io_bad(name: &str, e: std::io::Error) -> InteropError {
    InteropError::bad(
        format!("npz array `{name}`"),
        "",
        format!("could not be encoded: {e}"),
    )
}

impl NpzWriter {
    /// An empty archive.
    pub fn new() -> Self {
        Self::default()
    }

    fn check_name(&self, name: &str) -> Result<(), InteropError> {
        let ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
        if !ok {
            return Err(InteropError::bad(
                "npz array name",
                name,
                "must be non-empty ASCII letters, digits, `_` or `.`",
            ));
        }
        if self.entries.iter().any(|(n, _)| n == name) {
            return Err(InteropError::bad("npz array name", name, "is used twice"));
        }
        Ok(())
    }

    /// Add a `float64` array `name` of `shape` (C order; `data.len()` must be the product).
    pub fn add_f64(
        &mut self,
        name: &str,
        shape: &[usize],
        data: &[f64],
    ) -> Result<(), InteropError> {
        self.check_name(name)?;
        let n: usize = shape.iter().product();
        if n != data.len() {
            return Err(InteropError::bad(
                format!("npz array `{name}`"),
                format!("{} values", data.len()),
                format!("shape {shape:?} needs {n}"),
            ));
        }
        let shape: Vec<u64> = shape.iter().map(|&s| s as u64).collect();
        let mut buf = Vec::new();
        {
            let mut w = npyz::WriteOptions::<f64>::new()
                .default_dtype()
                .shape(&shape)
                .writer(&mut buf)
                .begin_nd()
                .map_err(|e| io_bad(name, e))?;
            w.extend(data.iter().copied())
                .map_err(|e| io_bad(name, e))?;
            w.finish().map_err(|e| io_bad(name, e))?;
        }
        self.entries.push((name.to_string(), buf));
        Ok(())
    }

    /// Add a 1-d unicode string array `name` (dtype `<U{longest}`).
    pub fn add_strings(&mut self, name: &str, items: &[String]) -> Result<(), InteropError> {
        self.check_name(name)?;
        let width = items
            .iter()
            .map(|s| s.chars().count())
            .max()
            .unwrap_or(0)
            .max(1);
        let dtype =
            npyz::DType::Plain(format!("<U{width}").parse::<npyz::TypeStr>().map_err(|e| {
                InteropError::bad(format!("npz array `{name}`"), width, e.to_string())
            })?);
        let mut buf = Vec::new();
        {
            let mut w = npyz::WriteOptions::<str>::new()
                .dtype(dtype)
                .shape(&[items.len() as u64])
                .writer(&mut buf)
                .begin_nd()
                .map_err(|e| io_bad(name, e))?;
            for s in items {
                w.push(s.as_str()).map_err(|e| io_bad(name, e))?;
            }
            w.finish().map_err(|e| io_bad(name, e))?;
        }
        self.entries.push((name.to_string(), buf));
        Ok(())
    }

    /// The archive's bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, InteropError> {
        let zip_err = |e: zip::result::ZipError| {
            InteropError::bad("npz archive", "", format!("could not be written: {e}"))
        };
        let mut zw = zip::ZipWriter::new(Cursor::new(Vec::new()));
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            .large_file(false);
        for (name, data) in &self.entries {
            zw.start_file(format!("{name}.npy"), opts)
                .map_err(zip_err)?;
            zw.write_all(data)
                .map_err(|e| InteropError::bad("npz archive", name, e.to_string()))?;
        }
        Ok(zw.finish().map_err(zip_err)?.into_inner())
    }

    /// Write the archive to `path` atomically ([`softplan_files::write_atomic`]), creating its
    /// directory when missing.
    pub fn write(&self, path: &Path) -> Result<(), InteropError> {
        let bytes = self.to_bytes()?;
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(dir).map_err(|e| InteropError::io("creating", dir, e))?;
        Ok(softplan_files::write_atomic(path, &bytes)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_read_back_with_npyz() {
        let mut w = NpzWriter::new();
        w.add_f64("q_rad", &[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, -6.5])
            .unwrap();
        w.add_strings("names", &["a".into(), "joint0.u".into()])
            .unwrap();
        assert!(w.add_f64("q_rad", &[1], &[1.0]).is_err());
        assert!(w.add_f64("bad/name", &[1], &[1.0]).is_err());
        assert!(w.add_f64("short", &[2, 2], &[1.0]).is_err());
        let bytes = w.to_bytes().unwrap();
        let mut z = zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
        let mut names: Vec<String> = (0..z.len())
            .map(|i| z.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        names.sort();
        assert_eq!(names, vec!["names.npy", "q_rad.npy"]);
        let mut f = z.by_name("q_rad.npy").unwrap();
        let mut raw = Vec::new();
        std::io::Read::read_to_end(&mut f, &mut raw).unwrap();
        let npy = npyz::NpyFile::new(&raw[..]).unwrap();
        assert_eq!(npy.shape(), &[2, 3]);
        let v: Vec<f64> = npy.into_vec().unwrap();
        assert_eq!(v, vec![1.0, 2.0, 3.0, 4.0, 5.0, -6.5]);
    }
}
