#version 450
// The fiber runs pass of the fused mode: runs.frag's, never mixing levels.

// colorTex, directionTex, levelTex (G-buffer 1, level in w) and the
// sweep's push constants.
#include "runs.glsl"
#include "sweep_pencil.glsl"

layout(location = 0) out vec2 run;

void main(void)
{
    run = pixelRun(ivec2(gl_FragCoord.xy), colorTex, levelTex, true, directionTex);
}
