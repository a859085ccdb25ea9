use super::Gl;
use crate::error::{Error, Result};
use glow::HasContext;

/// A mesh's vertex attributes and triangle indices, as the CPU holds them (one entry per vertex
/// in each attribute slice; three indices per triangle).
#[derive(Clone, Copy, Debug)]
pub struct Vertices<'a> {
    /// Positions.
    pub positions: &'a [[f32; 3]],
    /// Unit normals.
    pub normals: &'a [[f32; 3]],
    /// Texture coordinates.
    pub uvs: &'a [[f32; 2]],
    /// Tangents with handedness in w.
    pub tangents: &'a [[f32; 4]],
    /// Linear RGBA vertex colours, one per vertex, or empty (white).
    pub colors: &'a [[f32; 4]],
    /// Triangle indices.
    pub indices: &'a [u32],
}

/// A mesh on the GPU: one interleaved vertex buffer (position, normal, uv, tangent+sign),
/// one u32 index buffer, and the vertex array that describes them.
pub struct GpuMesh {
    gl: Gl,
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    ebo: glow::Buffer,
    index_count: i32,
    colors: bool,
}

/// Floats per vertex: position 3, normal 3, uv 2, tangent 4 (xyz + handedness); a mesh with
/// vertex colours has 4 more.
const FLOATS_PER_VERTEX: usize = 12;

impl GpuMesh {
    /// Uploads a mesh (`name` for messages). Attribute locations: 0 position, 1 normal, 2 uv,
    /// 3 tangent, 4 colour (white when the mesh has none).
    pub fn new(gl: &Gl, name: &std::path::Path, mesh: Vertices) -> Result<Self> {
        let n = mesh
            .positions
            .len()
            .min(mesh.normals.len())
            .min(mesh.uvs.len())
            .min(mesh.tangents.len());
        let colors = mesh.colors.len() >= n && n > 0;
        let floats = FLOATS_PER_VERTEX + 4 * colors as usize;
        let mut data: Vec<f32> = Vec::new();
        data.try_reserve_exact(n * floats)
            .map_err(|_| Error::mesh(name, "too large to upload: out of memory"))?;
        for i in 0..n {
            data.extend_from_slice(&mesh.positions[i]);
            data.extend_from_slice(&mesh.normals[i]);
            data.extend_from_slice(&mesh.uvs[i]);
            data.extend_from_slice(&mesh.tangents[i]);
            if colors {
                data.extend_from_slice(&mesh.colors[i]);
            }
        }
        // SAFETY: buffer creation and upload of slices that outlive the calls; the attribute
        // layout matches `data`.
        unsafe {
            let vao = gl.create_vertex_array().map_err(Error::Gl)?;
            let vbo = gl.create_buffer().map_err(Error::Gl)?;
            let ebo = gl.create_buffer().map_err(Error::Gl)?;
            let gpu = GpuMesh {
                gl: gl.clone(),
                vao,
                vbo,
                ebo,
                index_count: mesh.indices.len() as i32,
                colors,
            };
            gl.bind_vertex_array(Some(vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                bytemuck::cast_slice(&data),
                glow::STATIC_DRAW,
            );
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ebo));
            gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                bytemuck::cast_slice(mesh.indices),
                glow::STATIC_DRAW,
            );
            let stride = (floats * 4) as i32;
            let mut offset = 0;
            let attributes: &[(u32, i32)] = if colors {
                &[(0, 3), (1, 3), (2, 2), (3, 4), (4, 4)]
            } else {
                &[(0, 3), (1, 3), (2, 2), (3, 4)]
            };
            for &(loc, size) in attributes {
                gl.enable_vertex_attrib_array(loc);
                gl.vertex_attrib_pointer_f32(loc, size, glow::FLOAT, false, stride, offset);
                offset += size * 4;
            }
            gl.bind_vertex_array(None);
            super::check_error(gl, &format!("uploading mesh {}", name.display()))?;
            Ok(gpu)
        }
    }

    /// Whether the mesh carries vertex colours.
    pub fn has_colors(&self) -> bool {
        self.colors
    }

    /// Draws all triangles with the bound program and state.
    pub fn draw(&self) {
        // SAFETY: drawing from buffers we own with the layout set up in `new`.
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            if !self.colors {
                // A disabled array reads the current generic value: white, no tint.
                self.gl.vertex_attrib_4_f32(4, 1.0, 1.0, 1.0, 1.0);
            }
            self.gl
                .draw_elements(glow::TRIANGLES, self.index_count, glow::UNSIGNED_INT, 0);
            self.gl.bind_vertex_array(None);
        }
    }
}

impl Drop for GpuMesh {
    fn drop(&mut self) {
        // SAFETY: deleting objects we own, once.
        unsafe {
            self.gl.delete_vertex_array(self.vao);
            self.gl.delete_buffer(self.vbo);
            self.gl.delete_buffer(self.ebo);
        }
    }
}

/// A triangle that covers the viewport, generated from `gl_VertexID` in `fullscreen.vert`
/// (core profile needs a bound vertex array even with no attributes).
pub struct FullscreenTriangle {
    gl: Gl,
    vao: glow::VertexArray,
}

impl FullscreenTriangle {
    /// Makes the empty vertex array.
    pub fn new(gl: &Gl) -> Result<Self> {
        // SAFETY: object creation.
        let vao = unsafe { gl.create_vertex_array() }.map_err(Error::Gl)?;
        Ok(FullscreenTriangle {
            gl: gl.clone(),
            vao,
        })
    }

    /// Draws the triangle with the bound program and state.
    pub fn draw(&self) {
        // SAFETY: a 3-vertex draw with no attributes.
        unsafe {
            self.gl.bind_vertex_array(Some(self.vao));
            self.gl.draw_arrays(glow::TRIANGLES, 0, 3);
            self.gl.bind_vertex_array(None);
        }
    }
}

impl Drop for FullscreenTriangle {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_vertex_array(self.vao) }
    }
}
