#version 450
// Pass 3 of the fused mode: the thesis's sweep for every level at once,
// never mixing levels; each pixel takes its level's colour.

// colorTex, directionTex, levelTex (G-buffer 1, level in w) and the push
// constants with every level's colour.
#include "sweep_fused.glsl"
#include "sweep_pencil.glsl"
#include "slice_sweep.glsl"

layout(location = 0) out vec4 fragColor;

void main(void)
{
    // A lone pixel is drawn as its front-most neighbour, a lone outline pixel
    // as its surface (sweep_pencil.glsl).
    vec2 fragCoord = vec2(pencilDrawnAs(ivec2(gl_FragCoord.xy), colorTex, levelTex, true, directionTex)) + 0.5;
    vec2 coord = vec2(fragCoord.x/screenWidth, fragCoord.y/screenHeight);
    vec4 currentTexel = texture(colorTex, coord);
    vec4 currentDir = texture(directionTex, coord);
    float level = texture(levelTex, coord).w;

    if(currentDir.z >= 0.0 && currentTexel.w >= 1.0)
        discard;

    if(isSlice(currentTexel, currentDir)){
        fragColor = vec4(sliceColor(currentTexel, currentDir), 1.0);
        gl_FragDepth = currentDir.z;
        return;
    }
    if(currentDir.z < 0.0){
        fragColor = vec4(outlineColor(levelColors[int(currentDir.x)].rgb), 1.0);
        gl_FragDepth = -currentDir.z;
        return;
    }

    // The pencil style's runs and crossed pixels (sweep_pencil.glsl).
    vec4 color;
    float ao;
    bool steps = pencilSweep(fragCoord, currentTexel, currentDir, level, colorTex, levelTex, true, directionTex, runTex,
        color, ao);
    for(int i = -kernelSize; i <= kernelSize && steps; i++)
    {
        float auxI = float(i);
        vec2 auxCoord = vec2((fragCoord.x+(currentDir.x*auxI*sweepStep))/screenWidth,
            (fragCoord.y+(currentDir.y*auxI*sweepStep))/screenHeight);
        vec4 auxColor = texture(colorTex, auxCoord);
        auxColor.r = tapered(auxColor.r, i);
        float auxLevel = texture(levelTex, auxCoord).w;
        if(auxLevel == level && abs(currentTexel.w - auxColor.w) < depthThreshold
            && auxColor.r < color.r)
            color = vec4(auxColor.r, auxColor.r, auxColor.r, 1.0);
    }

    vec3 uncertainColor = fiberColor(currentTexel, levelColors[int(level)].rgb);
    if(color.r < 1.0)
        color = color*0.5 + 0.5*vec4(uncertainColor, 1.0);
    else // Beyond the thesis: the pencil style's wash (0 keeps the tube white).
        color = mix(color, vec4(uncertainColor, 1.0), wash);
    fragColor = vec4(color.rgb*occlusion(ao), 1.0);
    gl_FragDepth = currentDir.z;
}
