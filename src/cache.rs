//! A cache on disk of what is slow to compute and always the same for the same inputs: an
//! environment's precomputed maps (its irradiance and prefiltered chain, drawn on the GPU
//! from every texel of the map — a second or more for a 2k sky on a software rasterizer).
//! A dataset script that renders under one sky in many processes, or a screenshot test run
//! again, precomputes it once.
//!
//! Each entry is one file named by its key, a 128-bit hash of everything that goes into it
//! (the inputs, the shader sources, the build's own sources, the GL renderer), so an entry is
//! never used for other inputs or by another build or driver: what a cached render gives is
//! what the computation gives, byte for byte (tests/environment_cache.rs). An entry holds its
//! key and a checksum of its contents; a damaged or foreign file is a miss (and is replaced),
//! never an error. Writing is best effort: a folder that cannot be written only logs a warning.
//!
//! Where: `PBR_GL_CACHE_DIR` if set (empty or `off`: no cache), else `$XDG_CACHE_HOME/pbr-gl`,
//! else `$HOME/.cache/pbr-gl`. Its size is kept under `PBR_GL_CACHE_MAX_MB` (default 512) by
//! removing the entries used least recently.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::SystemTime;
use xxhash_rust::xxh3::{xxh3_64, Xxh3};

/// The first bytes of every entry (the layout's version in the last).
const MAGIC: &[u8; 8] = b"PBRGLCA1";
/// The default size limit, in MiB.
pub const DEFAULT_MAX_MB: u64 = 512;
/// A hash of this build's Rust sources (`build.rs`): an entry made by other code is not read.
const SOURCE_HASH: &str = env!("PBR_GL_SOURCE_HASH");

/// Where the cache is, and how large it may grow.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cache {
    dir: Option<PathBuf>,
    max_bytes: u64,
}

impl Cache {
    /// No cache: everything is computed.
    pub fn off() -> Self {
        Cache {
            dir: None,
            max_bytes: 0,
        }
    }

    /// A cache in `dir` (made when first written), of the default size limit.
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Cache {
            dir: Some(dir.into()),
            max_bytes: DEFAULT_MAX_MB << 20,
        }
    }

    /// The same cache, kept under `bytes`.
    pub fn with_max_bytes(mut self, bytes: u64) -> Self {
        self.max_bytes = bytes;
        self
    }

    /// The cache the environment names (see the module's documentation).
    pub fn from_env() -> Self {
        let var = |name| std::env::var_os(name).filter(|v| !v.is_empty());
        let dir = match std::env::var_os("PBR_GL_CACHE_DIR") {
            Some(v) if v.is_empty() || v == "off" => None,
            Some(v) => Some(PathBuf::from(v)),
            None => var("XDG_CACHE_HOME")
                .map(PathBuf::from)
                .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache")))
                .map(|d| d.join("pbr-gl")),
        };
        let mb = match std::env::var("PBR_GL_CACHE_MAX_MB") {
            Ok(v) => v.trim().parse::<u64>().unwrap_or_else(|_| {
                log::warn!(
                    "PBR_GL_CACHE_MAX_MB={v:?} is not a whole number of MiB; using {DEFAULT_MAX_MB}"
                );
                DEFAULT_MAX_MB
            }),
            Err(_) => DEFAULT_MAX_MB,
        };
        match dir {
            Some(dir) => Cache::at(dir).with_max_bytes(mb << 20),
            None => Cache::off(),
        }
    }

    /// The folder, if there is a cache.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// The file of `kind`'s entry `key`.
    pub fn path(&self, kind: &str, key: u128) -> Option<PathBuf> {
        self.dir
            .as_ref()
            .map(|d| d.join(format!("{kind}-{key:032x}.bin")))
    }

    /// The contents stored under `key`, if there is such an entry and it is whole. A damaged
    /// entry is removed (and logged); a hit marks the entry as used now.
    pub fn load(&self, kind: &str, key: u128) -> Option<Vec<u8>> {
        let path = self.path(kind, key)?;
        let bytes = std::fs::read(&path).ok()?;
        match unwrap_entry(&bytes, key) {
            Some(payload) => {
                // Marks it used, for the trimming (best effort: a read-only cache still serves).
                let _ = std::fs::File::options()
                    .write(true)
                    .open(&path)
                    .and_then(|f| f.set_modified(SystemTime::now()));
                log::debug!("cache: read {}", path.display());
                Some(payload.to_vec())
            }
            None => {
                log::warn!(
                    "cache: {} is damaged or not pbr-gl's; computing it again",
                    path.display()
                );
                let _ = std::fs::remove_file(&path);
                None
            }
        }
    }

    /// Stores `payload` under `key` (atomically: a reader sees the whole entry or none), then
    /// trims the cache to its size limit. Failures are logged, not returned: the cache only
    /// saves time.
    pub fn store(&self, kind: &str, key: u128, payload: &[u8]) {
        let Some(path) = self.path(kind, key) else {
            return;
        };
        let dir = path.parent().expect("an entry is in the cache's folder");
        let written = std::fs::create_dir_all(dir)
            .map_err(|e| e.to_string())
            .and_then(|_| write_entry(&path, key, payload).map_err(|e| e.to_string()));
        match written {
            Ok(()) => {
                log::debug!("cache: wrote {}", path.display());
                self.trim(dir);
            }
            Err(e) => log::warn!(
                "cache: could not write {} ({e}); set PBR_GL_CACHE_DIR to a writable folder, or to off",
                path.display()
            ),
        }
    }

    /// Removes the least recently used entries until the rest fit the size limit.
    fn trim(&self, dir: &Path) {
        let Ok(read) = std::fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<(SystemTime, u64, PathBuf)> = read
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let m = e.metadata().ok()?;
                let name = e.file_name().to_string_lossy().into_owned();
                let modified = m.modified().ok()?;
                // A write that died left its temporary: gone after an hour.
                let temporary = name
                    .strip_prefix(TEMPORARY)
                    .is_some_and(|r| r.len() == 6 && r.bytes().all(|b| b.is_ascii_alphanumeric()));
                if temporary && modified.elapsed().is_ok_and(|a| a > STALE) {
                    let _ = std::fs::remove_file(e.path());
                }
                // Only this cache's entries count and go, whatever else the folder holds.
                is_entry_name(&name).then(|| (modified, m.len(), e.path()))
            })
            .collect();
        let mut total: u64 = entries.iter().map(|e| e.1).sum();
        entries.sort();
        for (_, len, path) in entries {
            if total <= self.max_bytes {
                break;
            }
            if std::fs::remove_file(&path).is_ok() {
                log::debug!("cache: removed {} (over the size limit)", path.display());
                total -= len;
            }
        }
    }
}

