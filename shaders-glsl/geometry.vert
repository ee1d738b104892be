#version 450
// Pass 1 (thesis 5.8, "Direcciones Paso 1 + Texturado"): vertex shader.
// gl_Vertex is vertexPosition, gl_MultiTexCoord0 the segment direction,
// both pulled from the fiber's points (tube.glsl); the fixed-function
// matrices come from the Camera uniform buffer.

#include "tubes.glsl"
#include "tube.glsl"

layout(location = 0) out vec4 texCoord;
layout(location = 1) out vec2 direction;
// Beyond the thesis: the fiber's direction in the world, for --color-by direction.
layout(location = 2) out vec3 worldDirection;

void main(void)
{
    TubeVertex tube = tubeVertex(gl_InstanceIndex, gl_VertexIndex, tubeRadius);
    vec3 vertexPosition = tube.position;
    vec3 vertexDirection = tube.direction;
    worldDirection = vertexDirection;
    //Calculamos la profundidad lineal.
    vec4 auxVertex = modelView * vec4(vertexPosition, 1.0);
    texCoord.w = (-auxVertex.z - zNear)
        /(zFar - zNear);
    //Calculamos la coordenada de textura.
    texCoord.xyz = (vertexPosition - aabbMin.xyz)
        /(aabbMax.xyz - aabbMin.xyz) * textureScale;
    //Calculamos la direccion.
    vec4 position1 = modelViewProjection *
        vec4(vertexPosition, 1.0);
    vec4 position2 = modelViewProjection *
        vec4(vertexPosition + vertexDirection, 1.0);
    gl_Position = position1;
    position1 /= position1.w;
    position2 /= position2.w;
    // A segment pointing at the camera has no screen direction: keep it zero, not NaN.
    vec2 screenDirection = (position2.xy - position1.xy) * directionScale;
    direction = dot(screenDirection, screenDirection) > 0.0 ? normalize(screenDirection) : vec2(0.0);
}
