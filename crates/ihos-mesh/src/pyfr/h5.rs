//! The few HDF5 shapes PyFR writes, read through `hdf5-reader` (pure Rust, no libhdf5):
//! fixed-length strings, float arrays (single or double precision), integer arrays, the
//! compound records of `/nodes` and `/eles/<type>`, and float attributes. Every error is one
//! line naming the file and the dataset.

use hdf5_reader::{Datatype, Hdf5File, OpenOptions};

use crate::ReadError;

/// The most bytes one read may decode, as a multiple of the file's size (plus 1 MiB): PyFR
/// writes uncompressed datasets, so a dataset that declares more than its file holds is
/// refused before anything is allocated for it.
pub const READ_LIMIT_PER_FILE_BYTE: usize = 16;

/// An open HDF5 file and its name for messages.
pub struct H5 {
    /// The file's name, as messages give it.
    pub name: String,
    file: Hdf5File,
}

/// Reads limited to [`READ_LIMIT_PER_FILE_BYTE`] times a file of `len` bytes.
fn options(len: usize) -> OpenOptions {
    let limit = len
        .saturating_mul(READ_LIMIT_PER_FILE_BYTE)
        .saturating_add(1 << 20);
    OpenOptions::default()
        .with_chunk_cache_bytes(0)
        .with_max_read_bytes(limit)
        .with_max_chunk_bytes(limit)
}

impl H5 {
    /// Opens `bytes` (the whole file) as HDF5.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self, ReadError> {
        let file = Hdf5File::from_bytes_with_options(bytes, options(bytes.len()))
            .map_err(|e| ReadError::new(name, None, format!("not a readable HDF5 file ({e})")))?;
        Ok(Self {
            name: name.to_owned(),
            file,
        })
    }

    /// Opens the file `path`, reading only what is asked of it (a series' times, a mesh's
    /// `mesh-uuid`).
    pub fn open(path: &std::path::Path) -> Result<Self, ReadError> {
        let name = path.display().to_string();
        let len = std::fs::metadata(path)
            .map_err(|e| ReadError::io(&name, &e))?
            .len();
        let file = Hdf5File::open_with_options(path, options(len as usize))
            .map_err(|e| ReadError::new(&name, None, format!("not a readable HDF5 file ({e})")))?;
        Ok(Self { name, file })
    }

    fn err(&self, what: &str, e: impl std::fmt::Display) -> ReadError {
        ReadError::new(&self.name, None, format!("{what}: {e}"))
    }

    /// `e` on dataset `path`, without the reader's own repetition of the dataset's name.
    fn h5_err(&self, path: &str, e: hdf5_reader::error::Error) -> ReadError {
        match e {
            hdf5_reader::error::Error::Context { source, .. } => self.h5_err(path, *source),
            e => self.err(path, e),
        }
    }

    /// The names of the groups and datasets in group `path` (`""` for the root).
    pub fn members(&self, path: &str) -> Result<(Vec<String>, Vec<String>), ReadError> {
        let group = if path.is_empty() {
            self.file.root_group()
        } else {
            self.file.group(path)
        };
        let (mut groups, mut datasets) = group
            .and_then(|g| g.member_names())
            .map_err(|e| self.err(if path.is_empty() { "/" } else { path }, e))?;
        groups.sort();
        datasets.sort();
        Ok((groups, datasets))
    }

    /// Whether dataset `path` exists (its group listed, the name among its datasets).
    pub fn has_dataset(&self, path: &str) -> bool {
        let (group, name) = path.rsplit_once('/').unwrap_or(("", path));
        self.members(group)
            .is_ok_and(|(_, datasets)| datasets.iter().any(|d| d == name))
    }

    fn dataset(&self, path: &str) -> Result<hdf5_reader::Dataset, ReadError> {
        self.file
            .dataset(path)
            .map_err(|_| self.err(path, "missing (not a PyFR file, or not one ihos reads)"))
    }

    /// The fixed-length string dataset `path` (PyFR's `mesh-uuid`, `config`, `stats`).
    pub fn string(&self, path: &str) -> Result<String, ReadError> {
        let d = self.dataset(path)?;
        d.read_string()
            .map(|s| s.trim_end_matches('\0').to_owned())
            .map_err(|e| self.h5_err(path, e))
    }

    /// Float dataset `path` as f64 (from single or double precision) and its shape.
    pub fn floats(&self, path: &str) -> Result<(Vec<f64>, Vec<usize>), ReadError> {
        let d = self.dataset(path)?;
        let shape = d.shape().iter().map(|&n| n as usize).collect();
        let size = match d.dtype() {
            Datatype::FloatingPoint { size, .. } if matches!(size, 4 | 8) => *size as usize,
            t => return Err(self.err(path, format!("expected 32- or 64-bit floats, found {t:?}"))),
        };
        let bytes = d.read_native_bytes().map_err(|e| self.h5_err(path, e))?;
        Ok((decode_floats(&bytes, size), shape))
    }

    /// Integer dataset `path` (any width, signed or not) as non-negative indices.
    pub fn indices(&self, path: &str) -> Result<Vec<usize>, ReadError> {
        let d = self.dataset(path)?;
        let (size, signed) = match d.dtype() {
            Datatype::FixedPoint { size, signed, .. } => (*size as usize, *signed),
            t => return Err(self.err(path, format!("expected integers, found {t:?}"))),
        };
        let bytes = d.read_native_bytes().map_err(|e| self.h5_err(path, e))?;
        bytes
            .chunks_exact(size)
            .map(|b| index(b, signed).ok_or_else(|| self.err(path, "a negative index")))
            .collect()
    }

    /// The float attribute `attr` of dataset `path`, flattened, as f64.
    pub fn float_attribute(&self, path: &str, attr: &str) -> Result<Vec<f64>, ReadError> {
        let d = self.dataset(path)?;
        let a = d
            .attribute(attr)
            .map_err(|_| self.err(path, format!("attribute \"{attr}\" missing")))?;
        let size = match &a.datatype {
            Datatype::FloatingPoint { size, .. } if matches!(size, 4 | 8) => *size as usize,
            t => {
                return Err(self.err(
                    path,
                    format!("attribute \"{attr}\": expected floats, found {t:?}"),
                ));
            }
        };
        match size {
            8 => a.read_1d::<f64>(),
            _ => a
                .read_1d::<f32>()
                .map(|v| v.into_iter().map(f64::from).collect()),
        }
        .map_err(|e| self.err(path, format!("attribute \"{attr}\": {e}")))
    }

    /// The records of compound dataset `path`: its row count and, per requested field, the
    /// field's byte offset and type, with the rows' native-endian bytes.
    pub fn records(&self, path: &str, fields: &[&str]) -> Result<Records, ReadError> {
        let d = self.dataset(path)?;
        let Datatype::Compound { size, fields: all } = d.dtype() else {
            return Err(self.err(
                path,
                format!("expected compound records, found {:?}", d.dtype()),
            ));
        };
        let row = *size as usize;
        let mut found = Vec::with_capacity(fields.len());
        for name in fields {
            let f = all
                .iter()
                .find(|f| f.name == *name)
                .ok_or_else(|| self.err(path, format!("no field \"{name}\"")))?;
            found.push((f.byte_offset as usize, f.datatype.clone()));
        }
        let bytes = d.read_native_bytes().map_err(|e| self.h5_err(path, e))?;
        if row == 0 || bytes.len() % row != 0 {
            return Err(self.err(path, "records of no size"));
        }
        Ok(Records {
            rows: bytes.len() / row,
            row,
            fields: found,
            bytes,
        })
    }
}

