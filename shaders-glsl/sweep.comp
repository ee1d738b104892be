#version 450
// Pass 3 as a compute shader (--post compute), per level or (compiled with
// FUSED) for every level at once (sweep_pass.glsl). The sweep's samples
// lie along a direction, up to kernelSize * sweepStep pixels away, so they
// are fetched directly rather than from a tile. The depth test of the
// fragment version becomes a compare with a depth image that this pass
// owns (one invocation per pixel: no races).


// colorTex, directionTex, with FUSED levelTex, finalColor, finalDepth, the
// push constants and the workgroup size (16x16, or 8x8 where the device
// takes no more: src/gpu/limits.rs).
#ifdef FUSED
#include "sweep_fused_compute.glsl"
#else
#include "sweep_compute.glsl"
#endif
#include "sweep_pencil.glsl"
#include "slice_sweep.glsl"
#include "sweep_levels.glsl"

void pixelAt(vec2 fragCoord, ivec2 pixel, out vec4 texel, out vec4 dir, out float level)
{
    texel = texelFetch(colorTex, pixel, 0);
    dir = texelFetch(directionTex, pixel, 0);
    level = BY_LEVEL ? texelFetch(LEVELS, pixel, 0).w : 0.0;
}

vec4 sampleAt(vec2 fragCoord, vec2 dir, int i, out float level)
{
    ivec2 size = ivec2(screenWidth, screenHeight);
    float auxI = float(i) * sweepStep;
    // floor() of the position, as the fragment version's nearest sampler.
    vec2 at = (fragCoord + dir * auxI) / vec2(screenWidth, screenHeight);
    ivec2 p = clamp(ivec2(floor(at * vec2(screenWidth, screenHeight))), ivec2(0), size - 1);
    level = BY_LEVEL ? texelFetch(LEVELS, p, 0).w : 0.0;
    return texelFetch(colorTex, p, 0);
}

#include "sweep_pass.glsl"

void main(void)
{
    ivec2 size = ivec2(screenWidth, screenHeight);
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= size.x || pixel.y >= size.y)
        return;
    vec4 color;
    float depth;
    if (sweep(pixel, color, depth) && depth < imageLoad(finalDepth, pixel).r) {
        imageStore(finalColor, pixel, color);
        imageStore(finalDepth, pixel, vec4(depth));
    }
}
