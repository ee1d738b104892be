//! Rust and the shaders agree through one declaration per interface
//! (src/shaders/interface.rs); the reflection check fails as soon as either
//! side changes alone. Needs no GPU.

use fiberpencil::passes::PassId;
use fiberpencil::shaders::compile::compile_dir;
use fiberpencil::shaders::interface::{self, BlockRef, Interface, Member, NEIGHBOURHOOD};
use fiberpencil::shaders::{reflect, source_dir, Shaders};

#[test]
fn every_built_in_shader_agrees_with_its_pass_interface() {
    let shaders = Shaders::builtin();
    let mut checked = 0;
    for id in PassId::ALL {
        let desc = id.desc();
        for shader in desc.program.shaders() {
            reflect::check(shader, shaders.get(shader), desc.interface).unwrap();
            checked += 1;
        }
    }
    assert_eq!(checked, 27, "every pass's shaders were checked");
    reflect::check("tube_probe.comp", shaders.get("tube_probe.comp"), &interface::TUBE_PROBE).unwrap();
    // The generated GLSL is the thesis's declarations, bound in order.
    let glsl = NEIGHBOURHOOD.glsl();
    for line in [
        "layout(set = 0, binding = 0) uniform sampler2D depthTex;",
        "layout(set = 0, binding = 2) uniform sampler2D occluderTex;",
        "layout(push_constant) uniform Params {",
        "    int kernelSize;",
        "    float ssaoMaxDepthDistance;",
    ] {
        assert!(glsl.contains(line), "{line:?} not in\n{glsl}");
    }
    assert!(interface::headers().is_ok());
}

/// The members of NeighbourhoodParams with `kernel_size` as a float.
fn kernel_size_as_float(base: usize) -> Vec<Member> {
    let mut members = (NEIGHBOURHOOD.push.unwrap().members)(base);
    let kernel = members.iter_mut().find(|m| m.glsl_name == "kernelSize").unwrap();
    kernel.glsl_type = "float";
    members
}

/// The members of NeighbourhoodParams with one more at the end.
fn one_more_field(base: usize) -> Vec<Member> {
    let mut members = (NEIGHBOURHOOD.push.unwrap().members)(base);
    members.push(Member::new("strength", "float", None, 44, 4));
    members
}

#[test]
fn a_push_constant_changed_on_the_rust_side_only_is_caught() {
    let shaders = Shaders::builtin();
    let spirv = shaders.get("neighbourhood.frag");
    let original = NEIGHBOURHOOD.push.unwrap();
    for (members, want) in [
        (
            kernel_size_as_float as fn(usize) -> Vec<Member>,
            "push constant kernelSize is int, NeighbourhoodParams.kernel_size is float",
        ),
        (one_more_field, "its push constants lack strength"),
    ] {
        let changed =
            Interface { push: Some(BlockRef { members, size: original.size + 4, ..original }), ..NEIGHBOURHOOD };
        let err = reflect::check("neighbourhood.frag", spirv, &changed).unwrap_err();
        assert!(err.contains(want), "{err}");
    }
    // A binding renamed on the Rust side only.
    let renamed = Interface { sampled: &[("depthTex", ""), ("directionTex", ""), ("occluders", "")], ..NEIGHBOURHOOD };
    let err = reflect::check("neighbourhood.frag", spirv, &renamed).unwrap_err();
    assert!(err.contains("binding 2 is occluderTex, the neighbourhood interface calls it occluders"), "{err}");
}

/// The members of TubePoint with the normal as a float.
fn normal_as_float(base: usize) -> Vec<Member> {
    let mut members = (interface::TUBES.buffers[0].element.members)(base);
    members[1].glsl_type = "float";
    members
}

#[test]
fn a_storage_buffer_element_changed_on_the_rust_side_only_is_caught() {
    let shaders = Shaders::builtin();
    let tubes = interface::TUBES;
    let mut buffers = tubes.buffers.to_vec();
    buffers[0].element = BlockRef { members: normal_as_float, ..buffers[0].element };
    let changed = Interface { buffers: Box::leak(buffers.into_boxed_slice()), ..tubes };
    let err = reflect::check("geometry.vert", shaders.get("geometry.vert"), &changed).unwrap_err();
    assert!(err.contains("Points element normal is uint, TubePoint.normal is float"), "{err}");
    // The generated GLSL declares the element and the buffer, bound after the texture.
    let glsl = tubes.glsl();
    for line in [
        "const uint TUBE_END_CAP = 0x7ffffff0u;",
        "struct TubePoint {\n    vec3 position;\n    uint normal;\n};",
        "layout(std430, set = 0, binding = 2) readonly buffer Points {\n    TubePoint points[];\n};",
    ] {
        assert!(glsl.contains(line), "{line:?} not in\n{glsl}");
    }
}