/// The prefix of an entry's temporary file while it is written (six random characters follow).
const TEMPORARY: &str = ".entry";
/// How old a temporary file is when its writer is taken to have died.
const STALE: std::time::Duration = std::time::Duration::from_secs(3600);

/// Whether `name` is an entry's file name, `KIND-` and 32 hex digits `.bin` ([`Cache::path`]).
fn is_entry_name(name: &str) -> bool {
    name.strip_suffix(".bin")
        .and_then(|n| n.rsplit_once('-'))
        .is_some_and(|(kind, key)| {
            !kind.is_empty() && key.len() == 32 && key.bytes().all(|b| b.is_ascii_hexdigit())
        })
}

/// A key: the hash of `parts`, this build's sources and the layout's version.
pub fn key(parts: &[&[u8]]) -> u128 {
    let mut h = Xxh3::new();
    h.update(MAGIC);
    h.update(SOURCE_HASH.as_bytes());
    for part in parts {
        // Each part's length first, so that no two splits of the same bytes hash alike.
        h.update(&(part.len() as u64).to_le_bytes());
        h.update(part);
    }
    h.digest128()
}

/// Writes an entry file: the magic, the key, the payload's length, the payload, its checksum
/// (atomically). [`Cache::store`] names the file; this is for tools and tests that make one.
pub fn write_entry(path: &Path, key: u128, payload: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .prefix(TEMPORARY)
        .tempfile_in(dir)?;
    tmp.write_all(MAGIC)?;
    tmp.write_all(&key.to_le_bytes())?;
    tmp.write_all(&(payload.len() as u64).to_le_bytes())?;
    tmp.write_all(payload)?;
    tmp.write_all(&xxh3_64(payload).to_le_bytes())?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// The key and payload of an entry file, if it is a whole one (for tools and tests).
pub fn read_entry(path: &Path) -> Option<(u128, Vec<u8>)> {
    let bytes = std::fs::read(path).ok()?;
    let key = u128::from_le_bytes(*bytes.strip_prefix(MAGIC)?.first_chunk::<16>()?);
    Some((key, unwrap_entry(&bytes, key)?.to_vec()))
}

/// The payload of an entry's `bytes`, if they are a whole entry for `key`.
fn unwrap_entry(bytes: &[u8], key: u128) -> Option<&[u8]> {
    let rest = bytes.strip_prefix(MAGIC)?;
    let (stored, rest) = rest.split_first_chunk::<16>()?;
    let (len, rest) = rest.split_first_chunk::<8>()?;
    let len = usize::try_from(u64::from_le_bytes(*len)).ok()?;
    if u128::from_le_bytes(*stored) != key || rest.len() != len.checked_add(8)? {
        return None;
    }
    let (payload, sum) = rest.split_at(len);
    (sum == xxh3_64(payload).to_le_bytes()).then_some(payload)
}

/// Writes a payload: numbers little-endian, arrays with their length first.
#[derive(Default)]
pub struct Writer(Vec<u8>);

impl Writer {
    /// A 32-bit integer.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A double.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// 16-bit words (half floats' bits).
    pub fn u16s(&mut self, v: &[u16]) -> &mut Self {
        self.0.extend_from_slice(&(v.len() as u64).to_le_bytes());
        self.0.extend_from_slice(bytemuck::cast_slice(v));
        self
    }
    /// Floats.
    pub fn f32s(&mut self, v: &[f32]) -> &mut Self {
        self.0.extend_from_slice(&(v.len() as u64).to_le_bytes());
        self.0.extend_from_slice(bytemuck::cast_slice(v));
        self
    }
    /// The payload.
    pub fn finish(self) -> Vec<u8> {
        self.0
    }
}

/// Reads what a [`Writer`] wrote, in the same order; `None` past the end.
pub struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    /// Reads `payload`.
    pub fn new(payload: &'a [u8]) -> Self {
        Reader(payload)
    }
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        (self.0.len() >= n).then(|| {
            let (head, rest) = self.0.split_at(n);
            self.0 = rest;
            head
        })
    }
    /// A 32-bit integer.
    pub fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    /// A double.
    pub fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn array(&mut self, size: usize) -> Option<&'a [u8]> {
        let n = usize::try_from(u64::from_le_bytes(self.take(8)?.try_into().ok()?)).ok()?;
        self.take(n.checked_mul(size)?)
    }
    /// 16-bit words.
    pub fn u16s(&mut self) -> Option<Vec<u16>> {
        let bytes = self.array(2)?;
        Some(
            bytes
                .chunks_exact(2)
                .map(|c| u16::from_le_bytes([c[0], c[1]]))
                .collect(),
        )
    }
    /// Floats.
    pub fn f32s(&mut self) -> Option<Vec<f32>> {
        let bytes = self.array(4)?;
        Some(
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        )
    }
    /// Whether everything was read.
    pub fn is_done(&self) -> bool {
        self.0.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cache() -> (tempfile::TempDir, Cache) {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::at(dir.path().join("c"));
        (dir, cache)
    }

    #[test]
    fn an_entry_is_read_back_as_stored_and_only_under_its_key() {
        let (_dir, cache) = cache();
        let k = key(&[b"inputs"]);
        assert_eq!(cache.load("env", k), None, "nothing stored yet");
        cache.store("env", k, b"the payload");
        assert_eq!(cache.load("env", k).as_deref(), Some(&b"the payload"[..]));
        assert_eq!(cache.load("env", k ^ 1), None);
        assert_eq!(cache.load("other", k), None);
        // The parts are delimited: the same bytes split otherwise are another key.
        assert_ne!(key(&[b"ab", b"c"]), key(&[b"a", b"bc"]));
        assert_eq!(Cache::off().load("env", k), None);
        Cache::off().store("env", k, b"nowhere"); // a no-op, not an error
    }

    #[test]
    fn a_damaged_or_foreign_entry_is_a_miss_and_is_removed() {
        let (_dir, cache) = cache();
        let k = key(&[b"inputs"]);
        cache.store("env", k, &[7u8; 100]);
        let path = cache.path("env", k).unwrap();
        let whole = std::fs::read(&path).unwrap();
        let mut cases: Vec<Vec<u8>> = vec![
            whole[..whole.len() - 1].to_vec(), // truncated
            whole[..20].to_vec(),              // in the header
            Vec::new(),
        ];
        let mut flipped = whole.clone();
        flipped[40] ^= 1; // a payload bit
        cases.push(flipped);
        let mut other_key = whole.clone();
        other_key[8] ^= 1;
        cases.push(other_key);
        let mut longer = whole.clone();
        longer.push(0);
        cases.push(longer);
        for (i, bytes) in cases.into_iter().enumerate() {
            std::fs::write(&path, bytes).unwrap();
            assert_eq!(cache.load("env", k), None, "case {i}");
            assert!(!path.exists(), "case {i}: the damaged entry is removed");
        }
    }

    #[test]
    fn the_least_recently_used_entries_go_first_past_the_limit() {
        let (_dir, cache) = cache();
        let cache = cache.with_max_bytes(3500); // three entries of 1040 bytes fit, four do not
        let keys: Vec<u128> = (0..3u8).map(|i| key(&[&[i]])).collect();
        let old = SystemTime::now() - std::time::Duration::from_secs(3600);
        for (i, &k) in keys.iter().enumerate() {
            cache.store("env", k, &[0u8; 1000]);
            // Ages apart, oldest first, whatever the file system's clock resolution.
            let f = std::fs::File::options()
                .write(true)
                .open(cache.path("env", k).unwrap());
            f.unwrap()
                .set_modified(old + std::time::Duration::from_secs(i as u64 * 60))
                .unwrap();
        }
        // The oldest is used again, then a fourth entry goes over the limit: the one used
        // least recently goes, the second stored.
        assert!(cache.load("env", keys[0]).is_some());
        cache.store("env", key(&[b"fourth"]), &[0u8; 1000]);
        let left: Vec<bool> = keys
            .iter()
            .map(|&k| cache.path("env", k).unwrap().exists())
            .collect();
        assert_eq!(left, [true, false, true]);
    }

    #[test]
    fn trimming_touches_nothing_but_the_caches_own_entries() {
        let (dir, cache) = cache();
        let cache = cache.with_max_bytes(0); // everything of the cache's goes
        let folder = dir.path().join("c");
        std::fs::create_dir_all(&folder).unwrap();
        let theirs = ["data.bin", "x-1234.bin", "notes.txt", ".entry-theirs-new"];
        for name in theirs {
            std::fs::write(folder.join(name), [0u8; 100]).unwrap();
        }
        let stale = folder.join(".entryDEAD42");
        std::fs::write(&stale, b"a write that died").unwrap();
        let old = SystemTime::now() - 2 * STALE;
        let f = std::fs::File::options().write(true).open(&stale).unwrap();
        f.set_modified(old).unwrap();
        cache.store("env", key(&[b"k"]), b"payload");
        assert!(
            !cache.path("env", key(&[b"k"])).unwrap().exists(),
            "over a limit of 0"
        );
        for name in theirs {
            assert!(folder.join(name).exists(), "{name} left alone");
        }
        assert!(!stale.exists(), "a stale temporary removed");
        assert!(is_entry_name(&format!(
            "environment-{:032x}.bin",
            u128::MAX
        )));
    }

    #[test]
    fn a_folder_that_cannot_be_made_is_logged_not_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a file");
        std::fs::write(&file, b"").unwrap();
        let cache = Cache::at(file.join("under a file"));
        cache.store("env", 1, b"x");
        assert_eq!(cache.load("env", 1), None);
    }

    #[test]
    fn a_payload_reads_back_field_by_field_and_never_past_its_end() {
        let mut w = Writer::default();
        w.u32(7)
            .f64(-2.5)
            .u16s(&[1, 2, 0xffff])
            .f32s(&[0.5, f32::INFINITY]);
        let bytes = w.finish();
        let mut r = Reader::new(&bytes);
        assert_eq!(r.u32(), Some(7));
        assert_eq!(r.f64(), Some(-2.5));
        assert_eq!(r.u16s(), Some(vec![1, 2, 0xffff]));
        assert_eq!(r.f32s(), Some(vec![0.5, f32::INFINITY]));
        assert!(r.is_done());
        assert_eq!(r.u32(), None);
        // A length that runs past the end (a short payload) is None, not a panic.
        let mut r = Reader::new(&bytes[..bytes.len() - 2]);
        r.u32();
        r.f64();
        r.u16s();
        assert_eq!(r.f32s(), None);
        let huge = u64::MAX.to_le_bytes();
        assert_eq!(Reader::new(&huge).u16s(), None);
    }
}
