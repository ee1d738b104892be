//! Every interface between Rust and the shaders, declared once, here.
//!
//! A push-constant or uniform block is a Rust struct declared with
//! `block!`: each field names its GLSL type, and the GLSL member takes the
//! field's name in camelCase (the thesis's names). An `Interface` lists a
//! pass's descriptor bindings in binding order (uniform block, sampled
//! images, storage images) and its push-constant block. From these the GLSL
//! of each interface is generated (`Interface::glsl`) and served to the
//! shaders as `#include "<name>.glsl"`, at build time (build.rs includes
//! this file) and when the viewer recompiles them; descriptor set layouts,
//! pipeline layouts and descriptor pools are derived from the same lists
//! (src/passes/mod.rs), and src/shaders/reflect.rs checks compiled SPIR-V
//! against them. Changing a parameter means changing its field here.
//!
//! This file is shared with build.rs, so it depends on bytemuck alone.

use bytemuck::{Pod, Zeroable};

#[macro_use]
#[path = "interface/layout.rs"]
mod layout;
pub use layout::*;

block! {
    /// The camera as the tube passes' vertex shaders read it (uniform,
    /// std140): the fixed-function matrices and the thesis's uniforms of
    /// pass 1.
    pub struct CameraUniform as "Camera" {
        pub model_view: [[f32; 4]; 4] => mat4,
        pub model_view_projection: [[f32; 4]; 4] => mat4,
        pub aabb_min: [f32; 4] => vec4,
        pub aabb_max: [f32; 4] => vec4,
        pub z_near: f32 => float,
        pub z_far: f32 => float,
        /// Multiplies the NDC direction: (1, 1) keeps NDC (the thesis), half
        /// the viewport gives pixels (--direction pixels).
        pub direction_scale: [f32; 2] => vec2,
        /// The tubes' radius in millimetres.
        pub tube_radius: f32 => float,
        /// How many times the random texture repeats over the bounding box.
        pub texture_scale: f32 => float,
        /// 1: a parallel projection (view rays along -z); 0: perspective
        /// (view rays from the origin). For round tubes' rays.
        pub parallel: f32 => float,
        pub _pad: f32 => float,
    }
}

block! {
    /// A fiber's point as the tube passes pull it (std430, 16 bytes): its
    /// position, and the normal of the tube's ring frame there, carried
    /// along the fiber by parallel transport, octahedral-encoded in two
    /// snorm16 (GLSL's packSnorm2x16). src/fibers/tubes.rs makes them.
    pub struct TubePoint as "TubePoint" {
        pub position: [f32; 3] => vec3,
        pub normal: u32 => uint,
    }
}

block! {
    /// A fiber's points in its batch's point buffer: `first` and `count`;
    /// a fiber's draw reads it at its `firstInstance`.
    pub struct FiberSpan as "FiberSpan" {
        pub first: u32 => uint,
        pub count: u32 => uint,
    }
}

block! {
    /// A tube vertex as the probe writes it (tube_probe.comp, for tests):
    /// position and direction, w unused.
    pub struct ProbeVertex as "ProbeVertex" {
        pub position: [f32; 4] => vec4,
        pub direction: [f32; 4] => vec4,
    }
}

block! {
    /// The probe's push constants: the radius, the fibers and the vertices
    /// it writes per fiber (4 per point, then the end cap's 4).
    pub struct ProbeParams as "Probe" {
        pub tube_radius: f32 => float,
        pub fiber_count: u32 => uint,
        pub stride: u32 => uint,
    }
}

/// The segments of a tube whose points one `ChunkBound` bounds (the last
/// chunk of a piece may have fewer).
pub const OCCLUSION_CHUNK: u32 = 16;

block! {
    /// The box of the points of `OCCLUSION_CHUNK` consecutive segments of
    /// a tube (std430): its centre and half its sides (xyz, w unused), the
    /// tubes' radius left out.
    pub struct ChunkBound as "ChunkBound" {
        pub centre: [f32; 4] => vec4,
        pub extent: [f32; 4] => vec4,
    }
}

block! {
    /// The chunks of a span's segments: `first` and `count` in its batch's
    /// chunk bounds.
    pub struct ChunkRange as "ChunkRange" {
        pub first: u32 => uint,
        pub count: u32 => uint,
    }
}

