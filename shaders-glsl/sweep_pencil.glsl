// Pass 3's pencil-style rules, beyond the thesis (each off with --style
// thesis), and what the fiber runs pass writes for them (pixelRun).
// Included after a sweep or runs header, which declares the sweep's push
// constants and SLICE_GREY.

// pencilRules, whether this pipeline has the rules' code at all, is a
// specialisation constant of the interface (src/shaders/interface.rs),
// true in the pipelines of the pencil style (src/passes), whose push
// constants then choose among the rules: `rules`, a bit each (RULE_*,
// src/shaders/interface.rs's `rule`; docs/PICTURES.md measures what each
// moves). Behind push constants alone, the thesis's pass 3 took about
// twice as long on lavapipe for code it never ran (docs/BENCHMARKS.md).

// Whether the pipeline takes the rule `bit`.
bool rule(int bit)
{
    return pencilRules && (rules & bit) != 0;
}

// Whether the pixel q is on the surface of `texel` (G-buffer 0) and of
// `level` (where the G-buffer holds several levels, byLevel): its depth is
// within depthThreshold.
bool onSurface(ivec2 q, vec4 texel, float level, sampler2D colors, sampler2D levels, bool byLevel)
{
    return (!byLevel || texelFetch(levels, q, 0).w == level) && abs(texelFetch(colors, q, 0).w - texel.w) < depthThreshold;
}

// The grey dragged i steps from where it lies, lightened towards white so
// that a stroke thins out at its ends (taper 0: as dark to its end).
float tapered(float grey, int i)
{
    return mix(grey, 1.0, taperStep*float(abs(i)));
}

// The pixel to draw `pixel` as (RULE_LONE_PIXELS): itself, or where it
// is a lone pixel (no 8-neighbour of its level within depthThreshold: a
// fragment smaller than the pencil's tip, where tubes interpenetrate or a
// far tube shows through a gap) its front-most neighbour. `levels` holds the level in w; byLevel false where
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

// With RULE_LONE_OUTLINES, where `pixel` is outline in pass 2's `directions`
// but none of its 8 neighbours is outline and drawn as itself (a
// silhouette one pixel long, where a depth jump just passes the outline
// threshold, or whose other pixels are lone, drawnAs): a neighbour on its
// surface that is not outline, to draw it as; else the pixel.
ivec2 outlineDrawnAs(ivec2 pixel, sampler2D colors, sampler2D levels, bool byLevel, sampler2D directions)
{
    vec4 texel = texelFetch(colors, pixel, 0);
    if(texelFetch(directions, pixel, 0).z >= 0.0 || texel.w >= 1.0)
        return pixel;
    float level = texelFetch(levels, pixel, 0).w;
    ivec2 last = textureSize(colors, 0) - 1;
    ivec2 surface = pixel;
    for(int j = -1; j <= 1; j++)
        for(int i = -1; i <= 1; i++)
        {
            ivec2 q = clamp(pixel + ivec2(i, j), ivec2(0), last);
            if(q == pixel)
                continue;
            if(texelFetch(directions, q, 0).z < 0.0
                && (!rule(RULE_LONE_PIXELS) || drawnAs(q, colors, levels, byLevel) == q))
                return pixel;
            if(surface == pixel && (!byLevel || texelFetch(levels, q, 0).w == level)
                && abs(texelFetch(colors, q, 0).w - texel.w) < depthThreshold)
                surface = q;
        }
    return surface;
}

// The pixel pass 3 draws `pixel` as: a lone pixel as its front-most
// neighbour (RULE_LONE_PIXELS, drawnAs), then a lone outline pixel as its
// surface (RULE_LONE_OUTLINES, outlineDrawnAs); else the pixel itself (the
// thesis).
ivec2 pencilDrawnAs(ivec2 pixel, sampler2D colors, sampler2D levels, bool byLevel, sampler2D directions)
{
    if(rule(RULE_LONE_PIXELS))
        pixel = drawnAs(pixel, colors, levels, byLevel);
    if(rule(RULE_LONE_OUTLINES))
        pixel = outlineDrawnAs(pixel, colors, levels, byLevel, directions);
    return pixel;
}

