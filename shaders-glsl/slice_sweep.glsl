// Pass 3's rule for the slices (src/passes/slices.rs), beyond the thesis:
// a slice pixel that is not outline shows its colour, darkened by its
// ambient occlusion. Included after an interface that declares SLICE_GREY
// and ssaoEnabled (the sweep headers).

bool isSlice(vec4 texel, vec4 dir)
{
    return texel.r >= SLICE_GREY && dir.z >= 0.0;
}

vec3 sliceColor(vec4 texel, vec4 dir)
{
    vec3 slice = texel.rgb - SLICE_GREY;
    return ssaoEnabled == 1 ? slice * dir.w : slice;
}
