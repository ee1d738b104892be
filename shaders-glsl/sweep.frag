#version 450
// Pass 3 (thesis 5.8, "Barrido"): drags the darkest grey along the mean
// direction, blends it with the level's colour (eq. 5.1), draws outlines
// in the level's colour and writes depth so that levels composite.

// colorTex (G-buffer 0), directionTex (pass 2's output) and the push
// constants, named as in the thesis.
#include "sweep.glsl"
#include "sweep_pencil.glsl"
#include "slice_sweep.glsl"

layout(location = 0) out vec4 fragColor;

void main(void)
{
    // Beyond the thesis: a lone pixel is drawn as its front-most neighbour, a
    // lone outline pixel as its surface (sweep_pencil.glsl).
    vec2 fragCoord = vec2(pencilDrawnAs(ivec2(gl_FragCoord.xy), colorTex, colorTex, false, directionTex)) + 0.5;

    //Obtenemos los valores del pixel.
    vec2 coord = vec2(fragCoord.x/screenWidth
        ,fragCoord.y/screenHeight);
    vec4 currentTexel = texture(colorTex,coord);
    vec4 currentDir = texture(directionTex,coord);

    // Background that is not outline keeps what earlier levels drew.
    if(currentDir.z >= 0.0 && currentTexel.w >= 1.0)
        discard;

    if(isSlice(currentTexel, currentDir)){
        fragColor = vec4(sliceColor(currentTexel, currentDir), 1.0);
        gl_FragDepth = currentDir.z;
        return;
    }

    // Beyond the thesis: the pencil style's runs and crossed pixels
    // (sweep_pencil.glsl); with --style thesis, the thesis's
    // vec4(currentTexel.rgb,1.0).
    vec4 color;
    float ao;
    bool steps = pencilSweep(fragCoord, currentTexel, currentDir, 0.0, colorTex, colorTex, false, directionTex, runTex,
        color, ao);

    //Recorremos los pixels en la direccion calculada
    //en el paso anterior.
    for(int i = -kernelSize; i <= kernelSize && steps; i++)
    {
        float auxI = float(i);
        vec2 auxCoord = vec2((fragCoord.x+(currentDir.x
            *auxI*sweepStep))/screenWidth,(fragCoord.y+
            (currentDir.y*auxI*sweepStep))/screenHeight);
        vec4 auxColor = texture(colorTex,auxCoord);
        // Beyond the thesis: the pencil style's taper (0 keeps the grey).
        auxColor.r = tapered(auxColor.r, i);

        if((abs(currentTexel.w - auxColor.w)
            <depthThreshold) && auxColor.r <color.r)
            color = vec4(auxColor.r,
                auxColor.r,auxColor.r,1.0);
    }

    //Calculamos el color final.
    if(color.r <1.0)
        color = color*0.5+0.5*vec4(fiberColor(currentTexel, uncertainColor.rgb),1.0);
    else // Beyond the thesis: the pencil style's wash (0 keeps the tube white).
        color = mix(color, vec4(fiberColor(currentTexel, uncertainColor.rgb), 1.0), wash);
    if(currentDir.z <0.0){
        fragColor = vec4(outlineColor(uncertainColor.rgb), 1.0);
        gl_FragDepth = -currentDir.z;
    }else{
        // Beyond the thesis: SSAO's strength (1 in the thesis).
        fragColor = vec4(color.rgb*occlusion(ao), 1.0);
        gl_FragDepth = currentDir.z;
    }
}
