// The Camera uniform block (src/camera.rs, CameraUniform): the fixed-function
// matrices and the thesis's uniforms of pass 1.

layout(set = 0, binding = 0) uniform Camera {
    mat4 modelView;
    mat4 modelViewProjection;
    vec4 aabbMin;
    vec4 aabbMax;
    float zNear;
    float zFar;
    // (1, 1): the screen direction in NDC, as the thesis; half the viewport:
    // in pixels (--direction aligned).
    vec2 directionScale;
};
