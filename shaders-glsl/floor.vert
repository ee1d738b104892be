#version 450
// The benchmark's floor: the tubes drawn with nothing but a transform.

#include "tubes.glsl"
#include "tube.glsl"

void main(void)
{
    vec3 vertexPosition = tubeVertex(gl_InstanceIndex, gl_VertexIndex, tubeRadius).position;
    gl_Position = modelViewProjection * vec4(vertexPosition, 1.0);
}