block! {
    /// VkDrawIndexedIndirectCommand, as the occlusion pass reads and writes it.
    pub struct DrawCommand as "DrawCommand" {
        pub index_count: u32 => uint,
        pub instance_count: u32 => uint,
        pub first_index: u32 => uint,
        pub vertex_offset: i32 => int,
        pub first_instance: u32 => uint,
    }
}

block! {
    /// The largest window depth of a tile of 16 x 16 pixels.
    pub struct TileDepth as "TileDepth" {
        pub depth: f32 => float,
    }
}

block! {
    /// The occlusion pass's push constants (shaders-glsl/occlusion_*.comp).
    pub struct OcclusionParams as "Occlusion" {
        /// The spans tested: `first_span..first_span + span_count`.
        pub first_span: u32 => uint,
        pub span_count: u32 => uint,
        /// The draws they belong to: `first_draw..first_draw + draw_count`.
        pub first_draw: u32 => uint,
        pub draw_count: u32 => uint,
        /// The depth slab culled now: the spans whose mean distance from
        /// the eye is in `nearest..farthest`, tested unless `tested` is 0
        /// (the first slab, with nothing drawn before it).
        pub nearest: f32 => float,
        pub farthest: f32 => float,
        pub tested: u32 => uint,
        /// How many tube radii a tube's vertices lie from its points at most.
        pub reach: f32 => float,
        /// The tiles across and down.
        pub tiles_wide: u32 => uint,
        pub tiles_high: u32 => uint,
        /// The depth's pixels across and down.
        pub width: u32 => uint,
        pub height: u32 => uint,
    }
}

/// The pixels along a side of an occlusion tile.
pub const OCCLUSION_TILE: u32 = 16;

/// A tube's vertex indices: `4 * ring + corner` for the rings along the
/// fiber, and `TUBE_END_CAP + corner` for the last ring seen from the end
/// cap (so that one index pattern serves fibers of every length).
pub const TUBE_END_CAP: u32 = 0x7fff_fff0;

block! {
    /// The tube passes' push constants: the level drawn, which the geometry
    /// pass keeps in G-buffer 1's w so that fused mode tells levels apart.
    pub struct LevelParams as "Level" {
        pub level: i32 => int,
        /// 1: G-buffer 0 keeps the fiber's direction (its absolute value,
        /// x and y) in g and b, its grey in r alone (--color-by direction);
        /// 0: the grey in r, g and b (the thesis).
        pub direction_colors: i32 => int,
    }
}

block! {
    /// The slice pass's push constants: the slice's rectangle in world
    /// millimetres, `origin + s * u + t * v` for s and t in 0..1 (w unused).
    pub struct SliceParams as "Slice" {
        pub origin: [f32; 4] => vec4,
        pub u: [f32; 4] => vec4,
        pub v: [f32; 4] => vec4,
    }
}

block! {
    /// The see-through slices' pass's push constants: how much of a
    /// slice's colour is mixed over what is behind it.
    pub struct SliceOverParams as "SliceOver" {
        pub opacity: f32 => float,
    }
}

/// What the slice pass adds to a slice's colour in G-buffer 0, so that no
/// fiber's sweep takes it for a darker grey (greys are at most 1) and pass
/// 3 tells a slice from a fiber by it.
pub const SLICE_GREY: f32 = 2.0;
/// The level the slice pass writes into G-buffer 1's w (background is -1,
/// fibers their level).
pub const SLICE_LEVEL: f32 = -2.0;

/// The constants of the passes that read what the slice pass wrote.
const SLICE_CONSTANTS: &[(&str, Constant)] =
    &[("SLICE_GREY", Constant::Float(SLICE_GREY)), ("SLICE_LEVEL", Constant::Float(SLICE_LEVEL))];

/// The grey outlines are drawn in with --color-by direction.
pub const GRAPHITE: f32 = 0.25;

