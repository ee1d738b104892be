// Pass 2 (thesis 5.8, "Direcciones Paso 2 + Silueta + SSAO"): mean
// direction, silhouette and ambient occlusion over the (2k+1)^2
// neighbourhood; output as in Table 5.2. Written once for its four
// pipelines: the entry point (neighbourhood.frag, neighbourhood.comp)
// supplies `neighbour`, and FUSED (a specialisation constant) chooses
// thesis or fused mode.
// Errata fixed: the parentheses of the x coordinate (as in 5.5.1); the SSAO
// terms use the ssao* parameters and the linear depth (.w); the declared
// kernelSize and depthThreshold; outlineDepthThreshold's spelling.
// Fused mode (beyond the thesis): one G-buffer holds every level (level in
// G-buffer 1's w, -1 for none); the mean direction is over neighbours of
// the centre's level only; an outline is where a neighbour is nearer by the
// threshold, or with levelOutlines where one of another level is nearer at
// all (the thesis draws each level's outline against the empty background
// of its own G-buffer, and its depth test keeps it in front; the pencil
// style outlines depth jumps only), in the colour of the nearest such
// neighbour's level (stored in x, which outline pixels do not need); SSAO
// is over every level.

// What pass 2 reads of one pixel.
struct Pixel {
    vec2 direction;    // G-buffer 1 .xy, its screen direction
    float windowDepth; // G-buffer 1 .z
    float level;       // G-buffer 1 .w
    float depth;       // G-buffer 0 .w, linear depth
    float occluder;    // SSAO's occluder's linear depth (1 for a slice: it occludes nothing)
};

// The pixel (i, j) from this one: the entry point's.
Pixel neighbour(int i, int j);

// FUSED, read at run time (the interface check cannot reflect operators
// applied to a specialisation constant; the driver folds it all the same).
bool fused()
{
    bool f = FUSED;
    return f;
}

// Whether SSAO's occluders are occluderTex's (--ssao global, thesis mode).
bool thesisOccluders()
{
    return !fused() && globalOccluders == 1;
}

vec4 neighbourhood()
{
    //Obtenemos los valores del pixel.
    Pixel current = neighbour(0, 0);

    vec2 auxDirection = current.direction;
    float outlineDepth = 1.0;
    float outlineLevel = -1.0;

    float ao = 0.0;
    int numSum = (kernelSize*2)+1;
    numSum = (numSum*numSum)-1;

    //Iteramos sobre los pixels vecinos.
    // Beyond the thesis: a background pixel can only become outline (the
    // sweep discards it otherwise and reads nothing else of it), so it
    // looks at the outline's radius alone; its direction and AO are unused.
    int reach = current.depth >= 1.0 ? min(outlineSize, kernelSize) : kernelSize;
    for(int i = -reach; i <= reach; i++)
    {
        for(int j = -reach; j <= reach; j++)
        {
            //Obtenemos los valores del pixel vecino.
            Pixel aux = neighbour(i, j);

            //Calculamos la direccion media.
            if((!fused() || aux.level == current.level)
                && abs(current.depth - aux.depth) < depthThreshold)
                auxDirection += alignDirections == 1 && dot(aux.direction, current.direction) < 0.0
                    ? -aux.direction : aux.direction;

            //Calculamos la silueta.
            // Beyond the thesis: a slice makes no outline of its own.
            float jump = current.depth - aux.depth;
            bool otherLevel = fused() && levelOutlines == 1 && aux.level != current.level && jump > 0.0;
            if(length(vec2(i,j)) <= float(outlineSize) && aux.level != SLICE_LEVEL
                && (jump > outlineDepthThreshold || otherLevel) && aux.windowDepth < outlineDepth)
            {
                outlineDepth = aux.windowDepth;
                outlineLevel = aux.level;
            }

            //Calculamos el factor de oclusion.
            if(i != 0 || j != 0)
            {
                float diff = max(current.depth-
                    aux.occluder,0.0);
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
        return fused() ? vec4(outlineLevel, 0.0, -outlineDepth, ao)
                     : vec4(auxDirection, -outlineDepth, ao);
    return vec4(auxDirection, current.windowDepth, ao);
}
