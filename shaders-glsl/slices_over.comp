#version 450
// See-through slices (src/passes/slices.rs), beyond the thesis: where the
// nearest slice lies in front of what the sweeps drew (a fiber, an outline
// or the background), its colour mixed over it by the slice's opacity;
// fibers in front of every slice are left as they are.

// The bindings, the push constants and the workgroup size (16x16, or 8x8
// where the device takes no more: src/gpu/limits.rs).
#include "slices_over.glsl"

void main(void)
{
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(finalColor);
    if (pixel.x >= size.x || pixel.y >= size.y)
        return;
    vec4 slice = texelFetch(sliceLayer, pixel, 0);
    if (slice.w >= texelFetch(fiberDepth, pixel, 0).r)
        return;
    vec4 behind = imageLoad(finalColor, pixel);
    imageStore(finalColor, pixel, vec4(mix(behind.rgb, slice.rgb, opacity), 1.0));
}