/// The pencil style's rules of pass 3 (sweep_pencil.glsl), each a bit of
/// the sweep's `rules` push constant (`Settings::rules`); docs/PICTURES.md
/// measures what each moves.
pub mod rule {
    /// A pixel with no 8-neighbour of its level on its surface is drawn as
    /// its front-most neighbour.
    pub const LONE_PIXELS: i32 = 1;
    /// An outline pixel with no outline neighbour drawn as itself (a
    /// silhouette a pixel long) is drawn as a neighbour on its surface.
    pub const LONE_OUTLINES: i32 = 2;
    /// A pixel whose surface does not go on along its fiber for a pixel
    /// either way (the fiber runs pass) draws no stroke.
    pub const RUNS: i32 = 4;
    /// SSAO's factor averaged along the fiber's run on its surface.
    pub const RUN_SSAO: i32 = 8;
    /// A pixel off a run takes the mean SSAO factor of its neighbours on
    /// its surface.
    pub const OFF_RUN_SSAO: i32 = 16;
    /// A pixel on a run is darkened by SSAO no more than the least of its
    /// neighbours on its surface.
    pub const SSAO_CAP: i32 = 32;
    /// The sweep drags a dot only from a pixel with a run and where a
    /// neighbour on the surface drags it too (else the darkest dot that
    /// holds both).
    pub const SHARED_DOTS: i32 = 64;
    /// The sweep reads every pixel its line crosses within its reach, once
    /// (the thesis: the pixel at each step).
    pub const CROSSED_PIXELS: i32 = 128;
    /// The rules that read the fiber runs pass's output.
    pub const READ_RUNS: i32 = RUNS | RUN_SSAO | OFF_RUN_SSAO | SSAO_CAP | SHARED_DOTS;
}

/// The specialisation constants, declared once: the generated headers
/// declare each for the interfaces that take it, `Passes` sets them by
/// these declarations (`specialisation_data`), and src/shaders/reflect.rs
/// checks that a shader's are these.
pub const PENCIL_RULES: Specialisation = Specialisation { name: "pencilRules", id: 0, boolean: true, default: 0 };
/// The compute passes' workgroup size (x, y): 16, or 8 where a device takes no more.
pub const WORKGROUP_X: Specialisation =
    Specialisation { name: "gl_WorkGroupSize.x", id: 1, boolean: false, default: 16 };
pub const WORKGROUP_Y: Specialisation =
    Specialisation { name: "gl_WorkGroupSize.y", id: 2, boolean: false, default: 16 };
/// The side again, for pass 2's tiles (an operator applied to the
/// workgroup size cannot be reflected).
pub const TILE: Specialisation = Specialisation { name: "TILE", id: 3, boolean: false, default: 16 };
/// Whether pass 2's kernelSize is the constant SPECIALISED_kernelSize (so
/// that a compiler can unroll the 5x5 or 7x7 loops; on unless
/// FIBERPENCIL_SPECIALISE_KERNEL=0), and its value.
pub const SPECIALISE_KERNEL: Specialisation =
    Specialisation { name: "SPECIALISE_kernelSize", id: 4, boolean: true, default: 0 };
pub const SPECIALISED_KERNEL: Specialisation =
    Specialisation { name: "SPECIALISED_kernelSize", id: 5, boolean: false, default: 0 };
/// A pass's one source as its fused mode's pipeline (`PassDesc::fused`).
pub const FUSED: Specialisation = Specialisation { name: "FUSED", id: 6, boolean: true, default: 0 };

pub const SPECIALISATIONS: [Specialisation; 7] =
    [PENCIL_RULES, WORKGROUP_X, WORKGROUP_Y, TILE, SPECIALISE_KERNEL, SPECIALISED_KERNEL, FUSED];

/// The specialisation data of a pipeline: `values` at their constants'
/// ids, the others' defaults (as 32-bit words, bools 0 or 1).
pub fn specialisation_data(values: &[(Specialisation, u32)]) -> Vec<u32> {
    let mut data: Vec<u32> = SPECIALISATIONS.iter().map(|s| s.default as u32).collect();
    for (s, v) in values {
        data[s.id as usize] = *v;
    }
    data
}

/// The largest half kernel (7x7): pass 2's compute tiles hold this apron.
pub const APRON: i32 = 3;

