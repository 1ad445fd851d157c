//! Output files written atomically: into a temporary file beside the target
//! (`.NAME.tmp-PID`), synced, then renamed over the target. A failed or interrupted write never
//! leaves a truncated file and never clobbers the previous one; the temporary file is removed
//! on failure (when the value is dropped without [`AtomicFile::commit`]) and, through
//! [`crate::interrupt`], when Ctrl-C ends the process.

use crate::interrupt;
use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file being written in place of `target`. Writes fail once Ctrl-C was pressed.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    /// `None` once committed (or after a failed commit).
    file: Option<BufWriter<File>>,
    committed: bool,
}

impl AtomicFile {
    /// Creates the temporary file for `target` in `target`'s folder (which must exist).
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let dir = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = target
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
        let pid = std::process::id();
        for n in 0..100u32 {
            let mut temp_name = OsString::from(".");
            temp_name.push(name);
            temp_name.push(format!(".tmp-{pid}"));
            if n > 0 {
                temp_name.push(format!("-{n}"));
            }
            let temp = dir.join(temp_name);
            let opened = interrupt::with_temps(|temps| {
                if interrupt::interrupted() {
                    return Err(interrupt::error());
                }
                // create_new: never follows a planted symbolic link, never truncates a file.
                let f = OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .open(&temp)?;
                temps.push(temp.clone());
                Ok(f)
            });
            match opened {
                Ok(f) => {
                    return Ok(AtomicFile {
                        target: target.to_path_buf(),
                        temp,
                        file: Some(BufWriter::new(f)),
                        committed: false,
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(io::Error::new(
                        e.kind(),
                        format!("cannot create a temporary file in {}: {e}", dir.display()),
                    ))
                }
            }
        }
        Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!(
                "cannot create a temporary file in {}: all names taken",
                dir.display()
            ),
        ))
    }

    /// The temporary file's path.
    #[cfg(test)]
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    fn file(&mut self) -> io::Result<&mut BufWriter<File>> {
        if interrupt::interrupted() {
            return Err(interrupt::error());
        }
        self.file
            .as_mut()
            .ok_or_else(|| io::Error::other("the file was already committed"))
    }

    /// Flushes and syncs the temporary file, then renames it over the target (unless Ctrl-C
    /// was pressed). On failure the temporary file is removed and the target left as it was.
    pub fn commit(mut self) -> io::Result<()> {
        let file = self
            .file
            .take()
            .ok_or_else(|| io::Error::other("the file was already committed"))?;
        let file = file.into_inner().map_err(io::IntoInnerError::into_error)?;
        file.sync_all()?;
        drop(file);
        let (temp, target) = (&self.temp, &self.target);
        interrupt::with_temps(|temps| {
            if interrupt::interrupted() {
                return Err(interrupt::error());
            }
            std::fs::rename(temp, target)?;
            temps.retain(|p| p != temp);
            Ok(())
        })?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            drop(self.file.take());
            let temp = &self.temp;
            interrupt::with_temps(|temps| {
                let _ = std::fs::remove_file(temp);
                temps.retain(|p| p != temp);
            });
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file()?.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file()?.flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.file()?.seek(pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "sahara-render-atomic-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn commit_replaces_the_target_and_leaves_no_temporary_file() {
        let d = scratch("commit");
        let target = d.join("out.png");
        std::fs::write(&target, b"old").unwrap();
        let mut f = AtomicFile::create(&target).unwrap();
        let temp = f.temp_path().to_path_buf();
        assert_eq!(
            temp.file_name().unwrap().to_string_lossy(),
            format!(".out.png.tmp-{}", std::process::id())
        );
        f.write_all(b"new contents").unwrap();
        // Not visible before the commit.
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        assert!(temp.exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new contents");
        assert_eq!(entries(&d), ["out.png"]);
        assert!(interrupt::with_temps(|t| !t.contains(&temp)));
    }

    #[test]
    fn dropping_without_commit_removes_the_temporary_file_and_keeps_the_target() {
        let d = scratch("drop");
        let target = d.join("stats.json");
        std::fs::write(&target, b"previous").unwrap();
        {
            let mut f = AtomicFile::create(&target).unwrap();
            f.write_all(b"half a fi").unwrap();
            assert_eq!(entries(&d).len(), 2);
        }
        assert_eq!(std::fs::read(&target).unwrap(), b"previous");
        assert_eq!(entries(&d), ["stats.json"]);
    }

    #[test]
    fn a_taken_name_is_skipped_and_a_failed_rename_cleans_up() {
        let d = scratch("taken");
        let target = d.join("x.exr");
        let first = AtomicFile::create(&target).unwrap();
        let second = AtomicFile::create(&target).unwrap();
        assert_ne!(first.temp_path(), second.temp_path());
        drop((first, second));
        assert!(entries(&d).is_empty());
        // A directory in the target's place: the rename fails, nothing is left behind.
        std::fs::create_dir(&target).unwrap();
        let mut f = AtomicFile::create(&target).unwrap();
        f.write_all(b"data").unwrap();
        assert!(f.commit().is_err());
        assert_eq!(entries(&d), ["x.exr"]);
        assert!(target.is_dir());
        // A missing folder is an error that names it.
        let e = AtomicFile::create(&d.join("no/such/out.png")).unwrap_err();
        assert!(e.to_string().contains("no/such"), "{e}");
    }
}