// The fiber runs pass's look at the pixel at `fragCoord` (of `texel` in
// G-buffer 0, of `level`, pass 2's `dir`): 1 and 2 pixels along its fiber
// either way. Returns whether its surface goes on in view (not outline)
// for a pixel on either side: where it does not, the pixel is a dot seen
// through a gap or beside a silhouette, smaller than the pencil's tip, and
// draws no stroke. Sets `ao` to SSAO's factor averaged over the pixel and
// those on its surface, so that SSAO shades a stroke along its length
// rather than single pixels.
bool fiberRun(vec2 fragCoord, vec4 texel, vec4 dir, float level, sampler2D colors, sampler2D levels,
    bool byLevel, sampler2D directions, out float ao)
{
    ao = dir.w;
    // A pixel along the sweep's line, whichever space its direction is in.
    vec2 step = dir.xy*sweepStep;
    step = dot(step, step) > 0.0 ? normalize(step) : vec2(0.0);
    ivec2 last = textureSize(colors, 0) - 1;
    bool run = false;
    float count = 1.0;
    for(int s = -2; s <= 2; s++)
    {
        ivec2 q = clamp(ivec2(floor(fragCoord + float(s)*step)), ivec2(0), last);
        vec4 at = texelFetch(directions, q, 0);
        if(s == 0 || at.z < 0.0 || !onSurface(q, texel, level, colors, levels, byLevel))
            continue;
        run = run || abs(s) == 1;
        ao += at.w;
        count += 1.0;
    }
    ao /= count;
    return run;
}

// The fiber runs pass's output at `pixel` (runs.frag): whether it has a
// fiber run of its own (in view, not outline, and fiberRun along its own
// direction) in x, and SSAO's factor as pass 3 draws it in y (with
// RULE_RUN_SSAO fiberRun's, averaged along the run; else its own). `levels` holds the level in w; byLevel
// false where the G-buffer holds one level.
vec2 pixelRun(ivec2 pixel, sampler2D colors, sampler2D levels, bool byLevel, sampler2D directions)
{
    vec4 texel = texelFetch(colors, pixel, 0);
    vec4 dir = texelFetch(directions, pixel, 0);
    if(dir.z < 0.0 || texel.w >= 1.0)
        return vec2(0.0, dir.w);
    float level = byLevel ? texelFetch(levels, pixel, 0).w : 0.0;
    float ao;
    bool run = fiberRun(vec2(pixel) + 0.5, texel, dir, level, colors, levels, byLevel, directions, ao);
    return vec2(run ? 1.0 : 0.0, (rules & RULE_RUN_SSAO) != 0 ? ao : dir.w);
}

// Whether the pixel `cell` has a fiber run of its own, as the fiber runs
// pass wrote it into `runs` (pixelRun).
bool hasRun(ivec2 cell, sampler2D runs)
{
    return texelFetch(runs, cell, 0).x > 0.5;
}

// Whether the dot at `from` is drawn beside `pixel` (of `texel`, of
// `level`) too: on an 8-neighbour, or dragged by a neighbour q on the
// surface. q's line, along its own direction, crosses `from` within its
// reach where the centres are apart across the line by at most half the
// pixel's width there; q drags the dot only where q has a fiber run and the
// dot is on q's surface too. Lines through neighbouring pixels cross
// different pixels, so that a dot off the line of every neighbour would be
// dragged onto this pixel alone.
bool dotShared(ivec2 pixel, ivec2 from, vec4 texel, float level, sampler2D colors, sampler2D levels, bool byLevel,
    sampler2D directions, sampler2D runs)
{
    ivec2 apart = abs(from - pixel);
    if(max(apart.x, apart.y) <= 1)
        return true;
    float fromDepth = texelFetch(colors, from, 0).w;
    ivec2 last = textureSize(colors, 0) - 1;
    for(int j = -1; j <= 1; j++)
        for(int i = -1; i <= 1; i++)
        {
            ivec2 q = clamp(pixel + ivec2(i, j), ivec2(0), last);
            vec4 along = texelFetch(directions, q, 0);
            vec2 u = along.xy*sweepStep;
            float depth = texelFetch(colors, q, 0).w;
            if(q == pixel || along.z < 0.0 || dot(u, u) == 0.0 || abs(depth - texel.w) >= depthThreshold
                || (byLevel && texelFetch(levels, q, 0).w != level))
                continue;
            float reach = float(kernelSize)*length(u);
            u = normalize(u);
            vec2 e = vec2(from - q);
            if(abs(e.x*u.y - e.y*u.x) <= 0.5*(abs(u.x) + abs(u.y)) && abs(dot(e, u)) <= reach
                && abs(fromDepth - depth) < depthThreshold && hasRun(q, runs))
                return true;
        }
    return false;
}

