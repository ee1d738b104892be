#version 450
// Pass 1 with round tubes (--tubes round): each segment of a fiber one quad
// facing the camera, expanded from the same points as the sided tubes
// (tube.glsl); round_tube.frag intersects each fragment's view ray with
// the segment's capsule (a cylinder of tubeRadius with a sphere at either
// end, so that consecutive segments join without gaps). Vertex 4s + c is
// corner c of segment s: at its end (bit 0), on its side (bit 1).
//
// The quad covers the capsule's picture: at each end, a square about the
// end across the view ray, as wide as the widest sphere of the capsule is
// seen (under perspective, the one nearest the eye: a sphere of radius r
// at distance d is seen within r / sqrt(d^2 - r^2) of its centre). Then
// each corner slides along its own ray, which keeps it where it is on
// screen, to in front of every point of the capsule: to the distance of
// the segment's nearest point less the radius (in parallel, to the plane
// before the nearer end). So the quad lies in front of the capsule, and
// the fragment shader, which writes the surface's depth, declares
// depth_greater: a fragment whose quad is behind what is drawn fails the
// early depth test too.

#include "tubes.glsl"
#include "tube.glsl"

// The quad's point in view space, which the fragment's view ray crosses.
layout(location = 0) out vec3 quadPoint;
// The segment's ends in view space, its start in the world.
layout(location = 1) flat out vec3 viewStart;
layout(location = 2) flat out vec3 viewEnd;
layout(location = 3) flat out vec3 worldStart;
// The screen directions at its ends (xy, zw), as pass 1 computes them at a
// sided tube's vertices (geometry.vert).
layout(location = 4) flat out vec4 directions;
// The fiber's direction at its ends, for --color-by direction.
layout(location = 5) flat out vec3 worldDirectionStart;
layout(location = 6) flat out vec3 worldDirectionEnd;

// The screen direction of `d` at `p`, as geometry.vert's.
vec2 screenDirection(vec3 p, vec3 d)
{
    vec4 position1 = modelViewProjection * vec4(p, 1.0);
    vec4 position2 = modelViewProjection * vec4(p + d, 1.0);
    vec2 screen = (position2.xy/position2.w - position1.xy/position1.w) * directionScale;
    return dot(screen, screen) > 0.0 ? normalize(screen) : vec2(0.0);
}

void main(void)
{
    uint segment = uint(gl_VertexIndex) / 4u;
    uint corner = uint(gl_VertexIndex) % 4u;
    uint first = fibers[gl_InstanceIndex].first;
    uint count = fibers[gl_InstanceIndex].count;
    vec3 p0 = points[first + segment].position;
    vec3 p1 = points[first + segment + 1u].position;
    vec3 arriving, leaving;
    jointSegments(first, segment, count, arriving, leaving);
    worldDirectionStart = jointDirection(arriving, leaving);
    jointSegments(first, segment + 1u, count, arriving, leaving);
    worldDirectionEnd = jointDirection(arriving, leaving);
    directions = vec4(screenDirection(p0, worldDirectionStart), screenDirection(p1, worldDirectionEnd));
    worldStart = p0;
    viewStart = (modelView * vec4(p0, 1.0)).xyz;
    viewEnd = (modelView * vec4(p1, 1.0)).xyz;

    bool atEnd = (corner & 1u) == 1u;
    vec3 centre = atEnd ? viewEnd : viewStart;
    vec3 axis = viewEnd - viewStart;
    bool orthographic = parallel == 1.0;
    vec3 ray = orthographic ? vec3(0.0, 0.0, -1.0) : normalize(centre);
    // The segment's nearest point to the eye, and how wide (in radians, or
    // in parallel in millimetres) its widest sphere is seen, with a margin.
    float nearest = length(viewStart + axis * clamp(-dot(viewStart, axis) / max(dot(axis, axis), 1e-30), 0.0, 1.0));
    float r2 = tubeRadius * tubeRadius;
    float reach = 1.01 * tubeRadius * (orthographic ? 1.0 : inversesqrt(max(nearest * nearest - r2, 0.01 * r2)));
    vec3 along = axis - ray * dot(axis, ray);
    // A segment along the view ray: any direction across it.
    if(dot(along, along) <= 1e-8 * dot(axis, axis))
        along = abs(ray.x) < 0.9 ? cross(ray, vec3(1.0, 0.0, 0.0)) : cross(ray, vec3(0.0, 1.0, 0.0));
    along = normalize(along);
    vec3 across = cross(ray, along);
    float side = (corner & 2u) == 0u ? -1.0 : 1.0;
    vec3 offset = (atEnd ? 1.0 : -1.0) * along + side * across;
    if(orthographic){
        quadPoint = centre + tubeRadius * 1.01 * offset;
        quadPoint.z = max(viewStart.z, viewEnd.z) + 1.01 * tubeRadius;
    }else{
        vec3 onScreen = normalize(centre + length(centre) * reach * offset);
        // In front of the capsule, but not before the near plane.
        float distance = max(nearest - 1.01 * tubeRadius, zNear / max(-onScreen.z, 1e-6));
        quadPoint = onScreen * distance;
    }
    // The view is rigid: the world point is its rotation's transpose of the view point less the translation.
    vec3 world = transpose(mat3(modelView)) * (quadPoint - modelView[3].xyz);
    gl_Position = modelViewProjection * vec4(world, 1.0);
}
