//! Thin, safe RAII wrappers over the OpenGL objects the passes use.
//!
//! Each wrapper holds a clone of the shared [`Gl`] handle and deletes its object in `Drop`, so a
//! pass that owns its program and targets frees them when it goes. The `unsafe` of glow stays in
//! this module (and the EGL context in `platform`): the passes above it call safe methods only,
//! which a test (`tests/layout.rs`) checks.

mod buffer;
mod framebuffer;
mod mesh;
mod mips;
mod multisample;
mod program;
mod state;
mod texture;

pub use buffer::UniformBuffer;
pub use framebuffer::{Clear, Framebuffer};
pub use mesh::{FullscreenTriangle, GpuMesh, Vertices};
pub use mips::{half_level, half_level_u8};
pub use multisample::{Multisampled, Renderbuffer};
pub use program::{Program, Sampler, ShaderSource, Uniform};
pub use state::{Blend, Cull, DepthTest, DrawState, FrontFace, StencilTest};
pub use texture::{Texture, TextureDesc};

use crate::error::{Error, Result};
use std::rc::Rc;

/// The shared OpenGL function table. One per context; everything made from it must be dropped
/// while that context is current.
pub type Gl = Rc<glow::Context>;

/// Turns the first pending `glGetError` into an [`Error::Gl`] naming `what` was being done.
pub fn check_error(gl: &glow::Context, what: &str) -> Result<()> {
    use glow::HasContext;
    // SAFETY: glGetError has no preconditions on a current context.
    let code = unsafe { gl.get_error() };
    if code == glow::NO_ERROR {
        return Ok(());
    }
    let name = match code {
        glow::INVALID_ENUM => "GL_INVALID_ENUM",
        glow::INVALID_VALUE => "GL_INVALID_VALUE",
        glow::INVALID_OPERATION => "GL_INVALID_OPERATION",
        glow::INVALID_FRAMEBUFFER_OPERATION => "GL_INVALID_FRAMEBUFFER_OPERATION",
        glow::OUT_OF_MEMORY => "GL_OUT_OF_MEMORY (the device could not allocate it)",
        _ => "unknown GL error",
    };
    // Drain the rest so the next check starts clean.
    // SAFETY: as above.
    while unsafe { gl.get_error() } != glow::NO_ERROR {}
    Err(Error::Gl(format!("{name} (0x{code:04x}) while {what}")))
}

/// Waits until the GPU has finished every command sent so far (`glFinish`): how the bench
/// times passes (llvmpipe's timer queries are wrong).
pub fn finish(gl: &glow::Context) {
    use glow::HasContext;
    // SAFETY: glFinish has no preconditions.
    unsafe { gl.finish() }
}

/// The names GL would hand out next for a texture, a framebuffer and a buffer (made and deleted
/// here): if GL objects leak, these grow. (Mesa does not reuse a deleted name at once, so the
/// probe itself moves them by one.)
pub fn next_names(gl: &glow::Context) -> (u32, u32, u32) {
    use glow::HasContext;
    // SAFETY: objects made and deleted at once on the current context.
    unsafe {
        let (t, f, b) = (
            gl.create_texture(),
            gl.create_framebuffer(),
            gl.create_buffer(),
        );
        let names = (
            t.as_ref().map_or(0, |t| t.0.get()),
            f.as_ref().map_or(0, |f| f.0.get()),
            b.as_ref().map_or(0, |b| b.0.get()),
        );
        if let Ok(t) = t {
            gl.delete_texture(t);
        }
        if let Ok(f) = f {
            gl.delete_framebuffer(f);
        }
        if let Ok(b) = b {
            gl.delete_buffer(b);
        }
        names
    }
}

/// How many textures, framebuffers, buffers and programs exist now: every name below the next
/// one GL would hand out for each kind is asked about (`glIs*`). A leak makes this grow; names
/// alone grow whenever objects are remade (a resize), since Mesa does not reuse them at once.
pub fn live_objects(gl: &glow::Context) -> usize {
    use glow::HasContext;
    use std::num::NonZeroU32;
    let (t, f, b) = next_names(gl);
    // SAFETY: a program made and deleted at once, and queries of names on the current
    // context; none is used otherwise.
    unsafe {
        let p = gl.create_program().map_or(0, |p| {
            let n = p.0.get();
            gl.delete_program(p);
            n
        });
        let names = |top: u32| (1..top.saturating_add(16)).filter_map(NonZeroU32::new);
        names(t)
            .filter(|&n| gl.is_texture(glow::NativeTexture(n)))
            .count()
            + names(f)
                .filter(|&n| gl.is_framebuffer(glow::NativeFramebuffer(n)))
                .count()
            + names(b)
                .filter(|&n| gl.is_buffer(glow::NativeBuffer(n)))
                .count()
            + names(p)
                .filter(|&n| gl.is_program(glow::NativeProgram(n)))
                .count()
    }
}

/// Gives the heap's freed memory back to the system (glibc's `malloc_trim`): after a shader
/// reload the old programs' compiled code is freed, but glibc keeps the pages, and a long
/// viewer session that reloads grows by each set. No-op elsewhere.
pub fn release_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only walks and trims the allocator's own free lists.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// Resident memory of this process in KiB (from /proc; 0 where there is none).
pub fn resident_kib() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<u64>().ok())
        .map_or(0, |pages| pages * 4)
}

/// Describes the current context: `GL_VERSION` and `GL_RENDERER`.
pub fn describe(gl: &glow::Context) -> (String, String) {
    use glow::HasContext;
    // SAFETY: glGetString with valid enums.
    unsafe {
        (
            gl.get_parameter_string(glow::VERSION),
            gl.get_parameter_string(glow::RENDERER),
        )
    }
}

/// Rows reversed. Image files and `image` buffers store the top row first; GL textures and
/// `glReadPixels` start at the bottom (t = 0, which is where OBJ's v = 0 is).
pub(crate) fn flip_rows<T: Copy>(data: &[T], row: usize) -> Vec<T> {
    // Row by row (a copy each), not element by element: at 256² that was 4 M instructions of
    // a ~60 M frame (docs/performance.md, "The viewer look's background, resolved").
    let mut flipped = Vec::with_capacity(data.len());
    for r in data.chunks_exact(row).rev() {
        flipped.extend_from_slice(r);
    }
    flipped
}

#[cfg(test)]
mod tests {
    #[test]
    fn flip_rows_reverses_whole_rows() {
        let data = [1, 2, 3, 4, 5, 6];
        assert_eq!(super::flip_rows(&data, 2), [5, 6, 3, 4, 1, 2]);
        assert_eq!(super::flip_rows(&data, 3), [4, 5, 6, 1, 2, 3]);
        assert_eq!(super::flip_rows(&data, 6), data);
    }
}
