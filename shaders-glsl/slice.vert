#version 450
// The slice pass (src/passes/slices.rs): a slice's rectangle from its push
// constants, with the linear depth of pass 1 (thesis 5.8).

#include "slices.glsl"
#include "slice_rectangle.glsl"

layout(location = 0) out vec2 texCoord;
layout(location = 1) out float linearDepth;

void main(void)
{
    vec3 position = sliceCorner(texCoord);
    vec4 eye = modelView * vec4(position, 1.0);
    linearDepth = (-eye.z - zNear) / (zFar - zNear);
    gl_Position = modelViewProjection * vec4(position, 1.0);
}
