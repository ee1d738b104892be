#version 450
// The full-screen passes draw one triangle that covers the viewport
// (the thesis draws a quad with gl_Position = gl_Vertex).

void main(void)
{
    vec2 corner = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
