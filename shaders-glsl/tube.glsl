// The 4-sided tube of thesis 5.3, built from the fibers' points as the
// vertices are pulled (gl_VertexIndex), instead of a mesh made on the CPU.
// Included after an interface that declares points[] and fibers[]
// (tubes.glsl, tube_probe.glsl); src/fibers/tubes.rs is its CPU twin.
//
// Consecutive segments share the ring of vertices at their joint. The ring
// lies in the plane that bisects the joint (a mitred joint): its corners
// are those of the leaving segment's square cross-section, slid along that
// segment onto the plane, where the arriving segment's corners also land
// because the frames are carried from segment to segment by parallel
// transport. So the tube is closed at every joint: no cracks.

struct TubeVertex {
    vec3 position;
    // The segment's direction at the fiber's ends; at a joint, the mean of
    // the two segments' (the strokes follow it).
    vec3 direction;
};

// How far a corner may slide along its segment, in radii: joints sharper
// than about 150 degrees are clamped (and may open slightly).
const float MITRE_LIMIT = 4.0;

vec3 decodeNormal(uint packed)
{
    vec2 e = unpackSnorm2x16(packed);
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) {
        vec2 s = vec2(e.x >= 0.0 ? 1.0 : -1.0, e.y >= 0.0 ? 1.0 : -1.0);
        n.xy = (1.0 - abs(e.yx)) * s;
    }
    return normalize(n);
}

// The unit directions of the segments arriving at and leaving point `ring`
// of a fiber whose `count` points start at points[first] (at the first
// point the leaving one, at the last the arriving one, for both).
void jointSegments(uint first, uint ring, uint count, out vec3 arriving, out vec3 leaving)
{
    uint i = first + ring;
    vec3 p = points[i].position;
    arriving = ring > 0u ? normalize(p - points[i - 1u].position)
                         : normalize(points[i + 1u].position - p);
    leaving = ring + 1u < count ? normalize(points[i + 1u].position - p) : arriving;
}

// The direction the strokes follow at a joint: the mean of its segments'.
vec3 jointDirection(vec3 arriving, vec3 leaving)
{
    vec3 mean = arriving + leaving;
    return dot(mean, mean) > 1e-12 ? normalize(mean) : leaving;
}

// Vertex `index` of the tube of fibers[fiber] (see TUBE_END_CAP).
TubeVertex tubeVertex(uint fiber, uint index, float radius)
{
    uint first = fibers[fiber].first;
    uint count = fibers[fiber].count;
    bool endCap = index >= TUBE_END_CAP;
    uint ring = endCap ? count - 1u : index / 4u;
    uint corner = endCap ? index - TUBE_END_CAP : index % 4u;
    uint i = first + ring;
    vec3 p = points[i].position;
    vec3 arriving, leaving;
    jointSegments(first, ring, count, arriving, leaving);
    // The frame of the leaving segment (of the arriving one at the last point).
    vec3 n = decodeNormal(points[i].normal);
    n = normalize(n - leaving * dot(n, leaving));
    vec3 b = cross(leaving, n);
    vec3 c = corner == 0u ? n : corner == 1u ? b : corner == 2u ? -n : -b;
    // Slide the corner along the segment onto the bisecting plane.
    vec3 bisector = arriving + leaving;
    float slide = -dot(c, bisector) / max(dot(leaving, bisector), 1e-6);
    slide = clamp(slide, -MITRE_LIMIT, MITRE_LIMIT);
    TubeVertex v;
    v.position = p + radius * (c + slide * leaving);
    v.direction = jointDirection(arriving, leaving);
    return v;
}
