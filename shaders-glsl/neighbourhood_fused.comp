#version 450
// Pass 2 of the fused mode as a compute shader (--mode fused --post
// compute): neighbourhood_fused.frag's computation on a shared-memory tile
// with its apron, as neighbourhood.comp.

// 16x16, or 8x8 where the device takes no more (src/gpu/limits.rs).
layout(local_size_x_id = 1, local_size_y_id = 2) in;

// depthTex, directionTex, neighbourhoodOut and the push constants.
#include "neighbourhood_compute.glsl"

// The workgroup's side, as local_size (ids 1 and 2) is.
layout(constant_id = 3) const int TILE = 16;
const int APRON = 3; // the largest kernelSize (7x7)
const int SIDE = TILE + 2 * APRON;
// The tiles of the largest workgroups (16x16) fit (a fixed size: arrays
// sized by a specialisation constant cannot be reflected).
const int MOST = (16 + 2 * APRON) * (16 + 2 * APRON);
shared vec2 sharedDirection[MOST];
shared float sharedDepth[MOST];      // G-buffer 0 .w, linear depth
shared float sharedWindowDepth[MOST]; // G-buffer 1 .z
shared float sharedLevel[MOST];       // G-buffer 1 .w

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
        sharedDepth[i] = texelFetch(depthTex, p, 0).w;
        sharedLevel[i] = d.w;
    }
    barrier();

    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= size.x || pixel.y >= size.y)
        return;
    ivec2 local = ivec2(gl_LocalInvocationID.xy) + APRON;
    int centre = local.y * SIDE + local.x;
    vec2 currentDirection = sharedDirection[centre];
    float currentDepth = sharedDepth[centre];
    float currentLevel = sharedLevel[centre];
    float outlineLevel = -1.0;

    vec2 auxDirection = currentDirection;
    float outlineDepth = 1.0;
    float ao = 0.0;
    int numSum = (kernelSize*2)+1;
    numSum = (numSum*numSum)-1;
    // Beyond the thesis: a background pixel can only become outline (the
    // sweep discards it otherwise and reads nothing else of it), so it
    // looks at the outline's radius alone; its direction and AO are unused.
    int reach = currentDepth >= 1.0 ? min(outlineSize, kernelSize) : kernelSize;
    for (int i = -reach; i <= reach; i++) {
        for (int j = -reach; j <= reach; j++) {
            int at = (local.y + j) * SIDE + local.x + i;
            float auxDepth = sharedDepth[at];
            vec2 direction2 = sharedDirection[at];
            if (sharedLevel[at] == currentLevel && abs(currentDepth - auxDepth) < depthThreshold)
                auxDirection += alignDirections == 1 && dot(direction2, currentDirection) < 0.0
                    ? -direction2 : direction2;
            float jump = currentDepth - auxDepth;
            bool otherLevel = sharedLevel[at] != currentLevel;
            // A slice makes no outline of its own.
            if (length(vec2(i, j)) <= float(outlineSize) && sharedLevel[at] != SLICE_LEVEL
                && (jump > outlineDepthThreshold || (levelOutlines == 1 && otherLevel && jump > 0.0))
                && sharedWindowDepth[at] < outlineDepth) {
                outlineDepth = sharedWindowDepth[at];
                outlineLevel = sharedLevel[at];
            }
            if (i != 0 || j != 0) {
                // A slice occludes nothing (a slanted plane would darken itself).
                float diff = sharedLevel[at] == SLICE_LEVEL ? 0.0 : max(currentDepth - auxDepth, 0.0);
                diff = diff - ssaoDepthThreshold;
                if (diff >= 0.0) {
                    if (diff <= ssaoMinDepthDistance)
                        ao += (ssaoMinDepthDistance - diff) / ssaoMinDepthDistance;
                    else {
                        diff -= ssaoMinDepthDistance;
                        ao += 1.0 - ((ssaoMaxDepthDistance - min(diff, ssaoMaxDepthDistance)) / ssaoMaxDepthDistance);
                    }
                } else
                    ao += 1.0;
            }
        }
    }
    auxDirection = dot(auxDirection, auxDirection) > 0.0 ? normalize(auxDirection) : vec2(0.0);
    ao = pow(ao / float(numSum), 3.0);
    vec4 result = outlineDepth < 1.0 ? vec4(outlineLevel, 0.0, -outlineDepth, ao)
                                     : vec4(auxDirection, sharedWindowDepth[centre], ao);
    imageStore(neighbourhoodOut, pixel, result);
}
