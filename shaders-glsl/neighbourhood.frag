#version 450
// Pass 2 (thesis 5.8, "Direcciones Paso 2 + Silueta + SSAO"): mean
// direction, silhouette and ambient occlusion over the (2k+1)^2
// neighbourhood; output as in Table 5.2.
// Errata fixed: the parentheses of the x coordinate (as in 5.5.1); the SSAO
// terms use the ssao* parameters and the linear depth (.w); the declared
// kernelSize and depthThreshold; outlineDepthThreshold's spelling.

// depthTex (G-buffer 0), directionTex (G-buffer 1), occluderTex (SSAO's
// occluders: G-buffer 0, the thesis, or a depth pre-pass over every level,
// --ssao global) and the push constants, named as in the thesis.
#include "neighbourhood.glsl"

layout(location = 0) out vec4 fragColor;

void main(void)
{
    //Obtenemos los valores del pixel.
    vec2 coord = vec2(gl_FragCoord.x/screenWidth
                    ,gl_FragCoord.y/screenHeight);
    vec4 currentDirection = texture(directionTex
                                    ,coord);
    vec4 currentDepth = texture(depthTex, coord);

    vec2 auxDirection = currentDirection.xy;
    float outlineDepth = 1.0;

    float ao = 0.0;
    int numSum = (kernelSize*2)+1;
    numSum = (numSum*numSum)-1;

    //Iteramos sobre los pixels vecinos.
    // Beyond the thesis: a background pixel can only become outline (the
    // sweep discards it otherwise and reads nothing else of it), so it
    // looks at the outline's radius alone; its direction and AO are unused.
    int reach = currentDepth.w >= 1.0 ? min(outlineSize, kernelSize) : kernelSize;
    for(int i = -reach; i <= reach; i++)
    {
        for(int j = -reach; j <= reach; j++)
        {
            //Obtenemos los valores del pixel vecino.
            vec2 auxCoord = vec2((gl_FragCoord.x+
                float(i))/screenWidth,(gl_FragCoord.y+
                float(j))/screenHeight);
            vec4 auxDepth = texture(depthTex, auxCoord);
            vec4 direction2 = texture(directionTex
                ,auxCoord);
            vec4 occluder = globalOccluders == 1 ? texture(occluderTex, auxCoord) : auxDepth;
            // Beyond the thesis: a slice occludes nothing (a slanted plane would darken itself).
            float occluderDepth = occluder.r >= SLICE_GREY ? 1.0 : occluder.w;

            //Calculamos la direccion media.
            if(abs(currentDepth.w - auxDepth.w)
                <depthThreshold)
                auxDirection += alignDirections == 1 && dot(direction2.xy, currentDirection.xy) < 0.0
                    ? -direction2.xy : direction2.xy;

            //Calculamos la silueta.
            // Beyond the thesis: a slice makes no outline of its own.
            if(length(vec2(i,j))<=float(outlineSize) && direction2.w != SLICE_LEVEL)
                if((currentDepth.w - auxDepth.w)
                    >outlineDepthThreshold)
                    outlineDepth = min(outlineDepth
                        ,direction2.z);

            //Calculamos el factor de oclusion.
            if(i != 0 || j != 0)
            {
                float diff = max(currentDepth.w-
                    occluderDepth,0.0);
                diff = diff - ssaoDepthThreshold;
                if(diff >= 0.0){
                    if(diff <= ssaoMinDepthDistance)
                        ao += (ssaoMinDepthDistance - diff)
                            /ssaoMinDepthDistance;
                    else{
                        diff -= ssaoMinDepthDistance;
                        ao += 1.0-((ssaoMaxDepthDistance -
                            min(diff,ssaoMaxDepthDistance))
                            /ssaoMaxDepthDistance);
                    }
                }else
                    ao += 1.0;
            }
        }
    }

    // Opposite directions can cancel: keep zero, not NaN.
    auxDirection = dot(auxDirection, auxDirection) > 0.0 ? normalize(auxDirection) : vec2(0.0);

    ao = ao/ float(numSum);
    ao = pow(ao,3.0);

    if(outlineDepth <1.0)
        fragColor = vec4(auxDirection
            ,-outlineDepth,ao);
    else
        fragColor = vec4(auxDirection
            ,currentDirection.z,ao);
}
