//! Files a model references (glTF buffers, OBJ material libraries): where they may be, and
//! reading them without trusting sizes written in the model.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// A referenced file resolves outside the model's folder and the options do not allow that.
#[derive(Debug)]
pub(crate) struct Outside;

/// The folder of a model file, where its relative references resolve.
pub(crate) fn model_dir(model: &Path) -> PathBuf {
    match model.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Resolves `reference` (a relative path as written in the model, or an absolute one) against the
/// model's folder `dir`. Unless `allow_outside`, refuses absolute paths, `..` that climbs out of
/// the folder, and paths that lead out of it through symbolic links (checked on the canonical
/// paths when the file exists).
pub(crate) fn resolve(
    dir: &Path,
    reference: &Path,
    allow_outside: bool,
) -> Result<PathBuf, Outside> {
    let mut depth: i64 = 0;
    let mut absolute = false;
    for c in reference.components() {
        match c {
            Component::Prefix(_) | Component::RootDir => absolute = true,
            Component::CurDir => {}
            Component::ParentDir => depth -= 1,
            Component::Normal(_) => depth += 1,
        }
        if depth < 0 && !allow_outside {
            return Err(Outside);
        }
    }
    if absolute {
        return if allow_outside {
            Ok(reference.to_path_buf())
        } else {
            Err(Outside)
        };
    }
    let joined = dir.join(reference);
    if !allow_outside {
        if let (Ok(base), Ok(target)) = (dir.canonicalize(), joined.canonicalize()) {
            if !target.starts_with(&base) {
                return Err(Outside);
            }
        }
    }
    Ok(joined)
}

/// Reads the first `want` bytes of the regular file at `path` (all of it when `want` is `None`),
/// refusing what is not a regular file (a folder, a device, a FIFO), a file shorter than `want`
/// (before allocating anything), and a whole-file read larger than `max` bytes.
pub(crate) fn read_regular(path: &Path, want: Option<u64>, max: u64) -> Result<Vec<u8>, String> {
    let unreadable = |e: std::io::Error| format!("{}: {e}", path.display());
    let meta = std::fs::metadata(path).map_err(unreadable)?;
    if !meta.is_file() {
        return Err(format!("{}: not a regular file", path.display()));
    }
    let len = meta.len();
    let take = match want {
        Some(w) if w > len => {
            return Err(format!(
                "{}: the file has {len} bytes, {w} are needed",
                path.display()
            ))
        }
        Some(w) => w,
        None if len > max => {
            return Err(format!(
                "{}: the file has {len} bytes, more than the {max} accepted",
                path.display()
            ))
        }
        None => len,
    };
    let file = std::fs::File::open(path).map_err(unreadable)?;
    let mut out = Vec::with_capacity(usize::try_from(take).unwrap_or(0));
    file.take(take).read_to_end(&mut out).map_err(unreadable)?;
    if (out.len() as u64) < take {
        return Err(format!(
            "{}: the file ended after {} bytes, {take} are needed",
            path.display(),
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lexical_checks() {
        let dir = Path::new("/nonexistent-sahara/models");
        let ok = |r: &str| resolve(dir, Path::new(r), false).map_err(|_| r.to_owned());
        assert_eq!(ok("a.bin").unwrap(), dir.join("a.bin"));
        assert_eq!(ok("sub/../a.bin").unwrap(), dir.join("sub/../a.bin"));
        assert!(ok("../a.bin").is_err());
        assert!(ok("sub/../../a.bin").is_err());
        assert!(ok("/etc/passwd").is_err());
        assert!(resolve(dir, Path::new("../a.bin"), true).is_ok());
        assert_eq!(
            resolve(dir, Path::new("/etc/passwd"), true).unwrap(),
            PathBuf::from("/etc/passwd")
        );
        assert_eq!(model_dir(Path::new("x.obj")), PathBuf::from("."));
        assert_eq!(model_dir(Path::new("a/x.obj")), PathBuf::from("a"));
    }

    #[test]
    fn reading_checks_before_allocating() {
        let p = std::env::temp_dir().join(format!("sahara-scene-{}-files.bin", std::process::id()));
        std::fs::write(&p, [1u8, 2, 3, 4]).unwrap();
        assert_eq!(read_regular(&p, Some(2), 0).unwrap(), vec![1, 2]);
        assert_eq!(read_regular(&p, None, 10).unwrap(), vec![1, 2, 3, 4]);
        assert!(read_regular(&p, Some(1 << 40), 0)
            .unwrap_err()
            .contains("has 4 bytes"));
        assert!(read_regular(&p, None, 3).is_err());
        assert!(read_regular(&std::env::temp_dir(), None, 10).is_err());
        std::fs::remove_file(&p).unwrap();
    }
}
