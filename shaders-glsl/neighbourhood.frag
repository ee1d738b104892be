#version 450
// Pass 2 as a fragment shader, per level or fused (neighbourhood_pass.glsl).

// depthTex (G-buffer 0), directionTex (G-buffer 1), occluderTex (SSAO's
// occluders: G-buffer 0, the thesis, or a depth pre-pass over every level,
// --ssao global; not read in fused mode, whose G-buffer holds every level)
// and the push constants, named as in the thesis.
#include "neighbourhood.glsl"

layout(location = 0) out vec4 fragColor;

#include "neighbourhood_pass.glsl"

Pixel neighbour(int i, int j)
{
    vec2 auxCoord = vec2((gl_FragCoord.x+
        float(i))/screenWidth,(gl_FragCoord.y+
        float(j))/screenHeight);
    vec4 auxDepth = texture(depthTex, auxCoord);
    vec4 direction2 = texture(directionTex
        ,auxCoord);
    vec4 occluder = thesisOccluders() ? texture(occluderTex, auxCoord) : auxDepth;
    return Pixel(direction2.xy, direction2.z, direction2.w, auxDepth.w, occluder.r >= SLICE_GREY ? 1.0 : occluder.w);
}

void main(void)
{
    fragColor = neighbourhood();
}