/// The constants of pass 3 and the fiber runs pass (which share
/// sweep_pencil.glsl): the slices' and the outlines' graphite, whether the
/// pipeline has the pencil style's rules and each rule's bit; then `$more`.
macro_rules! sweep_constants {
    ($($more:expr),*) => {
        &[
            ("SLICE_GREY", Constant::Float(SLICE_GREY)),
            ("SLICE_LEVEL", Constant::Float(SLICE_LEVEL)),
            ("GRAPHITE", Constant::Float(GRAPHITE)),
            ("pencilRules", Constant::Spec(PENCIL_RULES)),
            ("RULE_LONE_PIXELS", Constant::Int(rule::LONE_PIXELS)),
            ("RULE_LONE_OUTLINES", Constant::Int(rule::LONE_OUTLINES)),
            ("RULE_RUNS", Constant::Int(rule::RUNS)),
            ("RULE_RUN_SSAO", Constant::Int(rule::RUN_SSAO)),
            ("RULE_OFF_RUN_SSAO", Constant::Int(rule::OFF_RUN_SSAO)),
            ("RULE_SSAO_CAP", Constant::Int(rule::SSAO_CAP)),
            ("RULE_SHARED_DOTS", Constant::Int(rule::SHARED_DOTS)),
            ("RULE_CROSSED_PIXELS", Constant::Int(rule::CROSSED_PIXELS)),
            ("RULES_READ_RUNS", Constant::Int(rule::READ_RUNS)),
            $($more),*
        ]
    };
}

const SWEEP_CONSTANTS: &[(&str, Constant)] = sweep_constants!();

/// Pass 3's as a compute shader: its workgroups too.
const SWEEP_COMPUTE_CONSTANTS: &[(&str, Constant)] =
    sweep_constants!(("workgroup", Constant::Workgroup(WORKGROUP_X, WORKGROUP_Y)));

block! {
    /// Pass 2's push constants, named as in the thesis.
    pub struct NeighbourhoodParams as "Params" {
        pub screen_width: f32 => float,
        pub screen_height: f32 => float,
        /// Half the neighbourhood: 2 for 5x5, 3 for 7x7.
        pub kernel_size: i32 => int,
        pub depth_threshold: f32 => float,
        pub outline_size: i32 => int,
        pub outline_depth_threshold: f32 => float,
        pub ssao_depth_threshold: f32 => float,
        pub ssao_min_depth_distance: f32 => float,
        pub ssao_max_depth_distance: f32 => float,
        /// 1: neighbours' directions flipped to agree in sign with the
        /// centre's before summing (--direction aligned); 0: summed as they
        /// are (the thesis).
        pub align_directions: i32 => int,
        /// 1: SSAO reads occluderTex (--ssao global); 0: G-buffer 0 itself.
        pub global_occluders: i32 => int,
        /// Fused mode: 1, a neighbour of another level nearer at all makes
        /// an outline, as each level's own G-buffer does in thesis mode; 0,
        /// only a jump beyond the outline threshold does (the pencil style).
        pub level_outlines: i32 => int,
    }
}

block! {
    /// What both sweeps' push constants start with, named as in the thesis.
    pub struct SweepCommon as "SweepCommon" {
        pub screen_width: f32 => float,
        pub screen_height: f32 => float,
        /// The sweep's half length in steps: the kernel's half size (the
        /// thesis), or the pencil style's own stroke length.
        pub kernel_size: i32 => int,
        pub depth_threshold: f32 => float,
        pub ssao_enabled: i32 => int,
        /// Pixels per sweep step: 1 (the thesis), or the zoom, so that
        /// strokes keep their length on the model (--strokes model).
        pub sweep_step: f32 => float,
        /// How much of the level's colour tints the tube where no stroke
        /// falls: 0 leaves it white (the thesis).
        pub wash: f32 => float,
        /// How much a dragged grey lightens towards white per step along the
        /// stroke: 0 not at all (the thesis); the pencil style's taper over
        /// kernelSize + 1, so that it reaches white a step past the end.
        pub taper_step: f32 => float,
        /// The pencil style's rules that pass 3 takes, a bit each
        /// (`rule`); 0: none (the thesis).
        pub rules: i32 => int,
        /// How much of SSAO's darkening is applied: 1 all of it (the thesis).
        pub ssao_strength: f32 => float,
        /// 1: a fiber pixel takes its fiber's direction from G-buffer 0's
        /// g and b (absolute, RAS+) as its colour instead of its level's,
        /// and outlines are graphite grey (--color-by direction); 0: the
        /// level's colour (the thesis).
        pub direction_colors: i32 => int,
        /// To a 16-byte multiple, where the level colours start.
        pub _pad: [i32; 1] => int[1],
    }
}

