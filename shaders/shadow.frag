#version 330 core
// shadow.frag — nothing to compute: the depth test writes the depth of the back faces
// (front faces are culled, which keeps lit surfaces clear of shadow acne; paper, §5).
// Alpha-tested (glTF MASK) texels are cut away here as in the G-buffer pass, so their holes
// let light through.

in vec2 v_uv;

#include "coverage.glsl"

void main() {
    cut_by_coverage(v_uv, 1.0);
}
