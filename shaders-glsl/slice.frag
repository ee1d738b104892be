#version 450
// The slice pass: the slice's colour into G-buffer 0 offset by SLICE_GREY
// (never darker than a fiber's grey), with its linear depth; no direction
// and the level SLICE_LEVEL into G-buffer 1. No data: nothing drawn.

#include "slices.glsl"

layout(location = 0) in vec2 texCoord;
layout(location = 1) in float linearDepth;

layout(location = 0) out vec4 fragData0;
layout(location = 1) out vec4 fragData1;

void main(void)
{
    vec4 texel = texture(sliceTexture, texCoord);
    if (texel.a < 0.5)
        discard;
    fragData0 = vec4(SLICE_GREY + texel.rgb / texel.a, linearDepth);
    fragData1 = vec4(0.0, 0.0, gl_FragCoord.z, SLICE_LEVEL);
}