// With RULE_CROSSED_PIXELS, pass 3's sweep: the darkest grey, tapered, of the
// pixels on the surface of `texel` (and of `level`) that the sweep's line
// through `fragCoord` along `dir` crosses within its reach either way
// (kernelSize steps of sweepStep), each pixel once, and `from`, the pixel
// it lies on; `again`: of those with a fiber run (hasRun) whose dot is
// drawn beside the pixel too (dotShared). Steps of a fixed length miss the
// pixels the line crosses at a corner, which breaks a stroke one dot wide
// into specks. A pixel first crossed t pixels along the line is tapered as
// a step there would be.
float walkCrossed(vec2 fragCoord, vec2 dir, vec4 texel, float level, sampler2D colors, sampler2D levels,
    bool byLevel, sampler2D directions, sampler2D runs, bool again, out ivec2 from)
{
    float grey = texel.r;
    ivec2 pixel = ivec2(floor(fragCoord));
    from = pixel;
    vec2 v = dir*sweepStep;
    float stepLength = length(v);
    if(stepLength == 0.0)
        return grey;
    float reach = float(kernelSize)*stepLength;
    float taperPerPixel = taperStep/stepLength;
    ivec2 size = textureSize(colors, 0);
    // |x| + |y| of a unit vector is below 2: the most pixels a side crosses.
    int most = int(ceil(2.0*reach)) + 2;
    for(int side = -1; side <= 1; side += 2)
    {
        vec2 d = float(side)*v/stepLength;
        ivec2 cell = pixel;
        ivec2 move = ivec2(sign(d));
        vec2 delta = vec2(d.x != 0.0 ? 1.0/abs(d.x) : 1e30, d.y != 0.0 ? 1.0/abs(d.y) : 1e30);
        // How far along the line it leaves the cell in x and in y.
        vec2 next = vec2(d.x > 0.0 ? float(cell.x) + 1.0 - fragCoord.x : fragCoord.x - float(cell.x),
            d.y > 0.0 ? float(cell.y) + 1.0 - fragCoord.y : fragCoord.y - float(cell.y))*delta;
        for(int n = 0; n < most; n++)
        {
            float t;
            if(next.x < next.y){
                t = next.x;
                next.x += delta.x;
                cell.x += move.x;
            }else{
                t = next.y;
                next.y += delta.y;
                cell.y += move.y;
            }
            if(t > reach || any(lessThan(cell, ivec2(0))) || any(greaterThanEqual(cell, size)))
                break;
            vec4 aux = texelFetch(colors, cell, 0);
            float g = mix(aux.r, 1.0, taperPerPixel*t);
            if((!byLevel || texelFetch(levels, cell, 0).w == level) && abs(texel.w - aux.w) < depthThreshold
                && g < grey && (!again || hasRun(cell, runs)
                    && dotShared(pixel, cell, texel, level, colors, levels, byLevel, directions, runs))){
                grey = g;
                from = cell;
            }
        }
    }
    return grey;
}

// walkCrossed's grey; with RULE_SHARED_DOTS, where the dot it drags lies on
// a pixel with a fiber run (a pixel without one draws no stroke, so neither
// is its dot dragged) and is drawn beside the pixel too (dotShared); where
// either fails, the walk is taken again over the pixels where both hold.
float sweepCrossed(vec2 fragCoord, vec2 dir, vec4 texel, float level, sampler2D colors, sampler2D levels,
    bool byLevel, sampler2D directions, sampler2D runs)
{
    ivec2 pixel = ivec2(floor(fragCoord));
    ivec2 from;
    float grey = walkCrossed(fragCoord, dir, texel, level, colors, levels, byLevel, directions, runs, false, from);
    if(!rule(RULE_SHARED_DOTS) || from == pixel)
        return grey;
    if(hasRun(from, runs) && dotShared(pixel, from, texel, level, colors, levels, byLevel, directions, runs))
        return grey;
    return walkCrossed(fragCoord, dir, texel, level, colors, levels, byLevel, directions, runs, true, from);
}