block! {
    /// Pass 3's push constants in thesis mode: one level's colour.
    pub struct SweepParams as "Params" {
        pub common: SweepCommon => embed,
        pub uncertain_color: [f32; 4] => vec4,
    }
}

/// The most uncertainty levels a scene has: the fused sweep's push
/// constants hold a colour for each.
pub const MAX_LEVELS: usize = 4;

block! {
    /// Pass 3's push constants in fused mode: every level's colour (as
    /// many as there can be levels: a MAX_LEVELS other than the GLSL array's
    /// 4 fails the layout check when the headers are generated).
    pub struct FusedSweepParams as "Params" {
        pub common: SweepCommon => embed,
        pub level_colors: [[f32; 4]; MAX_LEVELS] => vec4[4],
    }
}

const TUBE_BUFFERS: &[StorageBuffer] = &[
    StorageBuffer {
        block: "Points",
        array: "points",
        element: block::<TubePoint>(),
        read_only: true,
        about: "the points of a batch of fibers, each fiber's in a row",
    },
    StorageBuffer {
        block: "Fibers",
        array: "fibers",
        element: block::<FiberSpan>(),
        read_only: true,
        about: "where each fiber of the batch starts in points, and its length",
    },
];

/// The tube passes: geometry (pass 1), the occluder pre-pass, the floor.
/// Their vertex shaders pull the tubes from the points (shaders-glsl/tube.glsl).
pub const TUBES: Interface = Interface {
    name: "tubes",
    uniform: Some(block::<CameraUniform>()),
    sampled: &[("rndTexture", "the level's compressed random 3D texture (thesis 5.4)")],
    storage: &[],
    buffers: TUBE_BUFFERS,
    push: Some(block::<LevelParams>()),
    constants: &[("TUBE_END_CAP", Constant::Uint(TUBE_END_CAP))],
};

/// The tube probe (tube_probe.comp): the vertices the tube passes make,
/// written out for the tests to compare with the CPU's.
pub const TUBE_PROBE: Interface = Interface {
    name: "tube_probe",
    uniform: None,
    sampled: &[],
    storage: &[],
    buffers: &[
        TUBE_BUFFERS[0],
        TUBE_BUFFERS[1],
        StorageBuffer {
            block: "Probe",
            array: "probe",
            element: block::<ProbeVertex>(),
            read_only: false,
            about: "each fiber's vertices, `stride` per fiber",
        },
    ],
    push: Some(block::<ProbeParams>()),
    constants: &[("TUBE_END_CAP", Constant::Uint(TUBE_END_CAP))],
};

/// The occlusion pass: the largest depth of each tile of the geometry
/// pass's depth (occlusion_tiles.comp), and the spans of one depth slab
/// whose bound is behind every tile it covers left out of the draws
/// (occlusion_cull.comp): src/frame/occlusion.rs.
pub const OCCLUSION: Interface = Interface {
    name: "occlusion",
    uniform: Some(block::<CameraUniform>()),
    sampled: &[("depthTex", "the geometry pass's depth so far")],
    storage: &[],
    buffers: &[
        TUBE_BUFFERS[1],
        StorageBuffer {
            block: "Chunks",
            array: "chunks",
            element: block::<ChunkBound>(),
            read_only: true,
            about: "the box of each chunk of the batch's tubes, piece by piece",
        },
        StorageBuffer {
            block: "SpanChunks",
            array: "spanChunks",
            element: block::<ChunkRange>(),
            read_only: true,
            about: "the chunks of each span",
        },
        StorageBuffer {
            block: "Draws",
            array: "draws",
            element: block::<DrawCommand>(),
            read_only: true,
            about: "the batch's draws of every span",
        },
        StorageBuffer {
            block: "Tiles",
            array: "tiles",
            element: block::<TileDepth>(),
            read_only: false,
            about: "the largest depth of each tile, row by row",
        },
        StorageBuffer {
            block: "CulledDraws",
            array: "culledDraws",
            element: block::<DrawCommand>(),
            read_only: false,
            about: "the draws, each with the instances of its spans kept",
        },
        StorageBuffer {
            block: "CulledFibers",
            array: "culledFibers",
            element: block::<FiberSpan>(),
            read_only: false,
            about: "the spans kept, each at its draw's first instance and on",
        },
    ],
    push: Some(block::<OcclusionParams>()),
    constants: &[("OCCLUSION_TILE", Constant::Uint(OCCLUSION_TILE))],
};

