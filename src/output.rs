//! Writing results: PNG and OpenEXR, always atomically (a temporary file in the same folder,
//! then a rename), so a failure never leaves a half-written file or clobbers the old one. Several
//! outputs of one command are written together ([`write_all_atomic`]): all temporaries first,
//! the renames only when every one was written.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks that `path` (given with the command-line flag `flag`) ends in `.ext`.
pub fn check_extension(path: &Path, ext: &str, flag: &'static str) -> Result<()> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
    {
        return Ok(());
    }
    Err(Error::Invalid {
        what: flag,
        message: format!("{}: the file name must end in .{ext}", path.display()),
    })
}

/// A temporary file beside `path` holding `bytes`, synced, with the mode of the file it will
/// replace (or 0644).
fn stage(path: &Path, bytes: &[u8]) -> Result<tempfile::NamedTempFile> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".pbr-gl-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| {
            Error::write(
                path,
                format!("{e} (does the folder exist and is it writable?)"),
            )
        })?;
    // Temporary files are created private (0600); give the result the usual mode, or keep the
    // mode of the file it replaces.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode());
        std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(mode))
            .map_err(|e| Error::write(path, e))?;
    }
    tmp.write_all(bytes)
        .and_then(|_| tmp.as_file().sync_all())
        .map_err(|e| Error::write(path, e))?;
    Ok(tmp)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all_atomic(&[(path, bytes.to_vec())])
}

/// Writes every `(path, bytes)`: each to a temporary beside it first; only when all are
/// written are they renamed into place. An error (a missing folder, a full disk) leaves every
/// path as it was and no temporary behind.
pub fn write_all_atomic(outputs: &[(&Path, Vec<u8>)]) -> Result<()> {
    let staged = outputs
        .iter()
        .map(|(path, bytes)| stage(path, bytes))
        .collect::<Result<Vec<_>>>()?;
    for (tmp, (path, _)) in staged.into_iter().zip(outputs) {
        tmp.persist(path).map_err(|e| Error::write(path, e.error))?;
    }
    Ok(())
}

/// Encodes an image as PNG in memory (`path` names it in an error).
pub fn encode_png<P: image::PixelWithColorType>(
    path: &Path,
    image: &image::ImageBuffer<P, Vec<P::Subpixel>>,
) -> Result<Vec<u8>>
where
    [P::Subpixel]: image::EncodableLayout,
{
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::write(path, e))?;
    Ok(bytes)
}

/// Encodes linear float RGBA as OpenEXR (32-bit float channels) in memory.
pub fn encode_exr(path: &Path, image: &image::Rgba32FImage) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::OpenExr,
        )
        .map_err(|e| Error::write(path, e))?;
    Ok(bytes)
}

/// Writes a render's outputs together: the PNG, and the luminance buffer as OpenEXR if asked.
/// Both are encoded first, then written with [`write_all_atomic`]: a failing one leaves the
/// other as it was.
pub fn write_render(
    png: &Path,
    image: &image::RgbaImage,
    hdr: Option<(&Path, &image::Rgba32FImage)>,
) -> Result<()> {
    let start = std::time::Instant::now();
    let mut outputs = vec![(png, encode_png(png, image)?)];
    if let Some((path, luminance)) = hdr {
        outputs.push((path, encode_exr(path, luminance)?));
    }
    let encoded = start.elapsed();
    write_all_atomic(&outputs)?;
    log::debug!(
        "outputs encoded in {:.1} ms, written in {:.1} ms",
        encoded.as_secs_f64() * 1e3,
        (start.elapsed() - encoded).as_secs_f64() * 1e3
    );
    for (path, _) in &outputs {
        log::info!("wrote {}", path.display());
    }
    Ok(())
}

