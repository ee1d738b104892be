#version 450
// The benchmark's floor: the tubes drawn with nothing but a transform.

#include "tubes.glsl"

layout(location = 0) in vec3 vertexPosition;

void main(void)
{
    gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
}
