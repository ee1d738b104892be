// Pass 3's rule for the slices (src/passes/slices.rs), beyond the thesis:
// a slice pixel that is not outline shows its colour, darkened by its
// ambient occlusion. Included after sweep_pencil.glsl.

bool isSlice(vec4 texel, vec4 dir)
{
    return texel.r >= SLICE_GREY && dir.z >= 0.0;
}

vec3 sliceColor(vec4 texel, vec4 dir)
{
    return (texel.rgb - SLICE_GREY) * occlusion(dir.w);
}
