// Pass 1 (thesis 5.8, "Direcciones Paso 1 + Texturado"), its fragment
// shader's body: decodes the compressed random 3D texture (5.4) and writes
// the two G-buffers of Table 5.1. Written once for the sided tubes'
// fragments (geometry.frag) and the round tubes' (round_tube.frag), which
// declare fragData0 and fragData1 and include this after tubes.glsl.
//   texCoord: the texture coordinate (xyz) and linear depth (w) of the
//     tube's surface at the fragment;
//   direction: the screen direction there; worldDirection: the fiber's;
//   windowDepth: the depth the fragment is written at.
void writeGBuffers(vec4 texCoord, vec2 direction, vec3 worldDirection, float windowDepth)
{
    //Obtenemos el valor de la textura
    vec4 texel = texture(rndTexture, texCoord.xz);
    vec4 color = vec4(1.0);
    //Si es una columna de pixels grises
    if(texel.r < 0.999){
        //Calculamos si el pixel corresponde
        //a un punto gris
        float rest = (texCoord.y/texel.b);
        rest = rest - floor(rest);
        float porcFull = texel.g/texel.b;
        if(rest < porcFull)
            color = vec4(texel.r, texel.r
                , texel.r, 1.0);
    }
    fragData0 = vec4(color.rgb, texCoord.w);
    // Beyond the thesis: --color-by direction keeps the grey in r alone and
    // the direction's absolute x and y in g and b (z follows: it is a unit vector).
    if(directionColors == 1)
        fragData0.gb = abs(normalize(worldDirection).xy);
    fragData1 = vec4(direction
        , windowDepth, float(level));
}