/// Writes every view of the frame as `NAME.png` into `dir` (made if missing), for a handout,
/// all or none: they are rendered and encoded first, then written together
/// ([`write_all_atomic`]). Returns the files written.
pub fn dump_views(
    renderer: &mut crate::render::Renderer,
    scene: &crate::render::GpuScene,
    view: &crate::render::View,
    dir: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>> {
    let outputs = encode_views(dir, crate::render::render_all_views(renderer, scene, view)?)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    let refs: Vec<(&std::path::Path, Vec<u8>)> = outputs
        .iter()
        .map(|(p, b)| (p.as_path(), b.clone()))
        .collect();
    write_all_atomic(&refs)?;
    Ok(outputs.into_iter().map(|(p, _)| p).collect())
}

/// A render's outputs — the PNG, the EXR if asked, and every view of the frame into `dump_dir`
/// if asked — all or none ([`write_render_and_views`]): what `pbr-gl render`
/// writes.
pub fn write_frame_outputs(
    renderer: &mut crate::render::Renderer,
    scene: &crate::render::GpuScene,
    view: &crate::render::View,
    png: &std::path::Path,
    image: &image::RgbaImage,
    hdr: Option<(&std::path::Path, &image::Rgba32FImage)>,
    dump_dir: Option<&std::path::Path>,
) -> Result<()> {
    let views = match dump_dir {
        Some(dir) => Some((dir, crate::render::render_all_views(renderer, scene, view)?)),
        None => None,
    };
    write_render_and_views(png, image, hdr, views)
}

/// The views as PNG files of `dir`: (path, encoded bytes); each caption logged.
pub fn encode_views(
    dir: &std::path::Path,
    views: Vec<crate::render::RenderedView>,
) -> Result<Vec<(std::path::PathBuf, Vec<u8>)>> {
    views
        .into_iter()
        .map(|(name, image, caption)| {
            let path = dir.join(name);
            log::info!("{}: {caption}", path.display());
            let bytes = encode_png(&path, &image)?;
            Ok((path, bytes))
        })
        .collect()
}

/// A render's outputs and, if asked, every view of its frame into a folder, all or none: each
/// is encoded first, then all are written together ([`write_all_atomic`]); a folder made for
/// the views is removed again when the write fails.
pub fn write_render_and_views(
    png: &Path,
    image: &image::RgbaImage,
    hdr: Option<(&Path, &image::Rgba32FImage)>,
    views: Option<(&Path, Vec<crate::render::RenderedView>)>,
) -> Result<()> {
    let Some((dir, views)) = views else {
        return write_render(png, image, hdr);
    };
    let dumped = encode_views(dir, views)?;
    let mut outputs = vec![(png, encode_png(png, image)?)];
    if let Some((path, luminance)) = hdr {
        outputs.push((path, encode_exr(path, luminance)?));
    }
    outputs.extend(dumped.iter().map(|(p, b)| (p.as_path(), b.clone())));
    let made = !dir.exists();
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    if let Err(e) = write_all_atomic(&outputs) {
        if made {
            let _ = std::fs::remove_dir(dir); // empty: nothing was written into it
        }
        return Err(e);
    }
    log::info!(
        "wrote {} and {} views into {}",
        png.display(),
        dumped.len(),
        dir.display()
    );
    Ok(())
}

/// Refuses a render's output, `--hdr` or `--dump-passes` file that names one of its inputs:
/// the scene file, and the scene's meshes, maps and environment map ([`refuse_overwriting`]).
pub fn refuse_overwriting_inputs(
    scene: &crate::Scene,
    scene_file: Option<&Path>,
    output: &Path,
    hdr: Option<&Path>,
    dump_dir: Option<&Path>,
) -> Result<()> {
    let mut inputs = scene.input_files();
    inputs.extend(scene_file.map(Path::to_path_buf));
    let mut outputs = vec![("--output", output.to_path_buf())];
    outputs.extend(hdr.map(|h| ("--hdr", h.to_path_buf())));
    if let Some(dir) = dump_dir {
        // The views' files: an input named like one (albedo.png) in that folder would go.
        outputs.extend(
            crate::render::Inspect::names()
                .into_iter()
                .map(|n| ("--dump-passes", dir.join(format!("{n}.png")))),
        );
    }
    refuse_overwriting(&outputs, &inputs)
}

/// Refuses any of `outputs` (flag, path) that names one of `inputs` (compared as canonical
/// paths): writing it would destroy an input of the same command.
pub fn refuse_overwriting(outputs: &[(&str, PathBuf)], inputs: &[PathBuf]) -> Result<()> {
    let canonical = |p: &Path| -> Option<PathBuf> {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(dir.canonicalize().ok()?.join(p.file_name()?))
    };
    let inputs: Vec<(PathBuf, &PathBuf)> = inputs
        .iter()
        .filter_map(|i| Some((canonical(i)?, i)))
        .collect();
    for (flag, out) in outputs {
        let Some(target) = canonical(out) else {
            continue;
        };
        if let Some((_, input)) = inputs.iter().find(|(c, _)| *c == target) {
            return Err(Error::Invalid {
                what: "output",
                message: format!(
                    "{flag} {} is one of this render's inputs ({}); writing it would destroy it: choose another name",
                    out.display(),
                    input.display()
                ),
            });
        }
    }
    Ok(())
}

/// Encodes an 8-bit RGBA image as PNG and writes it atomically.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> Result<()> {
    write_atomic(path, &encode_png(path, image)?)
}

/// Encodes an 8-bit RGB image as PNG and writes it atomically.
pub fn write_png_rgb(path: &Path, image: &image::RgbImage) -> Result<()> {
    write_atomic(path, &encode_png(path, image)?)
}

/// Writes linear float RGBA as OpenEXR (32-bit float channels), atomically.
pub fn write_exr(path: &Path, image: &image::Rgba32FImage) -> Result<()> {
    write_atomic(path, &encode_exr(path, image)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_and_fails_cleanly() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let missing = dir.path().join("no/such/dir/a.bin");
        assert!(write_atomic(&missing, b"x").is_err());
        // Only the file itself is left: no temporary files.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn outputs_written_together_are_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.png");
        std::fs::write(&a, b"old").unwrap();
        let missing = dir.path().join("no/b.exr");
        assert!(write_all_atomic(&[(&a, b"new".to_vec()), (&missing, b"x".to_vec())]).is_err());
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let b = dir.path().join("b.exr");
        write_all_atomic(&[(&a, b"new".to_vec()), (&b, b"hdr".to_vec())]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new");
        assert_eq!(std::fs::read(&b).unwrap(), b"hdr");
    }
}
