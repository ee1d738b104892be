// Pass 3's pencil-style rules, beyond the thesis (each off with --style
// thesis). Included after a sweep header, which declares the push
// constants and SLICE_GREY.

// The grey dragged i steps from where it lies, lightened towards white so
// that a stroke thins out at its ends (taper 0: as dark to its end).
float tapered(float grey, int i)
{
    return mix(grey, 1.0, taperStep*float(abs(i)));
}

// The pixel to draw `pixel` as (with joinLonePixels, on a pixel that is not
// outline): itself, or where it is a lone pixel (no 8-neighbour of its
// level within depthThreshold: a fragment smaller than the pencil's tip,
// where tubes interpenetrate or a far tube shows through a gap) its
// front-most neighbour. `levels` holds the level in w; byLevel false where
// the G-buffer holds one level.
ivec2 drawnAs(ivec2 pixel, sampler2D colors, sampler2D levels, bool byLevel)
{
    vec4 texel = texelFetch(colors, pixel, 0);
    if(texel.w >= 1.0 || texel.r >= SLICE_GREY)
        return pixel;
    float level = texelFetch(levels, pixel, 0).w;
    ivec2 last = textureSize(colors, 0) - 1;
    ivec2 front = pixel;
    float frontDepth = 1.0;
    for(int j = -1; j <= 1; j++)
        for(int i = -1; i <= 1; i++)
        {
            ivec2 q = clamp(pixel + ivec2(i, j), ivec2(0), last);
            if(q == pixel)
                continue;
            vec4 t = texelFetch(colors, q, 0);
            if((!byLevel || texelFetch(levels, q, 0).w == level)
                && abs(t.w - texel.w) < depthThreshold)
                return pixel;
            if(t.w < frontDepth){
                frontDepth = t.w;
                front = q;
            }
        }
    return front;
}

// What SSAO's factor `ao` darkens by.
float occlusion(float ao)
{
    return ssaoEnabled == 1 ? mix(1.0, ao, ssaoStrength) : 1.0;
}
