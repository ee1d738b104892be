//! Checks a compiled shader against the interface it belongs to: every
//! descriptor it declares sits at the binding, with the name and kind, that
//! src/shaders/interface.rs gives it, and its push-constant block and the
//! elements of its storage buffers have exactly the Rust structs' members,
//! names, types and offsets. The shaders
//! include the interface's generated GLSL, so they agree unless a shader
//! declares something of its own; this catches that, for the built-in
//! shaders (a test) and for shaders recompiled at run time (every pass runs
//! it before making its pipeline).

use spirq::ty::{DescriptorType, ScalarType, Type};
use spirq::var::Variable;
use spirq::ReflectConfig;

use super::interface::{BindingKind, BlockRef, Constant, Interface, Member};

/// `Ok` when `spirv` (the shader `name`) agrees with `interface`; else
/// every disagreement, one per line.
pub fn check(name: &str, spirv: &[u8], interface: &Interface) -> Result<(), String> {
    let entries = ReflectConfig::new()
        .spv(spirv)
        .ref_all_rscs(true)
        .combine_img_samplers(true)
        .reflect()
        .map_err(|e| format!("{name}: its SPIR-V cannot be reflected ({e})"))?;
    let mut problems = Vec::new();
    let bindings = interface.bindings();
    for var in entries.iter().flat_map(|e| &e.vars) {
        match var {
            Variable::Descriptor { name: var_name, desc_bind, desc_ty, ty, .. } => {
                let (set, binding) = (desc_bind.set(), desc_bind.bind());
                let found = bindings.iter().find(|(b, _, _)| set == 0 && *b == binding);
                let declared = var_name.as_deref().or(match ty {
                    Type::Struct(s) => s.name(),
                    _ => None,
                });
                let kind = descriptor_kind(desc_ty, ty);
                match found {
                    None => problems.push(format!(
                        "{name}: {} at set {set}, binding {binding} is not in the {} interface",
                        declared.unwrap_or("a descriptor"),
                        interface.name
                    )),
                    Some((_, want_name, want_kind)) => {
                        if declared != Some(*want_name) {
                            problems.push(format!(
                                "{name}: binding {binding} is {}, the {} interface calls it {want_name}",
                                declared.unwrap_or("unnamed"),
                                interface.name
                            ));
                        }
                        if kind.as_ref() != Some(want_kind) {
                            problems.push(format!(
                                "{name}: binding {binding} ({want_name}) is {kind:?}, the {} interface says {want_kind:?}",
                                interface.name
                            ));
                        }
                        if let Some(b) = interface.buffers.iter().find(|b| b.block == *want_name) {
                            match buffer_element(ty) {
                                Some(element) => problems.extend(compare_block(
                                    name,
                                    &format!("{} element", b.block),
                                    &b.element,
                                    element,
                                )),
                                None => problems.push(format!(
                                    "{name}: {want_name} is not one runtime array of {}",
                                    b.element.glsl_name
                                )),
                            }
                        }
                    }
                }
            }
            Variable::PushConstant { ty, .. } => match &interface.push {
                Some(block) => problems.extend(compare_block(name, "push constant", block, ty)),
                None => problems.push(format!("{name}: it has push constants, the {} interface none", interface.name)),
            },
            Variable::SpecConstant { name: Some(constant), spec_id, ty } => {
                problems.extend(check_specialisation(name, constant, *spec_id, ty, interface))
            }
            _ => {}
        }
    }
    problems.extend(entries.iter().filter_map(|e| check_workgroup(name, e, interface)));
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n"))
    }
}

/// A specialisation constant `constant` of the shader `name`, at `id`:
/// one that src/shaders/interface.rs declares for `interface`, at its id
/// and of its type.
fn check_specialisation(name: &str, constant: &str, id: u32, ty: &Type, interface: &Interface) -> Option<String> {
    let declared = interface.constants.iter().find_map(|(_, c)| match c {
        Constant::Spec(s) if s.name == constant => Some(*s),
        Constant::Specialised { switch, value } => [*switch, *value].into_iter().find(|s| s.name == constant),
        _ => None,
    });
    let Some(want) = declared else {
        return Some(format!(
            "{name}: specialisation constant {constant} (id {id}) is not one the {} interface declares",
            interface.name
        ));
    };
    let boolean = matches!(ty, Type::Scalar(ScalarType::Boolean));
    if want.id != id || want.boolean != boolean {
        let kind = |b: bool| if b { "bool" } else { "int" };
        return Some(format!(
            "{name}: specialisation constant {constant} is a {} at id {id}, src/shaders/interface.rs a {} at id {}",
            kind(boolean),
            kind(want.boolean),
            want.id
        ));
    }
    None
}

