#version 450
// For the tests: writes the vertices tube.glsl makes, so that they can be
// compared with src/fibers/tubes.rs. One invocation per vertex slot:
// `stride` slots per fiber, 4 per point, then the end cap's 4.

#include "tube_probe.glsl"
#include "tube.glsl"

layout(local_size_x = 64) in;

void main(void)
{
    uint fiber = gl_GlobalInvocationID.x / stride;
    uint k = gl_GlobalInvocationID.x % stride;
    if (fiber >= fiberCount)
        return;
    uint count = fibers[fiber].count;
    if (k >= 4u * count + 4u)
        return;
    uint index = k < 4u * count ? k : TUBE_END_CAP + (k - 4u * count);
    TubeVertex v = tubeVertex(fiber, index, tubeRadius);
    probe[fiber * stride + k] = ProbeVertex(vec4(v.position, 1.0), vec4(v.direction, 0.0));
}
