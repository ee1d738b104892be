#version 450
// Pass 2 as a compute shader (--post compute), per level or fused
// (neighbourhood_pass.glsl): each workgroup loads its tile of both
// G-buffers and SSAO's occluders, plus an apron of kernelSize pixels, into
// shared memory once.

// depthTex, directionTex, occluderTex, neighbourhoodOut, the push
// constants, the workgroup size (16x16, or 8x8 where the device takes no
// more: src/gpu/limits.rs), TILE (its side) and APRON (the largest
// kernelSize, 7x7).
#include "neighbourhood_compute.glsl"

const int SIDE = TILE + 2 * APRON;
// The tiles of the largest workgroups (16x16) fit (a fixed size: arrays
// sized by a specialisation constant cannot be reflected).
const int MOST = (16 + 2 * APRON) * (16 + 2 * APRON);
shared vec2 sharedDirection[MOST];
shared float sharedWindowDepth[MOST]; // G-buffer 1 .z
shared float sharedLevel[MOST];       // G-buffer 1 .w
shared float sharedDepth[MOST];       // G-buffer 0 .w, linear depth
shared float sharedOccluder[MOST];

#include "neighbourhood_pass.glsl"

// This invocation's pixel in the tile.
ivec2 local;

Pixel neighbour(int i, int j)
{
    int at = (local.y + j) * SIDE + local.x + i;
    return Pixel(sharedDirection[at], sharedWindowDepth[at], sharedLevel[at], sharedDepth[at], sharedOccluder[at]);
}

void main(void)
{
    ivec2 size = ivec2(screenWidth, screenHeight);
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * TILE - APRON;
    for (int i = int(gl_LocalInvocationIndex); i < SIDE * SIDE; i += TILE * TILE) {
        // Clamped to the edge, as the fragment version's sampler is.
        ivec2 p = clamp(origin + ivec2(i % SIDE, i / SIDE), ivec2(0), size - 1);
        vec4 d = texelFetch(directionTex, p, 0);
        sharedDirection[i] = d.xy;
        sharedWindowDepth[i] = d.z;
        sharedLevel[i] = d.w;
        vec4 g0 = texelFetch(depthTex, p, 0);
        sharedDepth[i] = g0.w;
        vec4 occluder = thesisOccluders() ? texelFetch(occluderTex, p, 0) : g0;
        sharedOccluder[i] = occluder.r >= SLICE_GREY ? 1.0 : occluder.w;
    }
    barrier();

    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= size.x || pixel.y >= size.y)
        return;
    local = ivec2(gl_LocalInvocationID.xy) + APRON;
    imageStore(neighbourhoodOut, pixel, neighbourhood());
}
