#version 450
// The benchmark's floor: one constant colour.

layout(location = 0) out vec4 fragColor;

void main(void)
{
    fragColor = vec4(0.5, 0.5, 0.5, 1.0);
}
