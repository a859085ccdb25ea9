use glow::HasContext;

/// Additive or no blending.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    /// Overwrite the target.
    Replace,
    /// `dst = src * ONE + dst * ONE`: how each light's pass adds into the luminance buffer.
    Additive,
}

/// The depth test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthTest {
    /// No depth test (and no depth write, whatever `depth_write` says: GL writes depth only
    /// while testing).
    Off,
    /// Pass when nearer (the shadow pass).
    Less,
    /// Pass when nearer or equal (the G-buffer pass).
    LessEqual,
}

/// Which faces are culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// None: both sides are drawn.
    None,
    /// Front faces (counter-clockwise on screen).
    Front,
    /// Back faces.
    Back,
}

/// Which winding, on screen, is a front face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrontFace {
    /// Counter-clockwise (GL's default; meshes are wound so).
    Ccw,
    /// Clockwise: for an object whose transform mirrors it (a negative determinant turns its
    /// counter-clockwise triangles clockwise).
    Cw,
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
/// needs instead of relying on what the previous draw left behind. [`DrawState::apply`] sets
/// every field, every time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawState {
    /// Depth test.
    pub depth_test: DepthTest,
    /// Whether depth is written (only while the depth test is on).
    pub depth_write: bool,
    /// Faces culled.
    pub cull: Cull,
    /// Which winding is the front (for culling and `gl_FrontFacing`).
    pub front_face: FrontFace,
    /// Blending.
    pub blend: Blend,
    /// Stencil.
    pub stencil: StencilTest,
    /// Scissor rectangle `[x, y, width, height]`, or `None` for the whole target.
    pub scissor: Option<[i32; 4]>,
    /// `glPolygonOffset(factor, units)` on filled polygons (a shadow map's depth bias), or `None`.
    pub polygon_offset: Option<(f32, f32)>,
    /// Encode colour writes with the sRGB curve (`GL_FRAMEBUFFER_SRGB`; only sRGB targets are
    /// affected).
    pub srgb_write: bool,
    /// Whether colour is written.
    pub color_write: bool,
}

impl Default for DrawState {
    /// No tests, no blending, no culling, colour written: a fullscreen pass that overwrites.
    fn default() -> Self {
        DrawState {
            depth_test: DepthTest::Off,
            depth_write: false,
            cull: Cull::None,
            front_face: FrontFace::Ccw,
            blend: Blend::Replace,
            stencil: StencilTest::Off,
            scissor: None,
            polygon_offset: None,
            srgb_write: false,
            color_write: true,
        }
    }
}

fn toggle(gl: &glow::Context, cap: u32, on: bool) {
    // SAFETY: enabling or disabling a valid capability.
    unsafe {
        if on {
            gl.enable(cap)
        } else {
            gl.disable(cap)
        }
    }
}

impl DrawState {
    /// Sets the GL state to this value.
    pub fn apply(&self, gl: &glow::Context) {
        toggle(gl, glow::DEPTH_TEST, self.depth_test != DepthTest::Off);
        toggle(gl, glow::CULL_FACE, self.cull != Cull::None);
        toggle(gl, glow::BLEND, self.blend == Blend::Additive);
        toggle(gl, glow::SCISSOR_TEST, self.scissor.is_some());
        toggle(gl, glow::POLYGON_OFFSET_FILL, self.polygon_offset.is_some());
        toggle(gl, glow::FRAMEBUFFER_SRGB, self.srgb_write);
        toggle(gl, glow::STENCIL_TEST, self.stencil != StencilTest::Off);
        // SAFETY: fixed-function state setters with valid enums.
        unsafe {
            match self.depth_test {
                DepthTest::Off => {}
                DepthTest::Less => gl.depth_func(glow::LESS),
                DepthTest::LessEqual => gl.depth_func(glow::LEQUAL),
            }
            gl.depth_mask(self.depth_write);
            gl.front_face(match self.front_face {
                FrontFace::Ccw => glow::CCW,
                FrontFace::Cw => glow::CW,
            });
            match self.cull {
                Cull::None => {}
                Cull::Front => gl.cull_face(glow::FRONT),
                Cull::Back => gl.cull_face(glow::BACK),
            }
            if self.blend == Blend::Additive {
                gl.blend_equation(glow::FUNC_ADD);
                gl.blend_func(glow::ONE, glow::ONE);
            }
            if let Some([x, y, w, h]) = self.scissor {
                gl.scissor(x, y, w, h);
            }
            if let Some((factor, units)) = self.polygon_offset {
                gl.polygon_offset(factor, units);
            }
            let c = self.color_write;
            gl.color_mask(c, c, c, c);
            let (func, reference, op, mask) = match self.stencil {
                StencilTest::Off => (glow::ALWAYS, 0, glow::KEEP, 0x00),
                StencilTest::Write(r) => (glow::ALWAYS, r as i32, glow::REPLACE, 0xff),
                StencilTest::Covered => (glow::NOTEQUAL, 0, glow::KEEP, 0x00),
                StencilTest::Equal(r) => (glow::EQUAL, r as i32, glow::KEEP, 0x00),
            };
            gl.stencil_func(func, reference, 0xff);
            gl.stencil_op(glow::KEEP, glow::KEEP, op);
            gl.stencil_mask(mask);
        }
    }
}
