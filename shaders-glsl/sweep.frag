#version 450
// Pass 3 as a fragment shader, per level or (compiled with FUSED) for
// every level at once (sweep_pass.glsl).

// colorTex (G-buffer 0), directionTex (pass 2's output), with FUSED
// levelTex (G-buffer 1, level in w), and the push constants, named as in
// the thesis (with FUSED, every level's colour).
#ifdef FUSED
#include "sweep_fused.glsl"
#else
#include "sweep.glsl"
#endif
#include "sweep_pencil.glsl"
#include "slice_sweep.glsl"
#include "sweep_levels.glsl"

layout(location = 0) out vec4 fragColor;

void pixelAt(vec2 fragCoord, ivec2 pixel, out vec4 texel, out vec4 dir, out float level)
{
    vec2 coord = vec2(fragCoord.x/screenWidth
        ,fragCoord.y/screenHeight);
    texel = texture(colorTex,coord);
    dir = texture(directionTex,coord);
    level = BY_LEVEL ? texture(LEVELS, coord).w : 0.0;
}

vec4 sampleAt(vec2 fragCoord, vec2 dir, int i, out float level)
{
    float auxI = float(i);
    vec2 auxCoord = vec2((fragCoord.x+(dir.x
        *auxI*sweepStep))/screenWidth,(fragCoord.y+
        (dir.y*auxI*sweepStep))/screenHeight);
    level = BY_LEVEL ? texture(LEVELS, auxCoord).w : 0.0;
    return texture(colorTex,auxCoord);
}

#include "sweep_pass.glsl"

void main(void)
{
    vec4 color;
    float depth;
    if(!sweep(ivec2(gl_FragCoord.xy), color, depth))
        discard;
    fragColor = color;
    gl_FragDepth = depth;
}
