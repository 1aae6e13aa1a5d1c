//! NPY arrays (numpy's `.npy` format), written atomically and read back.

use std::path::Path;

use npyz::WriterBuilder;

use super::{atomic, OutputError};

/// Writes a C-ordered `f64` array of the given shape.
pub fn write(path: &Path, shape: &[u64], data: &[f64]) -> Result<(), OutputError> {
    debug_assert_eq!(shape.iter().product::<u64>() as usize, data.len());
    atomic::write(path, |w| {
        let mut writer = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(shape)
            .writer(w)
            .begin_nd()?;
        writer.extend(data.iter().copied())?;
        writer.finish()
    })
}

/// Reads an `f64` array: its shape and C-ordered data.
pub fn read(path: &Path) -> Result<(Vec<u64>, Vec<f64>), OutputError> {
    let bad = |message: String| OutputError::BadArray {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let file =
        npyz::NpyFile::new(&bytes[..]).map_err(|e| bad(format!("not a valid .npy file: {e}")))?;
    let shape = file.shape().to_vec();
    if file.order() == npyz::Order::Fortran && shape.len() > 1 {
        return Err(bad(
            "Fortran-ordered arrays are not supported; save with numpy's default C order".into(),
        ));
    }
    let data: Vec<f64> = file
        .into_vec()
        .map_err(|e| bad(format!("expected an array of float64: {e}")))?;
    Ok((shape, data))
}
