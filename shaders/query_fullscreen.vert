#version 460

// The full-screen triangle of the fragment-stage ray-query probe: vertices (-1,-1), (3,-1),
// (-1,3) cover the viewport once, so every pixel runs one fragment invocation.

void main() {
    vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
