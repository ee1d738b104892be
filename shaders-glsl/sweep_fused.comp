#version 450
// Pass 3 of the fused mode as a compute shader (--mode fused --post
// compute): sweep_fused.frag's computation, fetched as sweep.comp.
// The sweep's samples lie along a direction, up to kernelSize * sweepStep
// pixels away, so they are fetched directly rather than from a tile. The
// depth test of the fragment version becomes a compare with a depth image
// that this pass owns (one invocation per pixel: no races).

// 16x16, or 8x8 where the device takes no more (src/gpu/limits.rs).
layout(local_size_x_id = 1, local_size_y_id = 2) in;

// colorTex, directionTex, levelTex, finalColor, finalDepth and the push constants.
#include "sweep_fused_compute.glsl"
#include "sweep_pencil.glsl"
#include "slice_sweep.glsl"

void main(void)
{
    ivec2 size = ivec2(screenWidth, screenHeight);
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= size.x || pixel.y >= size.y)
        return;
    // A lone pixel is drawn as its front-most neighbour, a lone outline pixel
    // as its surface (sweep_pencil.glsl).
    ivec2 from = pencilDrawnAs(pixel, colorTex, levelTex, true, directionTex);
    vec2 fragCoord = vec2(from) + 0.5;
    vec4 currentTexel = texelFetch(colorTex, from, 0);
    vec4 currentDir = texelFetch(directionTex, from, 0);
    if (currentDir.z >= 0.0 && currentTexel.w >= 1.0)
        return;

    if (isSlice(currentTexel, currentDir)) {
        if (currentDir.z < imageLoad(finalDepth, pixel).r) {
            imageStore(finalColor, pixel, vec4(sliceColor(currentTexel, currentDir), 1.0));
            imageStore(finalDepth, pixel, vec4(currentDir.z));
        }
        return;
    }
    float level = texelFetch(levelTex, from, 0).w;
    if (currentDir.z < 0.0) {
        if (-currentDir.z < imageLoad(finalDepth, pixel).r) {
            imageStore(finalColor, pixel, vec4(outlineColor(levelColors[int(currentDir.x)].rgb), 1.0));
            imageStore(finalDepth, pixel, vec4(-currentDir.z));
        }
        return;
    }

    // The pencil style's runs and crossed pixels (sweep_pencil.glsl).
    vec4 color;
    float ao;
    bool steps = pencilSweep(fragCoord, currentTexel, currentDir, level, colorTex, levelTex, true, directionTex, runTex,
        color, ao);
    for (int i = -kernelSize; i <= kernelSize && steps; i++) {
        float auxI = float(i) * sweepStep;
        // floor() of the position, as the fragment version's nearest sampler.
        vec2 at = (fragCoord + currentDir.xy * auxI) / vec2(screenWidth, screenHeight);
        ivec2 p = clamp(ivec2(floor(at * vec2(screenWidth, screenHeight))), ivec2(0), size - 1);
        vec4 auxColor = texelFetch(colorTex, p, 0);
        auxColor.r = tapered(auxColor.r, i);
        if (texelFetch(levelTex, p, 0).w == level && (abs(currentTexel.w - auxColor.w) < depthThreshold)
            && auxColor.r < color.r)
            color = vec4(auxColor.r, auxColor.r, auxColor.r, 1.0);
    }
    if (color.r < 1.0)
        color = color * 0.5 + 0.5 * vec4(fiberColor(currentTexel, levelColors[int(level)].rgb), 1.0);
    else // Beyond the thesis: the pencil style's wash (0 keeps the tube white).
        color = mix(color, vec4(fiberColor(currentTexel, levelColors[int(level)].rgb), 1.0), wash);

    vec4 outColor = vec4(color.rgb * occlusion(ao), 1.0);
    float depth = currentDir.z;
    if (depth < imageLoad(finalDepth, pixel).r) {
        imageStore(finalColor, pixel, outColor);
        imageStore(finalDepth, pixel, vec4(depth));
    }
}
