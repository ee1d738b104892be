// A slice's rectangle from its push constants (src/passes/slices.rs): the
// corner of vertex gl_VertexIndex of its two triangles, in world
// millimetres, and its texture coordinate. Included after slices.glsl.

const vec2 CORNERS[6] = vec2[](vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0),
                               vec2(0.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0));

vec3 sliceCorner(out vec2 st)
{
    st = CORNERS[gl_VertexIndex];
    return origin.xyz + st.x * u.xyz + st.y * v.xyz;
}
