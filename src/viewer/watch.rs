//! `--watch-shaders`: the shader folder's files watched by their modification times.

use std::path::PathBuf;
use std::time::Instant;

/// Watches a folder of shader files by their modification times.
pub(super) struct ShaderWatch {
    pub(super) dir: PathBuf,
    stamps: Vec<Option<std::time::SystemTime>>,
    checked: Instant,
}

impl ShaderWatch {
    pub(super) fn new(dir: PathBuf) -> Self {
        let mut w = ShaderWatch {
            dir,
            stamps: Vec::new(),
            checked: Instant::now(),
        };
        w.stamps = w.read_stamps();
        w
    }

    fn read_stamps(&self) -> Vec<Option<std::time::SystemTime>> {
        crate::render::Shaders::builtin()
            .names()
            .map(|n| {
                std::fs::metadata(self.dir.join(n))
                    .and_then(|m| m.modified())
                    .ok()
            })
            .collect()
    }

    /// Whether a file changed since the last call (checked at most twice a second).
    pub(super) fn changed(&mut self) -> bool {
        if self.checked.elapsed().as_secs_f32() < 0.5 {
            return false;
        }
        self.checked = Instant::now();
        let now = self.read_stamps();
        let changed = now != self.stamps;
        self.stamps = now;
        changed
    }
}