/// The slice pass: a slice of a volume as a textured rectangle into the
/// G-buffers, before each geometry pass (src/passes/slices.rs).
pub const SLICES: Interface = Interface {
    name: "slices",
    uniform: Some(block::<CameraUniform>()),
    sampled: &[("sliceTexture", "the slice's image, colour premultiplied by alpha (0: no data)")],
    storage: &[],
    buffers: &[],
    push: Some(block::<SliceParams>()),
    constants: SLICE_CONSTANTS,
};

/// See-through slices (src/passes/slices.rs): the nearest slice's colour
/// mixed by its opacity over the finished picture where no fiber is in
/// front of it.
pub const SLICES_OVER: Interface = Interface {
    name: "slices_over",
    uniform: None,
    sampled: &[
        ("sliceLayer", "the slice layer: the nearest slice's colour (rgb) and window depth (w, 1 where none)"),
        ("fiberDepth", "the window depth of what the sweeps drew (1 where nothing)"),
    ],
    storage: &[Storage { name: "finalColor", format: "rgba8", write_only: false, about: "the final image" }],
    buffers: &[],
    push: Some(block::<SliceOverParams>()),
    constants: &[("workgroup", Constant::Workgroup(WORKGROUP_X, WORKGROUP_Y))],
};

const NEIGHBOURHOOD_INPUTS: &[(&str, &str)] = &[
    ("depthTex", "G-buffer 0: grey (rgb), linear depth (w)"),
    ("directionTex", "G-buffer 1: screen direction (xy), window depth (z), level (w)"),
    ("occluderTex", "where SSAO finds its occluders: G-buffer 0, or the occluder pre-pass (--ssao global)"),
];

/// Pass 2 as a fragment shader, per level or fused.
pub const NEIGHBOURHOOD: Interface = Interface {
    name: "neighbourhood",
    uniform: None,
    sampled: NEIGHBOURHOOD_INPUTS,
    storage: &[],
    buffers: &[],
    push: Some(block::<NeighbourhoodParams>()),
    constants: NEIGHBOURHOOD_CONSTANTS,
};

/// Pass 2's constants: the slices', kernelSize specialised, and fused mode.
const NEIGHBOURHOOD_CONSTANTS: &[(&str, Constant)] = &[
    ("SLICE_GREY", Constant::Float(SLICE_GREY)),
    ("SLICE_LEVEL", Constant::Float(SLICE_LEVEL)),
    ("kernelSize", Constant::Specialised { switch: SPECIALISE_KERNEL, value: SPECIALISED_KERNEL }),
    ("FUSED", Constant::Spec(FUSED)),
];

/// Pass 2's as a compute shader: its workgroups and tiles too.
const NEIGHBOURHOOD_COMPUTE_CONSTANTS: &[(&str, Constant)] = &[
    ("SLICE_GREY", Constant::Float(SLICE_GREY)),
    ("SLICE_LEVEL", Constant::Float(SLICE_LEVEL)),
    ("kernelSize", Constant::Specialised { switch: SPECIALISE_KERNEL, value: SPECIALISED_KERNEL }),
    ("FUSED", Constant::Spec(FUSED)),
    ("workgroup", Constant::Workgroup(WORKGROUP_X, WORKGROUP_Y)),
    ("TILE", Constant::Spec(TILE)),
    ("APRON", Constant::Int(APRON)),
];

/// Pass 2 as a compute shader (--post compute).
pub const NEIGHBOURHOOD_COMPUTE: Interface = Interface {
    name: "neighbourhood_compute",
    storage: &[Storage {
        name: "neighbourhoodOut",
        format: "rgba32f",
        write_only: true,
        about: "pass 2's output (Table 5.2)",
    }],
    constants: NEIGHBOURHOOD_COMPUTE_CONSTANTS,
    ..NEIGHBOURHOOD
};

const SWEEP_INPUTS: &[(&str, &str)] = &[
    (
        "colorTex",
        "G-buffer 0: grey (rgb; with directionColors r, and the direction's |x| and |y| in g and b), linear depth (w)",
    ),
    ("directionTex", "pass 2's output: mean direction (xy), depth or -outline depth (z), AO (w)"),
    ("levelTex", "G-buffer 1, whose w is the level (read in fused mode)"),
    ("runTex", "the fiber runs pass's output: 1 where the pixel has a fiber run (x), SSAO's factor along it (y)"),
];

