//! Reading input files: only regular files (a FIFO would block forever, a device never end),
//! and never more than a limit, checked against the file's size before reading and enforced
//! while reading (a file that grows is cut at the limit + 1 byte and refused).

use std::io::{Error, ErrorKind, Read};
use std::path::Path;

/// The largest scene file read, in bytes.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;
/// The largest image file read, in bytes (its decoded size has limits of its own).
pub const MAX_IMAGE_FILE_BYTES: u64 = 512 << 20;

/// `f` of every item, on every core (items dealt round-robin to one thread per core), in the
/// items' order: decoding a scene's images is most of its load time.
pub(crate) fn parallel_map<T: Sync, U: Send>(items: &[T], f: impl Fn(&T) -> U + Sync) -> Vec<U> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(items.len());
    if threads <= 1 {
        return items.iter().map(f).collect();
    }
    let mut out: Vec<Option<U>> = std::iter::repeat_with(|| None).take(items.len()).collect();
    std::thread::scope(|scope| {
        let f = &f;
        let workers: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..items.len())
                        .step_by(threads)
                        .map(|i| (i, f(&items[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for w in workers {
            for (i, u) in w.join().expect("a loading thread panicked") {
                out[i] = Some(u);
            }
        }
    });
    out.into_iter()
        .map(|u| u.expect("every item mapped"))
        .collect()
}

/// Reads the regular file at `path`, of at most `limit` bytes; `what` names the kind of file
/// in the message of a file over the limit ("an OBJ mesh").
pub fn read_limited(path: &Path, limit: u64, what: &str) -> std::io::Result<Vec<u8>> {
    // stat, not open: opening a FIFO blocks until a writer comes.
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a FIFO, a socket or a device)"
        };
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("it is {kind}; give the path of a file"),
        ));
    }
    let too_big = |size: u64| {
        Error::new(
            ErrorKind::InvalidData,
            format!(
                "it is {} MiB, over the limit of {} MiB for {what}",
                size.div_ceil(1 << 20),
                limit >> 20
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_fifos_and_devices_are_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_limited(dir.path(), 10, "a test").unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
        #[cfg(unix)]
        {
            let fifo = dir.path().join("fifo");
            let ok = std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .is_ok_and(|s| s.success());
            if ok {
                let e = read_limited(&fifo, 10, "a test").unwrap_err();
                assert!(e.to_string().contains("not a regular file"), "{e}");
            }
            let e = read_limited(Path::new("/dev/zero"), 10, "a test").unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
        }
    }

    #[test]
    fn sizes_are_checked_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("big");
        std::fs::write(&f, vec![b'x'; 3 << 20]).unwrap();
        let e = read_limited(&f, 1 << 20, "a test file").unwrap_err();
        assert!(
            e.to_string()
                .contains("3 MiB, over the limit of 1 MiB for a test file"),
            "{e}"
        );
        assert_eq!(read_limited(&f, 3 << 20, "x").unwrap().len(), 3 << 20);
    }
}
