#version 450
// The slice pass (src/passes/slices.rs): a slice's rectangle from its push
// constants, with the linear depth of pass 1 (thesis 5.8).

#include "slices.glsl"

layout(location = 0) out vec2 texCoord;
layout(location = 1) out float linearDepth;

const vec2 CORNERS[6] = vec2[](vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0),
                               vec2(0.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0));

void main(void)
{
    vec2 st = CORNERS[gl_VertexIndex];
    vec3 position = origin.xyz + st.x * u.xyz + st.y * v.xyz;
    vec4 eye = modelView * vec4(position, 1.0);
    linearDepth = (-eye.z - zNear) / (zFar - zNear);
    texCoord = st;
    gl_Position = modelViewProjection * vec4(position, 1.0);
}