// SSAO's factor, as each is drawn (the fiber runs pass's, `runs`), of the
// 8 neighbours of `pixel` on its surface and in view: their mean and their
// least; false where there is none.
bool surfaceAo(ivec2 pixel, vec4 texel, float level, sampler2D colors, sampler2D levels, bool byLevel,
    sampler2D directions, sampler2D runs, out float mean, out float least)
{
    ivec2 last = textureSize(colors, 0) - 1;
    float sum = 0.0;
    float count = 0.0;
    least = 1.0;
    for(int j = -1; j <= 1; j++)
        for(int i = -1; i <= 1; i++)
        {
            ivec2 q = clamp(pixel + ivec2(i, j), ivec2(0), last);
            if(q != pixel && texelFetch(directions, q, 0).z >= 0.0
                && onSurface(q, texel, level, colors, levels, byLevel)){
                float ao = texelFetch(runs, q, 0).y;
                sum += ao;
                count += 1.0;
                least = min(least, ao);
            }
        }
    mean = count > 0.0 ? sum/count : 1.0;
    return count > 0.0;
}

// Before the thesis's steps: the colour pass 3's sweep starts from and
// SSAO's factor `ao` under the pencil style's rules (an outline pixel,
// whose direction is none, as in the thesis), from the fiber runs pass's
// output `runs`: SSAO's factor as it wrote it (RULE_RUN_SSAO); a
// pixel off a run takes the mean SSAO factor its neighbours on its surface
// are drawn with (RULE_OFF_RUN_SSAO), so that a pixel a little behind the
// surface around it (a crease) is not darkened alone, and draws no stroke
// (RULE_RUNS); a pixel on a run is darkened by SSAO no more than the least
// of them (RULE_SSAO_CAP), so that SSAO shades areas rather than single
// pixels. Then with RULE_CROSSED_PIXELS sweepCrossed. Returns whether the
// thesis's steps are still to take.
bool pencilSweep(vec2 fragCoord, vec4 texel, vec4 dir, float level, sampler2D colors, sampler2D levels,
    bool byLevel, sampler2D directions, sampler2D runs, out vec4 color, out float ao)
{
    color = vec4(texel.rrr, 1.0);
    ao = dir.w;
    if(!(pencilRules && dir.z >= 0.0))
        return true;
    if(pencilRules && (rules & RULES_READ_RUNS) != 0){
        ivec2 pixel = ivec2(floor(fragCoord));
        vec2 run = texelFetch(runs, pixel, 0).xy;
        float mean, least;
        bool beside = surfaceAo(pixel, texel, level, colors, levels, byLevel, directions, runs, mean, least);
        ao = run.y;
        if(run.x < 0.5){
            if(rule(RULE_OFF_RUN_SSAO) && beside)
                ao = mean;
            if(rule(RULE_RUNS)){
                color = vec4(1.0);
                return false;
            }
        }else if(rule(RULE_SSAO_CAP) && beside)
            ao = max(ao, least);
    }
    if(!rule(RULE_CROSSED_PIXELS))
        return true;
    float crossed = sweepCrossed(fragCoord, dir.xy, texel, level, colors, levels, byLevel, directions, runs);
    if(crossed < color.r)
        color = vec4(crossed, crossed, crossed, 1.0);
    return false;
}

// Beyond the thesis: the colour a fiber pixel at `texel` is drawn in: its
// level's, or with --color-by direction its fiber's direction there (G-buffer
// 0's g and b hold its absolute x and y; RAS+: red left-right, green
// anterior-posterior, blue superior-inferior).
vec3 fiberColor(vec4 texel, vec3 levelColor)
{
    if(directionColors == 0)
        return levelColor;
    return vec3(texel.g, texel.b, sqrt(max(0.0, 1.0 - texel.g*texel.g - texel.b*texel.b)));
}

// Outlines: in their level's colour, or graphite with --color-by direction.
vec3 outlineColor(vec3 levelColor)
{
    return directionColors == 0 ? levelColor : vec3(GRAPHITE);
}

// What SSAO's factor `ao` darkens by.
float occlusion(float ao)
{
    return ssaoEnabled == 1 ? mix(1.0, ao, ssaoStrength) : 1.0;
}
