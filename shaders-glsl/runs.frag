#version 450
// The fiber runs pass (the pencil style's, with fiber runs), between
// passes 2 and 3, per level: whether each pixel has a fiber run, and SSAO's
// factor averaged along it (sweep_pencil.glsl's pixelRun). Pass 3 reads
// them at a pixel and at the pixels around it, rather than finding each
// pixel's run again wherever it looks.

// colorTex (G-buffer 0), directionTex (pass 2's output) and the sweep's
// push constants.
#include "runs.glsl"
#include "sweep_pencil.glsl"

layout(location = 0) out vec2 run;

void main(void)
{
    run = pixelRun(ivec2(gl_FragCoord.xy), colorTex, colorTex, false, directionTex);
}
