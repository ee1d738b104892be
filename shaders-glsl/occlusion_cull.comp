#version 450
// Occlusion culling, second half (src/frame/occlusion.rs): each span of
// the depth slab drawn next is kept, as an instance of its draw, unless
// slabs nearer the eye are drawn already and, for each box of a chunk of
// its segments, every tile the box covers holds something nearer than
// the box's nearest point. Its tube lies within the boxes (its points'
// widened by `reach` radii), so no fragment of a span left out would have
// passed the depth test (LESS).
// One invocation a span; depthTex is not read here (before the first slab
// it is still the pass's attachment).

#include "occlusion.glsl"

layout(local_size_x = 64) in;

// The most tiles a bound may cover and still be tested (more: kept).
const uint MOST_TILES = 4096u;

// The draw of span `span`: the last of first_draw.. whose first instance is at or before it.
uint drawOf(uint span)
{
    uint lo = firstDraw, hi = firstDraw + drawCount;
    while (hi - lo > 1u) {
        uint mid = (lo + hi) / 2u;
        if (draws[mid].firstInstance <= span)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

// Whether the box (world centre, half its sides) is behind every tile it covers.
bool hidden(vec3 centre, vec3 extent)
{
    // Its corners on screen, and the depth of the nearest.
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    float depth = 1.0;
    for (int c = 0; c < 8; c++) {
        vec3 corner = centre + extent * vec3((c & 1) == 0 ? -1.0 : 1.0, (c & 2) == 0 ? -1.0 : 1.0,
                                           (c & 4) == 0 ? -1.0 : 1.0);
        // Across the near plane: kept.
        if (-(modelView * vec4(corner, 1.0)).z <= zNear)
            return false;
        vec4 clip = modelViewProjection * vec4(corner, 1.0);
        lo = min(lo, clip.xy / clip.w);
        hi = max(hi, clip.xy / clip.w);
        depth = min(depth, clip.z / clip.w);
    }
    // Off screen: nothing of it is drawn.
    if (any(greaterThan(lo, vec2(1.0))) || any(lessThan(hi, vec2(-1.0))))
        return true;
    vec2 tileCount = vec2(tilesWide, tilesHigh);
    vec2 pixels = vec2(width, height) / float(OCCLUSION_TILE);
    uvec2 first = uvec2(clamp(floor((lo * 0.5 + 0.5) * pixels), vec2(0.0), tileCount - 1.0));
    uvec2 last = uvec2(clamp(floor((hi * 0.5 + 0.5) * pixels), vec2(0.0), tileCount - 1.0));
    if ((last.x - first.x + 1u) * (last.y - first.y + 1u) > MOST_TILES)
        return false;
    for (uint y = first.y; y <= last.y; y++)
        for (uint x = first.x; x <= last.x; x++)
            if (tiles[y * tilesWide + x].depth >= depth)
                return false;
    return true;
}

void main(void)
{
    uint span = firstSpan + gl_GlobalInvocationID.x;
    if (gl_GlobalInvocationID.x >= spanCount)
        return;
    ChunkRange range = spanChunks[span];
    // The span's slab: by the mean distance of its chunks (by its nearest
    // point, the long fibers would put most of them in the first slab,
    // where nothing is tested).
    float distance = 0.0;
    for (uint c = range.first; c < range.first + range.count; c++)
        distance -= (modelView * vec4(chunks[c].centre.xyz, 1.0)).z;
    distance /= float(range.count);
    if (!(distance >= nearest && distance < farthest))
        return;
    if (tested != 0u) {
        bool seen = false;
        for (uint c = range.first; c < range.first + range.count && !seen; c++)
            seen = !hidden(chunks[c].centre.xyz, 1.01 * (chunks[c].extent.xyz + reach * tubeRadius));
        if (!seen)
            return;
    }
    uint draw = drawOf(span);
    uint instance = atomicAdd(culledDraws[draw].instanceCount, 1u);
    culledFibers[draws[draw].firstInstance + instance] = fibers[span];
}