/// Compound records read by [`H5::records`].
pub struct Records {
    /// How many.
    pub rows: usize,
    row: usize,
    fields: Vec<(usize, Datatype)>,
    bytes: Vec<u8>,
}

impl Records {
    /// Field `f` (its index in the request) of every row as a fixed-length array of floats
    /// (`location`), or `None` when it is no such array.
    pub fn float_arrays(&self, f: usize) -> Option<(usize, Vec<f64>)> {
        let (offset, Datatype::Array { base, dims }) = &self.fields[f] else {
            return None;
        };
        let (Datatype::FloatingPoint { size, .. }, [n]) = (base.as_ref(), dims.as_slice()) else {
            return None;
        };
        let (size, n) = (*size as usize, *n as usize);
        if !matches!(size, 4 | 8) || offset + size * n > self.row {
            return None;
        }
        let mut out = Vec::with_capacity(self.rows * n);
        for r in self.bytes.chunks_exact(self.row) {
            out.extend(decode_floats(&r[*offset..offset + size * n], size));
        }
        Some((n, out))
    }

    /// Field `f` of every row as a fixed-length array of non-negative integers (`nodes`), or
    /// `None` when it is no such array or holds a negative value.
    pub fn index_arrays(&self, f: usize) -> Option<(usize, Vec<usize>)> {
        let (offset, Datatype::Array { base, dims }) = &self.fields[f] else {
            return None;
        };
        let (Datatype::FixedPoint { size, signed, .. }, [n]) = (base.as_ref(), dims.as_slice())
        else {
            return None;
        };
        let (size, n) = (*size as usize, *n as usize);
        if !matches!(size, 1 | 2 | 4 | 8) || offset + size * n > self.row {
            return None;
        }
        let mut out = Vec::with_capacity(self.rows * n);
        for r in self.bytes.chunks_exact(self.row) {
            for b in r[*offset..offset + size * n].chunks_exact(size) {
                out.push(index(b, *signed)?);
            }
        }
        Some((n, out))
    }
}

fn decode_floats(bytes: &[u8], size: usize) -> Vec<f64> {
    if size == 8 {
        bytes
            .chunks_exact(8)
            .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")))
            .collect()
    } else {
        bytes
            .chunks_exact(4)
            .map(|b| f64::from(f32::from_ne_bytes(b.try_into().expect("4 bytes"))))
            .collect()
    }
}

/// A native-endian integer of 1, 2, 4 or 8 bytes as an index; `None` when negative.
fn index(b: &[u8], signed: bool) -> Option<usize> {
    let mut buf = [0u8; 8];
    let n = b.len();
    let negative = signed
        && b[if cfg!(target_endian = "little") {
            n - 1
        } else {
            0
        }] & 0x80
            != 0;
    if negative {
        return None;
    }
    if cfg!(target_endian = "little") {
        buf[..n].copy_from_slice(b);
    } else {
        buf[8 - n..].copy_from_slice(b);
    }
    usize::try_from(u64::from_ne_bytes(buf)).ok()
}
