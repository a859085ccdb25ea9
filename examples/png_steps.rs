//! How far apart two images of the same size are, in 8-bit steps: the most any channel moved
//! and how many channels moved at all (RGBA), as docs/performance.md gives a change's effect
//! on the bytes of a render (`pbr-gl render` of the same scene at two commits).
//!
//! ```sh
//! cargo run --release --example png_steps -- BEFORE.png AFTER.png
//! ```

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(args.len() == 2, "usage: png_steps BEFORE.png AFTER.png");
    let open = |path: &str| -> anyhow::Result<image::RgbaImage> {
        let img = image::open(path).map_err(|e| anyhow::anyhow!("{path}: {e}"))?;
        Ok(img.to_rgba8())
    };
    let (a, b) = (open(&args[0])?, open(&args[1])?);
    anyhow::ensure!(
        a.dimensions() == b.dimensions(),
        "{} is {:?} and {} is {:?}: compare images of one size",
        args[0],
        a.dimensions(),
        args[1],
        b.dimensions()
    );
    let steps: Vec<u8> = a
        .iter()
        .zip(b.iter())
        .map(|(x, y)| x.abs_diff(*y))
        .collect();
    let moved = steps.iter().filter(|&&s| s > 0).count();
    let most = steps.iter().copied().max().unwrap_or(0);
    println!(
        "{moved} of {} channels apart, at most {most} step(s); {} by more than one",
        steps.len(),
        steps.iter().filter(|&&s| s > 1).count()
    );
    Ok(())
}
