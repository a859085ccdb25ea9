use super::Gl;
use crate::error::{Error, Result};
use glow::HasContext;

/// An owned uniform buffer (`layout(std140) uniform Block { ... }` in GLSL), written whole by
/// the CPU before the draws that read it.
pub struct UniformBuffer {
    gl: Gl,
    raw: glow::Buffer,
    size: usize,
}

impl UniformBuffer {
    /// Allocates `size` bytes.
    pub fn new(gl: &Gl, size: usize) -> Result<Self> {
        // SAFETY: object creation and allocation on the current context.
        unsafe {
            let raw = gl.create_buffer().map_err(Error::Gl)?;
            gl.bind_buffer(glow::UNIFORM_BUFFER, Some(raw));
            gl.buffer_data_size(glow::UNIFORM_BUFFER, size as i32, glow::DYNAMIC_DRAW);
            gl.bind_buffer(glow::UNIFORM_BUFFER, None);
            Ok(UniformBuffer {
                gl: gl.clone(),
                raw,
                size,
            })
        }
    }

    /// Writes `data` at the start of the buffer (at most its size).
    pub fn write(&self, data: &[u8]) {
        let n = data.len().min(self.size);
        // SAFETY: an upload of a slice that outlives the call, within the buffer's size.
        unsafe {
            self.gl.bind_buffer(glow::UNIFORM_BUFFER, Some(self.raw));
            self.gl
                .buffer_sub_data_u8_slice(glow::UNIFORM_BUFFER, 0, &data[..n]);
            self.gl.bind_buffer(glow::UNIFORM_BUFFER, None);
        }
    }

    /// Binds the buffer to uniform binding point `binding`.
    pub fn bind(&self, binding: u32) {
        // SAFETY: binding an object we own.
        unsafe {
            self.gl
                .bind_buffer_base(glow::UNIFORM_BUFFER, binding, Some(self.raw))
        }
    }
}

impl Drop for UniformBuffer {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_buffer(self.raw) }
    }
}