/// The fiber runs pass (the pencil style's, between passes 2 and 3), per
/// level or fused: it reads what pass 3 reads, less its own output.
pub const RUNS: Interface = Interface {
    name: "runs",
    uniform: None,
    sampled: SWEEP_INPUTS.split_at(3).0,
    storage: &[],
    buffers: &[],
    push: Some(block::<SweepCommon>()),
    constants: SWEEP_CONSTANTS,
};

const SWEEP_STORAGE: &[Storage] = &[
    Storage { name: "finalColor", format: "rgba8", write_only: false, about: "the final image" },
    Storage { name: "finalDepth", format: "r32f", write_only: false, about: "the compute sweep's own depth" },
];

/// Pass 3 as a fragment shader, per level.
pub const SWEEP: Interface = Interface {
    name: "sweep",
    uniform: None,
    sampled: SWEEP_INPUTS,
    storage: &[],
    buffers: &[],
    push: Some(block::<SweepParams>()),
    constants: SWEEP_CONSTANTS,
};

/// Pass 3 as a fragment shader, fused mode.
pub const SWEEP_FUSED: Interface = Interface { name: "sweep_fused", push: Some(block::<FusedSweepParams>()), ..SWEEP };

/// Pass 3 as a compute shader, per level.
pub const SWEEP_COMPUTE: Interface =
    Interface { name: "sweep_compute", storage: SWEEP_STORAGE, constants: SWEEP_COMPUTE_CONSTANTS, ..SWEEP };

/// Pass 3 as a compute shader, fused mode.
pub const SWEEP_FUSED_COMPUTE: Interface = Interface {
    name: "sweep_fused_compute",
    storage: SWEEP_STORAGE,
    constants: SWEEP_COMPUTE_CONSTANTS,
    ..SWEEP_FUSED
};

pub const INTERFACES: [&Interface; 12] = [
    &TUBES,
    &TUBE_PROBE,
    &OCCLUSION,
    &SLICES,
    &SLICES_OVER,
    &NEIGHBOURHOOD,
    &NEIGHBOURHOOD_COMPUTE,
    &RUNS,
    &SWEEP,
    &SWEEP_FUSED,
    &SWEEP_COMPUTE,
    &SWEEP_FUSED_COMPUTE,
];

/// Every interface's GLSL as (include name, text); fails where a block's
/// Rust layout is not the one GLSL gives it.
pub fn headers() -> Result<Vec<(String, String)>, String> {
    let mut headers = Vec::new();
    for i in INTERFACES {
        for b in i.uniform.iter().chain(&i.push) {
            b.check_layout()?;
        }
        for b in i.buffers {
            b.element.check_array_layout()?;
        }
        headers.push((i.include_name(), i.glsl()));
    }
    Ok(headers)
}

#[cfg(test)]
mod tests {
    use super::*;

    block! {
        /// A vec4 straight after a float: GLSL aligns it to 16, Rust does not.
        pub struct Unpadded as "Unpadded" {
            pub a: f32 => float,
            pub v: [f32; 4] => vec4,
        }
    }

    #[test]
    fn layouts_glsl_would_change_are_rejected() {
        let err = block::<Unpadded>().check_layout().unwrap_err();
        assert_eq!(err, "Unpadded.v: Rust puts 16 bytes at byte 4, GLSL 16 bytes at byte 16");
        for b in INTERFACES.iter().flat_map(|i| i.uniform.iter().chain(&i.push)) {
            b.check_layout().unwrap();
        }
        // Embedded blocks keep their path in Rust and their GLSL name.
        let sweep = block::<FusedSweepParams>();
        let members = (sweep.members)(0);
        assert_eq!(members[5].rust_name, "common.sweep_step");
        assert_eq!((members[6].glsl_name.as_str(), members[6].offset), ("wash", 24));
        let colors = members.last().unwrap();
        assert_eq!((colors.glsl_name.as_str(), colors.array, colors.offset), ("levelColors", Some(4), 48));
        assert_eq!(camel_case("ssao_min_depth_distance"), "ssaoMinDepthDistance");
    }
}
