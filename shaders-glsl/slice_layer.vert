#version 450
// The slice layer pass of see-through slices (src/passes/slices.rs): a
// slice's rectangle from its push constants.

#include "slices.glsl"
#include "slice_rectangle.glsl"

layout(location = 0) out vec2 texCoord;

void main(void)
{
    gl_Position = modelViewProjection * vec4(sliceCorner(texCoord), 1.0);
}
