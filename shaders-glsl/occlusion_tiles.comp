#version 450
// Occlusion culling, first half (src/frame/occlusion.rs): the largest
// window depth of each OCCLUSION_TILE x OCCLUSION_TILE tile of what the
// geometry pass has drawn so far (1 where a pixel has nothing), one
// invocation a tile.

#include "occlusion.glsl"

layout(local_size_x = 64) in;

void main(void)
{
    uint tile = gl_GlobalInvocationID.x;
    if (tile >= tilesWide * tilesHigh)
        return;
    ivec2 size = textureSize(depthTex, 0);
    ivec2 origin = ivec2(tile % tilesWide, tile / tilesWide) * int(OCCLUSION_TILE);
    ivec2 end = min(origin + int(OCCLUSION_TILE), size);
    float deepest = 0.0;
    for (int y = origin.y; y < end.y; y++)
        for (int x = origin.x; x < end.x; x++)
            deepest = max(deepest, texelFetch(depthTex, ivec2(x, y), 0).r);
    tiles[tile].depth = deepest;
}
