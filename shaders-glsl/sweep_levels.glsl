// What pass 3's entry points (sweep.frag, sweep.comp) take from their
// interface, per level or (FUSED) for every level at once: the sampler of
// the levels, a level's colour and an outline's (sweep_pass.glsl).
#ifdef FUSED
#define LEVELS levelTex
#define BY_LEVEL true

vec3 levelColor(float level)
{
    return levelColors[int(level)].rgb;
}

// Fused pass 2 keeps an outline's level in x.
vec3 outlineLevel(vec4 dir)
{
    return levelColors[int(dir.x)].rgb;
}
#else
#define LEVELS colorTex
#define BY_LEVEL false

vec3 levelColor(float level)
{
    return uncertainColor.rgb;
}

vec3 outlineLevel(vec4 dir)
{
    return uncertainColor.rgb;
}
#endif
