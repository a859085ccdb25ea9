#version 330 core
// fullscreen.vert — one triangle that covers the viewport, made from gl_VertexID alone.
// Used by the ambient, lighting and tone-mapping passes.

void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); // (0,0) (2,0) (0,2)
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
