//! The one way mend replaces a file: every spec, strategy, report and
//! chart it writes goes through [`write_file_atomically`].
//!
//! The text goes to a temporary file of a name no one else uses, created
//! exclusively in the target's folder (`O_CREAT | O_EXCL`: a symlink
//! planted there is never followed, and two writers never share a file),
//! made durable (`fsync`), renamed over the target (atomic within one file
//! system) and the folder made durable too, so after a crash the target
//! holds its old content or all of the new, never part of it.

use std::fs::{File, OpenOptions};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Temporary names tried before giving up (each taken one is skipped).
const ATTEMPTS: u32 = 64;

/// Distinguishes the temporary files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path`, replacing it atomically (see the module).
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (tmp, mut file) = create_temp(path)?;
    let result = (|| {
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)?;
        sync_folder(path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// A new temporary file next to `path`, created exclusively.
fn create_temp(path: &Path) -> std::io::Result<(PathBuf, File)> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    for _ in 0..ATTEMPTS {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = path.with_file_name(format!(".{name}.{}.{n}.mend-tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::new(ErrorKind::AlreadyExists, "no free temporary name next to the file"))
}

/// Makes the rename durable: the folder's entry is data too.
fn sync_folder(path: &Path) -> std::io::Result<()> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Some file systems refuse to open or sync a folder; the rename has
    // happened either way.
    match File::open(folder).and_then(|f| f.sync_all()) {
        Ok(()) => Ok(()),
        Err(e)
            if matches!(e.kind(), ErrorKind::PermissionDenied | ErrorKind::InvalidInput | ErrorKind::Unsupported) =>
        {
            Ok(())
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mend-atomic-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary_behind() {
        let d = folder("replace");
        let out = d.join("spec.structuredslugs");
        std::fs::write(&out, "old").unwrap();
        write_file_atomically(&out, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        let _ = std::fs::remove_dir_all(&d);
    }

    /// The old helper wrote through the fixed name `<out>.mend-tmp` and
    /// followed a symlink planted there, overwriting its target.
    #[cfg(unix)]
    #[test]
    fn a_symlink_planted_next_to_the_output_is_not_followed() {
        let d = folder("symlink");
        let victim = d.join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let out = d.join("out.structuredslugs");
        std::os::unix::fs::symlink(&victim, d.join("out.mend-tmp")).unwrap();
        for n in 0..4 {
            let tmp = d.join(format!(".out.structuredslugs.{}.{n}.mend-tmp", std::process::id()));
            let _ = std::os::unix::fs::symlink(&victim, tmp);
        }
        write_file_atomically(&out, b"spec").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "spec");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn writers_in_one_folder_never_share_a_temporary_file() {
        let d = folder("parallel");
        let handles: Vec<_> = (0..8)
            .map(|i| {
                let out = d.join(format!("f{}", i % 2));
                std::thread::spawn(move || {
                    for _ in 0..50 {
                        let text = format!("{i}").repeat(10_000);
                        write_file_atomically(&out, text.as_bytes()).unwrap();
                    }
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
        for f in ["f0", "f1"] {
            let text = std::fs::read_to_string(d.join(f)).unwrap();
            let first = text.chars().next().unwrap();
            assert!(text.len() == 10_000 && text.chars().all(|c| c == first), "{f} holds one writer's whole text");
        }
        let _ = std::fs::remove_dir_all(&d);
    }
}
