#version 450
// Pass 2 of the fused mode: the thesis's neighbourhood pass over one
// G-buffer holding every level (level in G-buffer 1's w, -1 for none).
// Mean direction only over neighbours of the centre's level. Outline where
// a neighbour is nearer by the threshold, or with levelOutlines where one
// of another level is nearer at all (the thesis draws each level's outline
// against the empty background of its own G-buffer, and its depth test
// keeps it in front; the pencil style outlines depth jumps only), in the
// colour of the nearest such neighbour's level (stored in x, which outline
// pixels do not need). SSAO over every level.

// depthTex, directionTex and the push constants (occluderTex and
// globalOccluders are not read: the fused G-buffer holds every level).
#include "neighbourhood.glsl"

layout(location = 0) out vec4 fragColor;

void main(void)
{
    vec2 coord = vec2(gl_FragCoord.x/screenWidth, gl_FragCoord.y/screenHeight);
    vec4 currentDirection = texture(directionTex, coord);
    vec4 currentDepth = texture(depthTex, coord);

    vec2 auxDirection = currentDirection.xy;
    float outlineDepth = 1.0;
    float outlineLevel = -1.0;

    float ao = 0.0;
    int numSum = (kernelSize*2)+1;
    numSum = (numSum*numSum)-1;

    // Beyond the thesis: a background pixel can only become outline (the
    // sweep discards it otherwise and reads nothing else of it), so it
    // looks at the outline's radius alone; its direction and AO are unused.
    int reach = currentDepth.w >= 1.0 ? min(outlineSize, kernelSize) : kernelSize;
    for(int i = -reach; i <= reach; i++)
    {
        for(int j = -reach; j <= reach; j++)
        {
            vec2 auxCoord = vec2((gl_FragCoord.x+float(i))/screenWidth,
                (gl_FragCoord.y+float(j))/screenHeight);
            vec4 auxDepth = texture(depthTex, auxCoord);
            vec4 direction2 = texture(directionTex, auxCoord);

            if(direction2.w == currentDirection.w
                && abs(currentDepth.w - auxDepth.w) < depthThreshold)
                auxDirection += alignDirections == 1 && dot(direction2.xy, currentDirection.xy) < 0.0
                    ? -direction2.xy : direction2.xy;

            float jump = currentDepth.w - auxDepth.w;
            bool otherLevel = direction2.w != currentDirection.w;
            // A slice makes no outline of its own.
            if(length(vec2(i,j)) <= float(outlineSize) && direction2.w != SLICE_LEVEL
                && (jump > outlineDepthThreshold || (levelOutlines == 1 && otherLevel && jump > 0.0))
                && direction2.z < outlineDepth)
            {
                outlineDepth = direction2.z;
                outlineLevel = direction2.w;
            }

            if(i != 0 || j != 0)
            {
                // A slice occludes nothing (a slanted plane would darken itself).
                float diff = auxDepth.r >= SLICE_GREY ? 0.0 : max(currentDepth.w - auxDepth.w, 0.0);
                diff = diff - ssaoDepthThreshold;
                if(diff >= 0.0){
                    if(diff <= ssaoMinDepthDistance)
                        ao += (ssaoMinDepthDistance - diff)/ssaoMinDepthDistance;
                    else{
                        diff -= ssaoMinDepthDistance;
                        ao += 1.0-((ssaoMaxDepthDistance - min(diff,ssaoMaxDepthDistance))
                            /ssaoMaxDepthDistance);
                    }
                }else
                    ao += 1.0;
            }
        }
    }

    auxDirection = dot(auxDirection, auxDirection) > 0.0 ? normalize(auxDirection) : vec2(0.0);
    ao = pow(ao/float(numSum), 3.0);

    if(outlineDepth < 1.0)
        fragColor = vec4(outlineLevel, 0.0, -outlineDepth, ao);
    else
        fragColor = vec4(auxDirection, currentDirection.z, ao);
}
