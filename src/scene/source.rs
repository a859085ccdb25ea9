//! Where a scene's files come from: a folder on disk, or files compiled into the binary. The
//! scene-file loader and the glTF loader both read through it.

use std::path::PathBuf;

/// Where a scene's files come from: a folder on disk, or files compiled into the binary.
pub(crate) trait Source {
    /// Reads the file at `rel` (relative to the scene file), of at most `limit` bytes (`what`
    /// names its kind for that message).
    fn read(&self, rel: &str, limit: u64, what: &str) -> std::io::Result<Vec<u8>>;
    /// The path to show in messages.
    fn show(&self, rel: &str) -> PathBuf;
}

pub(crate) struct DirSource(pub PathBuf);

impl Source for DirSource {
    fn read(&self, rel: &str, limit: u64, what: &str) -> std::io::Result<Vec<u8>> {
        crate::input::read_limited(&self.0.join(rel), limit, what)
    }
    fn show(&self, rel: &str) -> PathBuf {
        self.0.join(rel)
    }
}

pub(crate) struct EmbeddedSource(pub &'static [(&'static str, &'static [u8])]);

impl Source for EmbeddedSource {
    fn read(&self, rel: &str, _limit: u64, _what: &str) -> std::io::Result<Vec<u8>> {
        self.0
            .iter()
            .find(|(name, _)| *name == rel)
            .map(|(_, bytes)| bytes.to_vec())
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "not built in"))
    }
    fn show(&self, rel: &str) -> PathBuf {
        PathBuf::from(format!("<built-in>/{rel}"))
    }
}
