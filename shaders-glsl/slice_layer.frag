#version 450
// See-through slices (src/passes/slices.rs), beyond the thesis: the
// nearest slice's colour and window depth into the slice layer, drawn
// after the fibers' passes. No data: nothing drawn.

#include "slices.glsl"

layout(location = 0) in vec2 texCoord;

layout(location = 0) out vec4 layer;

void main(void)
{
    vec4 texel = texture(sliceTexture, texCoord);
    if (texel.a < 0.5)
        discard;
    layer = vec4(texel.rgb / texel.a, gl_FragCoord.z);
}
