//! Opening an FMU: a `.fmu` zip archive is extracted to a fresh temporary directory that is
//! removed again when the [`Unpacked`] is dropped; a directory is taken as already extracted.

use crate::error::{io_at, Error, Result};
use std::fs::File;
use std::path::{Path, PathBuf};
use tempfile::TempDir;

/// The extracted contents of an FMU.
#[derive(Debug)]
pub struct Unpacked {
    dir: PathBuf,
    /// The scratch folder an archive was extracted to, removed on drop (none for a folder).
    _scratch: Option<TempDir>,
}

impl Unpacked {
    /// The root folder, holding `modelDescription.xml`, `binaries/`, `resources/`.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of a file inside the FMU.
    pub fn path(&self, relative: &str) -> PathBuf {
        self.dir.join(relative)
    }
}

/// Open the FMU at `path`: extract a `.fmu` archive, or use a directory as it is.
pub fn open(path: &Path) -> Result<Unpacked> {
    let meta = std::fs::metadata(path).map_err(io_at(path))?;
    let unpacked = if meta.is_dir() {
        Unpacked { dir: path.to_path_buf(), _scratch: None }
    } else {
        let file = File::open(path).map_err(io_at(path))?;
        let bad = |m: String| Error::Archive { path: path.to_path_buf(), message: m };
        let mut zip =
            zip::ZipArchive::new(file).map_err(|e| bad(format!("not a readable FMU archive: {e}")))?;
        let scratch =
            tempfile::Builder::new().prefix("gpsins-hil-").tempdir().map_err(io_at(&std::env::temp_dir()))?;
        let unpacked = Unpacked { dir: scratch.path().to_path_buf(), _scratch: Some(scratch) };
        zip.extract(&unpacked.dir).map_err(|e| bad(format!("cannot extract: {e}")))?;
        unpacked
    };
    if !unpacked.path("modelDescription.xml").is_file() {
        return Err(Error::Archive {
            path: path.to_path_buf(),
            message: "no modelDescription.xml at the top level: not an FMU".into(),
        });
    }
    Ok(unpacked)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write_zip(path: &Path, files: &[(&str, &[u8])]) {
        let mut w = zip::ZipWriter::new(File::create(path).unwrap());
        let opts =
            zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        for (name, data) in files {
            w.start_file(*name, opts).unwrap();
            w.write_all(data).unwrap();
        }
        w.finish().unwrap();
    }

    #[test]
    fn extracts_and_cleans_up() {
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        let fmu = dir.join("m.fmu");
        write_zip(&fmu, &[("modelDescription.xml", b"<x/>"), ("binaries/linux64/m.so", b"elf")]);
        let u = open(&fmu).unwrap();
        assert_eq!(std::fs::read(u.path("binaries/linux64/m.so")).unwrap(), b"elf");
        let extracted = u.dir().to_path_buf();
        drop(u);
        assert!(!extracted.exists());
        // A directory is used in place and left alone.
        let u = open(&extracted.parent().unwrap().join(dir.file_name().unwrap()));
        assert!(u.unwrap_err().to_string().contains("no modelDescription.xml"));
    }

    #[test]
    fn clear_errors_for_missing_and_broken_archives() {
        let e = open(Path::new("/nonexistent/x.fmu")).unwrap_err().to_string();
        assert!(e.starts_with("/nonexistent/x.fmu: "), "{e}");
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        let junk = dir.join("junk.fmu");
        std::fs::write(&junk, b"this is not a zip archive").unwrap();
        let e = open(&junk).unwrap_err().to_string();
        assert!(e.contains("not a readable FMU archive"), "{e}");
        let empty = dir.join("empty.fmu");
        write_zip(&empty, &[("readme.txt", b"hi")]);
        assert!(open(&empty).unwrap_err().to_string().contains("no modelDescription.xml"));
    }
}
