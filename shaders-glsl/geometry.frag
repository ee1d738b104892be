#version 450
// Pass 1 (thesis 5.8): decodes the compressed random 3D texture (5.4) and
// writes the two G-buffers of Table 5.1.

// rndTexture, and the level drawn (kept in G-buffer 1's w so that the
// fused mode can tell levels apart in one G-buffer).
#include "tubes.glsl"

layout(location = 0) in vec4 texCoord;
layout(location = 1) in vec2 direction;
layout(location = 2) in vec3 worldDirection;

// gl_FragData[0]: grey (rgb), linear depth (w).
layout(location = 0) out vec4 fragData0;
// gl_FragData[1]: screen-space direction (xy), window depth (z), level (w).
layout(location = 1) out vec4 fragData1;

void main(void)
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
        , gl_FragCoord.z, float(level));
}