/// Where `interface` gives its compute shaders' workgroup size as
/// specialisation constants, that the entry point's size is those (glslang
/// keeps them as the ids of gl_WorkGroupSize's components).
fn check_workgroup(name: &str, entry: &spirq::entry_point::EntryPoint, interface: &Interface) -> Option<String> {
    let (x, y) = interface.constants.iter().find_map(|(_, c)| match c {
        Constant::Workgroup(x, y) => Some((x.id, y.id)),
        _ => None,
    })?;
    let ids: Vec<u32> = entry
        .vars
        .iter()
        .filter_map(|v| match v {
            Variable::SpecConstant { spec_id, .. } => Some(*spec_id),
            _ => None,
        })
        .collect();
    match ids.contains(&x) && ids.contains(&y) {
        true => None,
        false => Some(format!(
            "{name}: its workgroup size is not specialisation constants {x} and {y}, which src/gpu/limits.rs sets per device"
        )),
    }
}

fn descriptor_kind(desc_ty: &DescriptorType, ty: &Type) -> Option<BindingKind> {
    match ty {
        Type::Struct(_) if matches!(desc_ty, DescriptorType::StorageBuffer(_)) => Some(BindingKind::Buffer),
        Type::Struct(_) => Some(BindingKind::Uniform),
        Type::CombinedImageSampler(_) => Some(BindingKind::Sampled),
        Type::StorageImage(image) => {
            let format = match format!("{:?}", image.fmt).to_lowercase().as_str() {
                "rgba32f" => "rgba32f",
                "rgba8" => "rgba8",
                "r32f" => "r32f",
                _ => "another format",
            };
            Some(BindingKind::Storage { format })
        }
        _ => None,
    }
}

/// The element struct of a storage buffer block holding one runtime array.
fn buffer_element(ty: &Type) -> Option<&Type> {
    let Type::Struct(s) = ty else { return None };
    match &s.members[..] {
        [m] => match &m.ty {
            Type::Array(a) if a.nelement.is_none() && matches!(*a.element_ty, Type::Struct(_)) => Some(&*a.element_ty),
            _ => None,
        },
        _ => None,
    }
}

/// A member type as the interface writes it: (`vec4`, Some(4)) for `vec4 x[4]`.
fn glsl_type(ty: &Type) -> Option<(&'static str, Option<usize>)> {
    Some(match ty {
        Type::Scalar(ScalarType::Float { bits: 32 }) => ("float", None),
        Type::Scalar(ScalarType::Integer { bits: 32, is_signed: true }) => ("int", None),
        Type::Scalar(ScalarType::Integer { bits: 32, is_signed: false }) => ("uint", None),
        Type::Vector(v) if v.scalar_ty == (ScalarType::Float { bits: 32 }) && v.nscalar == 3 => ("vec3", None),
        Type::Vector(v) if v.scalar_ty == (ScalarType::Float { bits: 32 }) && v.nscalar == 2 => ("vec2", None),
        Type::Vector(v) if v.scalar_ty == (ScalarType::Float { bits: 32 }) && v.nscalar == 4 => ("vec4", None),
        Type::Matrix(m) if m.nvector == 4 && m.vector_ty.nscalar == 4 => ("mat4", None),
        Type::Array(a) => match (glsl_type(&a.element_ty)?, a.nelement) {
            ((element, None), Some(n)) => (element, Some(n as usize)),
            _ => return None,
        },
        _ => return None,
    })
}

/// `what` names a member in messages: "push constant", "Points element".
fn compare_block(shader: &str, what: &str, block: &BlockRef, ty: &Type) -> Vec<String> {
    let Type::Struct(s) = ty else {
        return vec![format!("{shader}: its {what}s are not a block")];
    };
    let rust: Vec<Member> = (block.members)(0);
    let mut problems = Vec::new();
    for (i, m) in s.members.iter().enumerate() {
        let glsl_name = m.name.as_deref().unwrap_or("?");
        let Some(r) = rust.iter().find(|r| r.glsl_name == glsl_name) else {
            problems.push(format!("{shader}: {what} {glsl_name} is not a field of {}", block.rust_name));
            continue;
        };
        let ty = glsl_type(&m.ty);
        if ty != Some((r.glsl_type, r.array)) {
            problems.push(format!(
                "{shader}: {what} {glsl_name} is {}, {}.{} is {}{}",
                ty.map_or("a type Rust cannot hold".to_string(), |(t, n)| match n {
                    Some(n) => format!("{t}[{n}]"),
                    None => t.to_string(),
                }),
                block.rust_name,
                r.rust_name,
                r.glsl_type,
                r.array.map_or(String::new(), |n| format!("[{n}]"))
            ));
        }
        if m.offset != Some(r.offset) {
            problems.push(format!(
                "{shader}: {what} {glsl_name} is at byte {}, {}.{} at byte {}",
                m.offset.map_or("?".into(), |o| o.to_string()),
                block.rust_name,
                r.rust_name,
                r.offset
            ));
        }
        if rust.iter().position(|x| x.glsl_name == glsl_name) != Some(i) {
            problems.push(format!("{shader}: {what} {glsl_name} is member {i}, out of {}'s order", block.rust_name));
        }
    }
    for r in &rust {
        if !s.members.iter().any(|m| m.name.as_deref() == Some(r.glsl_name.as_str())) {
            problems.push(format!("{shader}: its {what}s lack {} ({}.{})", r.glsl_name, block.rust_name, r.rust_name));
        }
    }
    problems
}
