#version 450
// Pass 1 (thesis 5.8): a sided tube's fragment into the two G-buffers of
// Table 5.1 (tube_gbuffer.glsl), at the depth rasterised.

// rndTexture, and the level drawn (kept in G-buffer 1's w so that the
// fused mode can tell levels apart in one G-buffer).
#include "tubes.glsl"

layout(location = 0) in vec4 texCoord;
layout(location = 1) in vec2 direction;
layout(location = 2) in vec3 worldDirection;

// gl_FragData[0]: grey (rgb), linear depth (w).
layout(location = 0) out vec4 fragData0;
// gl_FragData[1]: screen-space direction (xy), window depth (z), level (w).
layout(location = 1) out vec4 fragData1;

#include "tube_gbuffer.glsl"

void main(void)
{
    writeGBuffers(texCoord, direction, worldDirection, gl_FragCoord.z);
}