#[test]
fn a_push_constant_changed_in_a_shader_only_is_caught() {
    let dir = std::env::temp_dir().join(format!("fiberpencil-interfaces-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let source = std::fs::read_to_string(source_dir().join("neighbourhood.frag")).unwrap();
    // The generated block, copied into the shader with two members swapped.
    let block = NEIGHBOURHOOD.glsl();
    let declared = block.replace(
        "    float depthThreshold;\n    int outlineSize;\n",
        "    int outlineSize;\n    float depthThreshold;\n",
    );
    assert_ne!(declared, block);
    std::fs::write(dir.join("neighbourhood.frag"), source.replace("#include \"neighbourhood.glsl\"", &declared))
        .unwrap();
    // The pass's one source, which the entry point includes.
    std::fs::copy(source_dir().join("neighbourhood_pass.glsl"), dir.join("neighbourhood_pass.glsl")).unwrap();
    let compiled = compile_dir(&dir, &interface::headers().unwrap()).unwrap();
    let err = reflect::check("neighbourhood.frag", &compiled[0].1, &NEIGHBOURHOOD).unwrap_err();
    assert!(
        err.contains("push constant outlineSize is at byte 12, NeighbourhoodParams.outline_size at byte 16"),
        "{err}"
    );
    assert!(err.contains("push constant depthThreshold is at byte 16"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_architecture_doc_shows_the_plans_the_renderer_makes() {
    use ash::vk::Extent2D;
    use fiberpencil::frame::plan::Plan;
    use fiberpencil::scene::Drawn;
    use fiberpencil::settings::{Mode, Post, Settings};
    let doc =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/ARCHITECTURE.md")).unwrap();
    let levels = [Drawn { index: 0, color: [0.0; 3] }, Drawn { index: 1, color: [0.0; 3] }];
    let size = Extent2D { width: 1380, height: 900 };
    let thesis = Plan::frame(&Settings::default(), &levels, size, 1.0, None);
    let fused = Settings { mode: Mode::Fused, post: Post::Compute, ..Settings::pencil() };
    let slices = Plan::frame(&Settings::default(), &levels[..1], size, 1.0, Some(1.0));
    for plan in [thesis, Plan::frame(&fused, &levels, size, 1.0, None), slices] {
        assert!(doc.contains(&plan.to_string()), "docs/ARCHITECTURE.md lacks this plan:\n{plan}");
    }
    assert!(doc.contains(&interface::SWEEP.glsl()), "docs/ARCHITECTURE.md shows another sweep interface");
}

/// `entry` of shaders-glsl/ compiled in a folder of its own, with `include`
/// (an interface's generated header) written into it as `edit` changes it;
/// the shaders' other includes copied beside it.
fn compiled_with_header(dir_name: &str, entry: &str, include: &str, edit: impl Fn(&str) -> String) -> Vec<u8> {
    let dir = std::env::temp_dir().join(format!("fiberpencil-interfaces-{dir_name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir(source_dir()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "glsl") {
            std::fs::copy(&path, dir.join(path.file_name().unwrap())).unwrap();
        }
    }
    let header = interface::headers().unwrap().into_iter().find(|(n, _)| n == include).unwrap().1;
    let source = std::fs::read_to_string(source_dir().join(entry)).unwrap();
    let edited = edit(&header);
    assert_ne!(edited, header, "the edit changed nothing");
    std::fs::write(dir.join(entry), source.replace(&format!("#include \"{include}\""), &edited)).unwrap();
    let others: Vec<(String, String)> =
        interface::headers().unwrap().into_iter().filter(|(n, _)| n != include).collect();
    let compiled = compile_dir(&dir, &others).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    compiled.into_iter().find(|(n, _)| n == entry).unwrap().1
}

/// A specialisation constant or a workgroup size changed in a shader only
/// (src/shaders/interface.rs declares them once) fails the check.
#[test]
fn a_specialisation_constant_or_workgroup_size_changed_in_a_shader_only_is_caught() {
    let spirv = compiled_with_header("spec", "neighbourhood.frag", "neighbourhood.glsl", |h| {
        h.replace("layout(constant_id = 6) const bool FUSED", "layout(constant_id = 7) const bool FUSED")
    });
    let err = reflect::check("neighbourhood.frag", &spirv, &NEIGHBOURHOOD).unwrap_err();
    assert!(
        err.contains("specialisation constant FUSED is a bool at id 7, src/shaders/interface.rs a bool at id 6"),
        "{err}"
    );
    let spirv = compiled_with_header("workgroup", "sweep.comp", "sweep_compute.glsl", |h| {
        h.replace(
            "layout(local_size_x_id = 1, local_size_y_id = 2) in;",
            "layout(local_size_x = 16, local_size_y = 16) in;",
        )
    });
    let err = reflect::check("sweep.comp", &spirv, &interface::SWEEP_COMPUTE).unwrap_err();
    assert!(err.contains("its workgroup size is not specialisation constants 1 and 2"), "{err}");
}
