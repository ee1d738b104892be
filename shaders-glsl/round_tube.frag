#version 450
// Pass 1 with round tubes (round_tube.vert): the fragment's view ray
// against its segment's capsule; on the surface, what pass 1 writes at
// that point of a real tube (tube_gbuffer.glsl): the texture's grey there,
// its linear depth, its window depth (written here: the quad lies in
// front of the capsule, so depth only grows) and the screen direction.

#include "tubes.glsl"

layout(location = 0) in vec3 quadPoint;
layout(location = 1) flat in vec3 viewStart;
layout(location = 2) flat in vec3 viewEnd;
layout(location = 3) flat in vec3 worldStart;
layout(location = 4) flat in vec4 directions;
layout(location = 5) flat in vec3 worldDirectionStart;
layout(location = 6) flat in vec3 worldDirectionEnd;

layout(location = 0) out vec4 fragData0;
layout(location = 1) out vec4 fragData1;
layout(depth_greater) out float gl_FragDepth;

#include "tube_gbuffer.glsl"

// The first point where the ray from `o` along unit `d` meets the capsule
// of radius r about the segment a to b: false where it misses; else its
// distance t along the ray and how far along the segment it lies, h (0 to
// 1). Written with cross products, so that no term is a difference of
// squares of the view's distances.
bool capsule(vec3 o, vec3 d, vec3 a, vec3 b, float r, out float t, out float h)
{
    vec3 ba = b - a;
    vec3 oa = o - a;
    float baba = dot(ba, ba);
    vec3 bd = cross(ba, d);
    vec3 bo = cross(ba, oa);
    float bdbd = dot(bd, bd);
    // The side: points r from the axis (|ba x (o + t d - a)| = r |ba|),
    // between the ends.
    if(bdbd > 1e-12 * baba){
        vec3 x = cross(bd, bo);
        float disc = bdbd * r * r * baba - dot(x, x);
        if(disc >= 0.0){
            t = (-dot(bd, bo) - sqrt(disc)) / bdbd;
            float y = dot(ba, oa + t * d);
            if(y >= 0.0 && y <= baba){
                h = y / baba;
                return true;
            }
        }
    }
    // Else the nearer of the ends' spheres.
    t = 1e30;
    h = 0.0;
    for(int end = 0; end <= 1; end++){
        vec3 oc = o - (end == 0 ? a : b);
        float along = -dot(d, oc);
        vec3 off = oc + along * d;
        float inside = r * r - dot(off, off);
        if(inside >= 0.0 && along - sqrt(inside) < t){
            t = along - sqrt(inside);
            h = float(end);
        }
    }
    return t < 1e30;
}

void main(void)
{
    vec3 o = parallel == 1.0 ? vec3(quadPoint.xy, 0.0) : vec3(0.0);
    vec3 d = parallel == 1.0 ? vec3(0.0, 0.0, -1.0) : normalize(quadPoint);
    float t, h;
    if(!capsule(o, d, viewStart, viewEnd, tubeRadius, t, h))
        discard;
    vec3 hit = o + t * d;
    // A capsule through the near plane: what lies before it is not drawn.
    if(-hit.z < zNear)
        discard;
    vec3 world = worldStart + transpose(mat3(modelView)) * (hit - viewStart);
    vec4 texCoord;
    texCoord.w = (-hit.z - zNear) / (zFar - zNear);
    texCoord.xyz = (world - aabbMin.xyz) / (aabbMax.xyz - aabbMin.xyz) * textureScale;
    vec4 clip = modelViewProjection * vec4(world, 1.0);
    float depth = clip.z / clip.w;
    gl_FragDepth = depth;
    writeGBuffers(texCoord, mix(directions.xy, directions.zw, h),
        mix(worldDirectionStart, worldDirectionEnd, h), depth);
}
