// Pass 3 (thesis 5.8, "Barrido"): drags the darkest grey along the mean
// direction, blends it with the level's colour (eq. 5.1), draws outlines
// in the level's colour and writes depth so that levels composite.
// Written once for its four pipelines: sweep.frag and sweep.comp enter it,
// each also compiled with FUSED defined (src/shaders/compile.rs) for the
// fused mode, which sweeps every level at once, never mixing levels, each
// pixel in its level's colour. The entry point supplies, before including
// this (after sweep_pencil.glsl and slice_sweep.glsl):
//   LEVELS, BY_LEVEL: the sampler whose w holds each pixel's level, and
//     whether the levels are told apart there (fused mode);
//   pixelAt(fragCoord, pixel, texel, dir, level): the pixel's G-buffer 0
//     texel, pass 2's output and its level (0 per level);
//   sampleAt(fragCoord, dir, i, level): the sweep's i-th sample's G-buffer
//     0 texel and its level;
//   levelColor(level) and outlineLevel(dir): a level's colour, and the
//     colour of an outline pixel's level.

// What pass 3 draws at `pixel`: false where it keeps what is drawn there
// (background that is not outline); else the colour and the depth it is
// drawn at.
bool sweep(ivec2 pixel, out vec4 outColor, out float depth)
{
    // Beyond the thesis: a lone pixel is drawn as its front-most neighbour, a
    // lone outline pixel as its surface (sweep_pencil.glsl).
    ivec2 from = pencilDrawnAs(pixel, colorTex, LEVELS, BY_LEVEL, directionTex);
    vec2 fragCoord = vec2(from) + 0.5;

    //Obtenemos los valores del pixel.
    vec4 currentTexel;
    vec4 currentDir;
    float level;
    pixelAt(fragCoord, from, currentTexel, currentDir, level);

    // Background that is not outline keeps what earlier levels drew.
    if(currentDir.z >= 0.0 && currentTexel.w >= 1.0)
        return false;

    if(isSlice(currentTexel, currentDir)){
        outColor = vec4(sliceColor(currentTexel, currentDir), 1.0);
        depth = currentDir.z;
        return true;
    }
    if(currentDir.z <0.0){
        outColor = vec4(outlineColor(outlineLevel(currentDir)), 1.0);
        depth = -currentDir.z;
        return true;
    }

    // Beyond the thesis: the pencil style's runs and crossed pixels
    // (sweep_pencil.glsl); with --style thesis, the thesis's
    // vec4(currentTexel.rgb,1.0).
    vec4 color;
    float ao;
    bool steps = pencilSweep(fragCoord, currentTexel, currentDir, level, colorTex, LEVELS, BY_LEVEL, directionTex,
        runTex, color, ao);

    //Recorremos los pixels en la direccion calculada
    //en el paso anterior.
    for(int i = -kernelSize; i <= kernelSize && steps; i++)
    {
        float auxLevel;
        vec4 auxColor = sampleAt(fragCoord, currentDir.xy, i, auxLevel);
        // Beyond the thesis: the pencil style's taper (0 keeps the grey).
        auxColor.r = tapered(auxColor.r, i);

        if(auxLevel == level && (abs(currentTexel.w - auxColor.w)
            <depthThreshold) && auxColor.r <color.r)
            color = vec4(auxColor.r,
                auxColor.r,auxColor.r,1.0);
    }

    //Calculamos el color final.
    vec3 uncertainColor = fiberColor(currentTexel, levelColor(level));
    if(color.r <1.0)
        color = color*0.5+0.5*vec4(uncertainColor,1.0);
    else // Beyond the thesis: the pencil style's wash (0 keeps the tube white).
        color = mix(color, vec4(uncertainColor, 1.0), wash);
    // Beyond the thesis: SSAO's strength (1 in the thesis).
    outColor = vec4(color.rgb*occlusion(ao), 1.0);
    depth = currentDir.z;
    return true;
}
