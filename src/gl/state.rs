use glow::HasContext;

/// Additive or no blending.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    /// Overwrite the target.
    Replace,
    /// `dst = src * ONE + dst * ONE`: how each light's pass adds into the luminance buffer.
    Additive,
}

/// What the stencil test does in a draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StencilTest {
    /// No stencil test, stencil untouched.
    Off,
    /// Always pass, and write `ref` where the depth test passes (the G-buffer pass tags each
    /// pixel with its object's index).
    Write(u8),
    /// Pass only where the stencil equals `ref`; the stencil is not changed. Fragments that fail
    /// are rejected before the fragment shader runs.
    Equal(u8),
    /// Pass wherever any object was drawn (stencil ≠ 0).
    Covered,
}

/// All the fixed-function state a draw depends on, as a plain value: each draw says what it
/// needs instead of relying on what the previous draw left behind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawState {
    /// Depth test function (`glow::LEQUAL`, ...), or `None` for no depth test.
    pub depth_test: Option<u32>,
    /// Whether depth is written.
    pub depth_write: bool,
    /// Face to cull (`glow::BACK`, `glow::FRONT`), or `None`.
    pub cull: Option<u32>,
    /// Blending.
    pub blend: Blend,
    /// Stencil.
    pub stencil: StencilTest,
    /// Scissor rectangle `[x, y, width, height]`, or `None` for the whole target.
    pub scissor: Option<[i32; 4]>,
}

impl Default for DrawState {
    fn default() -> Self {
        DrawState {
            depth_test: None,
            depth_write: false,
            cull: None,
            blend: Blend::Replace,
            stencil: StencilTest::Off,
            scissor: None,
        }
    }
}

impl DrawState {
    /// Sets the GL state to this value.
    pub fn apply(&self, gl: &glow::Context) {
        // SAFETY: fixed-function state setters with valid enums.
        unsafe {
            match self.depth_test {
                Some(func) => {
                    gl.enable(glow::DEPTH_TEST);
                    gl.depth_func(func);
                }
                None => gl.disable(glow::DEPTH_TEST),
            }
            gl.depth_mask(self.depth_write);
            match self.cull {
                Some(face) => {
                    gl.enable(glow::CULL_FACE);
                    gl.cull_face(face);
                }
                None => gl.disable(glow::CULL_FACE),
            }
            match self.blend {
                Blend::Replace => gl.disable(glow::BLEND),
                Blend::Additive => {
                    gl.enable(glow::BLEND);
                    gl.blend_equation(glow::FUNC_ADD);
                    gl.blend_func(glow::ONE, glow::ONE);
                }
            }
            match self.scissor {
                Some([x, y, w, h]) => {
                    gl.enable(glow::SCISSOR_TEST);
                    gl.scissor(x, y, w, h);
                }
                None => gl.disable(glow::SCISSOR_TEST),
            }
            match self.stencil {
                StencilTest::Off => gl.disable(glow::STENCIL_TEST),
                StencilTest::Write(r) => {
                    gl.enable(glow::STENCIL_TEST);
                    gl.stencil_func(glow::ALWAYS, r as i32, 0xff);
                    gl.stencil_op(glow::KEEP, glow::KEEP, glow::REPLACE);
                    gl.stencil_mask(0xff);
                }
                StencilTest::Covered => {
                    gl.enable(glow::STENCIL_TEST);
                    gl.stencil_func(glow::NOTEQUAL, 0, 0xff);
                    gl.stencil_op(glow::KEEP, glow::KEEP, glow::KEEP);
                    gl.stencil_mask(0x00);
                }
                StencilTest::Equal(r) => {
                    gl.enable(glow::STENCIL_TEST);
                    gl.stencil_func(glow::EQUAL, r as i32, 0xff);
                    gl.stencil_op(glow::KEEP, glow::KEEP, glow::KEEP);
                    gl.stencil_mask(0x00);
                }
            }
        }
    }
}

/// Makes the next clear reach every pixel and every buffer, whatever the previous draw left:
/// no scissor, all colour, depth and stencil bits writable. (glClear obeys the scissor and
/// the write masks.)
pub fn prepare_clear(gl: &glow::Context) {
    // SAFETY: fixed-function state setters with valid enums.
    unsafe {
        gl.disable(glow::SCISSOR_TEST);
        gl.color_mask(true, true, true, true);
        gl.depth_mask(true);
        gl.stencil_mask(0xff);
    }
}
