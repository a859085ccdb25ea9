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

/// Encodes linear float RGBA (or RGB) as OpenEXR (32-bit float channels) in memory.
pub fn encode_exr<P: image::PixelWithColorType<Subpixel = f32>>(
    path: &Path,
    image: &image::ImageBuffer<P, Vec<f32>>,
) -> Result<Vec<u8>> {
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
    frame: Rendered,
    extra: &ExtraFiles,
) -> Result<()> {
    let data = extra.encode_data(renderer, scene, view, &frame.names)?;
    let views = match &extra.dump_passes {
        Some(dir) => Some((
            dir.as_path(),
            crate::render::render_all_views(renderer, scene, view)?,
        )),
        None => None,
    };
    let hdr = extra.hdr.as_deref().zip(frame.luminance);
    write_render_and_views(frame.png, frame.image, hdr, views, data)
}

/// A rendered frame, to be written: where, the picture, the luminance buffer if read back,
/// and the scene's objects' names in order (the ids' table).
pub struct Rendered<'a> {
    /// The PNG's path (`--output`).
    pub png: &'a Path,
    /// The picture.
    pub image: &'a image::RgbaImage,
    /// The luminance buffer, read back when `--hdr` asks for it.
    pub luminance: Option<&'a image::Rgba32FImage>,
    /// The objects' names.
    pub names: Vec<String>,
}

impl<'a> Rendered<'a> {
    /// The frame of `scene`.
    pub fn of(
        png: &'a Path,
        image: &'a image::RgbaImage,
        luminance: Option<&'a image::Rgba32FImage>,
        scene: &crate::Scene,
    ) -> Self {
        let names = scene.objects.iter().map(|o| o.name.clone()).collect();
        Rendered {
            png,
            image,
            luminance,
            names,
        }
    }
}

/// What `pbr-gl render` writes beside the image, if asked: the luminance buffer, every view,
/// and the data outputs (`--depth`, `--normals`, `--ids`, from
/// [`crate::render::Renderer::render_data`]: one sample at each pixel's centre, whatever the
/// antialiasing, rows top-down). All are written together with the image, or none.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ExtraFiles {
    /// Also write the luminance buffer before tone mapping (linear RGBA floats) as OpenEXR.
    #[arg(long, value_name = "OUT.exr")]
    pub hdr: Option<PathBuf>,
    /// Also write every view of the frame (every pass's buffers, the BRDF terms) as PNGs here.
    #[arg(long, value_name = "DIR")]
    pub dump_passes: Option<PathBuf>,
    /// Also write each pixel's depth along the view axis (the scene's units, inf on the
    /// background) as OpenEXR, in R, G and B alike.
    #[arg(long, value_name = "OUT.exr")]
    pub depth: Option<PathBuf>,
    /// Also write each pixel's world-space normal (x, y, z in R, G, B; 0 on the background) as
    /// OpenEXR.
    #[arg(long, value_name = "OUT.exr")]
    pub normals: Option<PathBuf>,
    /// Also write each pixel's object as a 16-bit grey PNG (its index in the scene + 1, 0 on
    /// the background), and the table of ids and object names as JSON beside it (OUT.json).
    #[arg(long, value_name = "OUT.png")]
    pub ids: Option<PathBuf>,
}

impl ExtraFiles {
    /// Checks the files' extensions.
    pub fn check(&self) -> Result<()> {
        for (path, ext, flag) in [
            (&self.hdr, "exr", "--hdr"),
            (&self.depth, "exr", "--depth"),
            (&self.normals, "exr", "--normals"),
            (&self.ids, "png", "--ids"),
        ] {
            if let Some(p) = path {
                check_extension(p, ext, flag)?;
            }
        }
        Ok(())
    }

    /// Every data file they write, with its flag (the ids' table too).
    pub fn data_paths(&self) -> Vec<(&'static str, PathBuf)> {
        let mut out = Vec::new();
        out.extend(self.depth.clone().map(|p| ("--depth", p)));
        out.extend(self.normals.clone().map(|p| ("--normals", p)));
        if let Some(ids) = &self.ids {
            out.push(("--ids", ids.clone()));
            out.push(("--ids", ids.with_extension("json")));
        }
        out
    }

    /// Renders the data, if any file asks for it, and encodes each file.
    pub fn encode_data(
        &self,
        renderer: &mut crate::render::Renderer,
        scene: &crate::render::GpuScene,
        view: &crate::render::View,
        names: &[String],
    ) -> Result<Vec<(PathBuf, Vec<u8>)>> {
        if self.data_paths().is_empty() {
            return Ok(Vec::new());
        }
        let d = renderer.render_data(scene, view)?;
        let mut out = Vec::new();
        let rgb = |v: Vec<f32>| image::Rgb32FImage::from_raw(d.width, d.height, v).expect("sized");
        if let Some(p) = &self.depth {
            let v = d.depth.iter().flat_map(|z| [*z; 3]).collect();
            out.push((p.clone(), encode_exr(p, &rgb(v))?));
        }
        if let Some(p) = &self.normals {
            let v = d.normal.iter().flatten().copied().collect();
            out.push((p.clone(), encode_exr(p, &rgb(v))?));
        }
        if let Some(p) = &self.ids {
            if names.len() > u16::MAX as usize {
                return Err(Error::Invalid {
                    what: "--ids",
                    message: format!(
                        "{} objects: a 16-bit PNG holds ids up to {}",
                        names.len(),
                        u16::MAX
                    ),
                });
            }
            let v = d.ids.iter().map(|i| *i as u16).collect();
            let ids =
                image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(d.width, d.height, v)
                    .expect("sized");
            out.push((p.clone(), encode_png(p, &ids)?));
            let table = serde_json::json!({
                "background": 0,
                "objects": names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| serde_json::json!({ "id": i + 1, "name": n }))
                    .collect::<Vec<_>>(),
            });
            let json = p.with_extension("json");
            let bytes = serde_json::to_vec_pretty(&table).map_err(|e| Error::write(&json, e))?;
            out.push((json, bytes));
        }
        Ok(out)
    }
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
    data: Vec<(PathBuf, Vec<u8>)>,
) -> Result<()> {
    let mut outputs = vec![(png, encode_png(png, image)?)];
    if let Some((path, luminance)) = hdr {
        outputs.push((path, encode_exr(path, luminance)?));
    }
    outputs.extend(data.iter().map(|(p, b)| (p.as_path(), b.clone())));
    let Some((dir, views)) = views else {
        write_all_atomic(&outputs)?;
        for (path, _) in &outputs {
            log::info!("wrote {}", path.display());
        }
        return Ok(());
    };
    let dumped = encode_views(dir, views)?;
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
    extra: &ExtraFiles,
) -> Result<()> {
    let mut inputs = scene.input_files();
    inputs.extend(scene_file.map(Path::to_path_buf));
    let mut outputs = vec![("--output", output.to_path_buf())];
    outputs.extend(extra.hdr.clone().map(|h| ("--hdr", h)));
    outputs.extend(extra.data_paths());
    if let Some(dir) = &extra.dump_passes {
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
