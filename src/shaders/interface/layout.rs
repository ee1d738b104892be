//! The machinery of the interfaces: a block's members as Rust lays them
//! out (`block!`), blocks and interfaces as data, and the GLSL each
//! generates (`Interface::glsl`). The declarations are in interface.rs.

use bytemuck::Pod;

/// One member of a GLSL block as the Rust struct lays it out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Member {
    /// The Rust field, with the path of embedding blocks (`common.kernel_size`).
    pub rust_name: String,
    /// The GLSL member: the field's name in camelCase.
    pub glsl_name: String,
    /// `float`, `int`, `uint`, `vec2`, `vec3`, `vec4` or `mat4`.
    pub glsl_type: &'static str,
    /// Elements, for an array member (`vec4 levelColors[4]`).
    pub array: Option<usize>,
    /// Byte offset and size in the Rust struct.
    pub offset: usize,
    pub size: usize,
}

impl Member {
    pub fn new(rust_name: &str, glsl_type: &'static str, array: Option<usize>, offset: usize, size: usize) -> Self {
        Member { rust_name: rust_name.into(), glsl_name: camel_case(rust_name), glsl_type, array, offset, size }
    }

    /// Alignment and size under GLSL's std430 and std140 rules, which agree
    /// for the types a block here may use.
    pub fn glsl_align_size(&self) -> (usize, usize) {
        let (align, size) = match self.glsl_type {
            "float" | "int" | "uint" => (4, 4),
            "vec2" => (8, 8),
            "vec3" => (16, 12),
            "vec4" => (16, 16),
            "mat4" => (16, 64),
            other => panic!("{}: GLSL type {other} is not one a block here may use", self.rust_name),
        };
        match self.array {
            // Arrays of vec4 and mat4 keep their element's stride in both layouts.
            Some(n) if align == 16 => (16, size * n),
            Some(_) => panic!("{}: arrays of {} differ between std140 and std430", self.rust_name, self.glsl_type),
            None => (align, size),
        }
    }

    fn declaration(&self) -> String {
        match self.array {
            Some(n) => format!("{} {}[{n}];", self.glsl_type, self.glsl_name),
            None => format!("{} {};", self.glsl_type, self.glsl_name),
        }
    }
}

/// `ssao_min_depth_distance` -> `ssaoMinDepthDistance`.
pub fn camel_case(snake: &str) -> String {
    let mut out = String::new();
    let mut upper = false;
    for c in snake.chars() {
        if c == '_' {
            upper = !out.is_empty();
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// A Rust struct that is also a GLSL block.
pub trait Block: Pod {
    const RUST_NAME: &'static str;
    const GLSL_NAME: &'static str;
    /// The members GLSL sees, in order, with Rust's offsets plus `base`.
    /// Padding fields (named `_...`) are left out: GLSL aligns by itself.
    fn members_at(base: usize) -> Vec<Member>;
}

macro_rules! member {
    (embed, $ty:ty, $field:expr, $offset:expr, $array:expr) => {
        <$ty as Block>::members_at($offset)
            .into_iter()
            .map(|mut m| {
                m.rust_name = format!("{}.{}", $field, m.rust_name);
                m
            })
            .collect::<Vec<Member>>()
    };
    ($glsl:ident, $ty:ty, $field:expr, $offset:expr, $array:expr) => {
        if $field.starts_with('_') {
            Vec::new()
        } else {
            vec![Member::new($field, stringify!($glsl), $array, $offset, std::mem::size_of::<$ty>())]
        }
    };
}

/// Declares a `#[repr(C)]` Pod struct and its GLSL block. Each field says
/// its GLSL type after `=>`: `float`, `int`, `uint`, `vec2`, `vec3`,
/// `vec4`, `mat4`, `vec4[N]`, or `embed` to splice in another block's
/// members.
macro_rules! block {
    ($(#[$meta:meta])* pub struct $name:ident as $glsl_name:literal {
        $($(#[$fmeta:meta])* pub $field:ident: $ty:ty => $glsl:ident $([$n:literal])?),* $(,)?
    }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $($(#[$fmeta])* pub $field: $ty),*
        }

        impl Block for $name {
            const RUST_NAME: &'static str = stringify!($name);
            const GLSL_NAME: &'static str = $glsl_name;
            fn members_at(base: usize) -> Vec<Member> {
                let mut members = Vec::new();
                $(
                    #[allow(unused_mut, unused_assignments, unused_variables)]
                    let mut array: Option<usize> = None;
                    $(array = Some($n);)?
                    let offset = base + std::mem::offset_of!($name, $field);
                    members.extend(member!($glsl, $ty, stringify!($field), offset, array));
                )*
                members
            }
        }
    };
}

/// A block as data: what an interface needs of it.
#[derive(Clone, Copy, Debug)]
pub struct BlockRef {
    pub rust_name: &'static str,
    pub glsl_name: &'static str,
    pub size: usize,
    pub members: fn(usize) -> Vec<Member>,
}

pub const fn block<T: Block>() -> BlockRef {
    BlockRef {
        rust_name: T::RUST_NAME,
        glsl_name: T::GLSL_NAME,
        size: std::mem::size_of::<T>(),
        members: T::members_at,
    }
}

impl BlockRef {
    /// Fails where GLSL's layout rules would put a member elsewhere than
    /// the Rust struct does, or give it another size.
    pub fn check_layout(&self) -> Result<(), String> {
        let mut end: usize = 0;
        for m in (self.members)(0) {
            let (align, size) = m.glsl_align_size();
            let glsl = end.next_multiple_of(align);
            if glsl != m.offset || size != m.size {
                return Err(format!(
                    "{}.{}: Rust puts {} bytes at byte {}, GLSL {size} bytes at byte {glsl}",
                    self.rust_name, m.rust_name, m.size, m.offset
                ));
            }
            end = glsl + size;
        }
        if end > self.size {
            return Err(format!("{}: GLSL needs {end} bytes, the Rust struct has {}", self.rust_name, self.size));
        }
        Ok(())
    }

    /// Also fails where an array of this struct would have another stride
    /// in GLSL (std430: its size rounded up to its largest alignment) than
    /// the Rust struct's size.
    pub fn check_array_layout(&self) -> Result<(), String> {
        self.check_layout()?;
        let members = (self.members)(0);
        let align = members.iter().map(|m| m.glsl_align_size().0).max().unwrap_or(4);
        let end = members.last().map_or(0, |m| m.offset + m.glsl_align_size().1);
        let stride = end.next_multiple_of(align);
        if stride != self.size {
            return Err(format!(
                "{}: an array of it has a stride of {stride} bytes in GLSL, {} in Rust",
                self.rust_name, self.size
            ));
        }
        Ok(())
    }

    fn glsl_body(&self) -> String {
        (self.members)(0).iter().map(|m| format!("    {}\n", m.declaration())).collect()
    }
}

/// A storage image a compute pass writes (or reads and writes).
#[derive(Clone, Copy, Debug)]
pub struct Storage {
    pub name: &'static str,
    /// GLSL's format qualifier: `rgba32f`, `rgba8`, `r32f`.
    pub format: &'static str,
    pub write_only: bool,
    pub about: &'static str,
}

/// A storage buffer: a GLSL block `block` holding one runtime array
/// `array` of `element`s (std430).
#[derive(Clone, Copy, Debug)]
pub struct StorageBuffer {
    pub block: &'static str,
    pub array: &'static str,
    pub element: BlockRef,
    pub read_only: bool,
    pub about: &'static str,
}

/// The bindings (all in set 0) and push constants of a family of shaders.
#[derive(Clone, Copy, Debug)]
pub struct Interface {
    /// The shaders include it as `<name>.glsl`.
    pub name: &'static str,
    /// A dynamic uniform buffer at binding 0.
    pub uniform: Option<BlockRef>,
    /// Combined image samplers, in binding order after the uniform: (GLSL
    /// name, what it holds).
    pub sampled: &'static [(&'static str, &'static str)],
    /// Storage images, in binding order after the sampled ones.
    pub storage: &'static [Storage],
    /// Storage buffers, in binding order after the storage images.
    pub buffers: &'static [StorageBuffer],
    pub push: Option<BlockRef>,
    /// Values the shaders share with Rust.
    pub constants: &'static [(&'static str, Constant)],
}

/// A specialisation constant: its GLSL name, id, type and default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Specialisation {
    pub name: &'static str,
    pub id: u32,
    /// bool (0 or 1) or int.
    pub boolean: bool,
    pub default: i32,
}

impl Specialisation {
    fn glsl(&self) -> String {
        let (ty, default) = match self.boolean {
            true => ("bool", (if self.default != 0 { "true" } else { "false" }).to_string()),
            false => ("int", self.default.to_string()),
        };
        format!("layout(constant_id = {}) const {ty} {} = {default};\n", self.id, self.name)
    }
}

/// What an interface's GLSL declares beside its bindings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constant {
    Uint(u32),
    Int(i32),
    Float(f32),
    /// A specialisation constant (the name is its own).
    Spec(Specialisation),
    /// A push constant's member `name` that `value` replaces where `switch`
    /// is true: the driver's compiler then sees it as a constant.
    Specialised {
        switch: Specialisation,
        value: Specialisation,
    },
    /// The compute shader's workgroup size: these two specialisation
    /// constants, square (src/gpu/limits.rs picks the side per device).
    Workgroup(Specialisation, Specialisation),
}

/// What sits at one binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    Uniform,
    Sampled,
    Storage { format: &'static str },
    Buffer,
}

impl Interface {
    /// (binding, GLSL name, kind), in binding order.
    pub fn bindings(&self) -> Vec<(u32, &'static str, BindingKind)> {
        let uniform = self.uniform.iter().map(|b| (b.glsl_name, BindingKind::Uniform));
        let sampled = self.sampled.iter().map(|(name, _)| (*name, BindingKind::Sampled));
        let storage = self.storage.iter().map(|s| (s.name, BindingKind::Storage { format: s.format }));
        let buffers = self.buffers.iter().map(|b| (b.block, BindingKind::Buffer));
        uniform
            .chain(sampled)
            .chain(storage)
            .chain(buffers)
            .enumerate()
            .map(|(i, (name, kind))| (i as u32, name, kind))
            .collect()
    }

    /// The GLSL declarations the shaders include.
    pub fn glsl(&self) -> String {
        let mut s =
            format!("// The {} interface, generated from src/shaders/interface.rs: change it there.\n", self.name);
        for (name, value) in self.constants {
            s += &match value {
                Constant::Uint(v) => format!("const uint {name} = {v:#x}u;\n"),
                Constant::Int(v) => format!("const int {name} = {v};\n"),
                Constant::Float(v) => format!("const float {name} = {v:?};\n"),
                Constant::Spec(s) => s.glsl(),
                Constant::Specialised { switch, value } => switch.glsl() + &value.glsl(),
                Constant::Workgroup(x, y) => {
                    format!("layout(local_size_x_id = {}, local_size_y_id = {}) in;\n", x.id, y.id)
                }
            };
        }
        let mut binding = 0;
        if let Some(b) = &self.uniform {
            s += &format!("layout(set = 0, binding = 0) uniform {} {{\n{}}};\n", b.glsl_name, b.glsl_body());
            binding += 1;
        }
        for (name, about) in self.sampled {
            s += &format!("// {about}\nlayout(set = 0, binding = {binding}) uniform sampler2D {name};\n");
            binding += 1;
        }
        for st in self.storage {
            let access = if st.write_only { "writeonly " } else { "" };
            s += &format!(
                "// {}\nlayout(set = 0, binding = {binding}, {}) uniform {access}image2D {};\n",
                st.about, st.format, st.name
            );
            binding += 1;
        }
        let mut declared: Vec<&str> = Vec::new();
        for b in self.buffers {
            if !declared.contains(&b.element.glsl_name) {
                s += &format!("struct {} {{\n{}}};\n", b.element.glsl_name, b.element.glsl_body());
                declared.push(b.element.glsl_name);
            }
            let access = if b.read_only { "readonly " } else { "" };
            s += &format!(
                "// {}\nlayout(std430, set = 0, binding = {binding}) {access}buffer {} {{\n    {} {}[];\n}};\n",
                b.about, b.block, b.element.glsl_name, b.array
            );
            binding += 1;
        }
        if let Some(b) = &self.push {
            s += &format!("layout(push_constant) uniform {} {{\n{}}};\n", b.glsl_name, b.glsl_body());
        }
        // After the push constants, whose member the name stays within the macro.
        for (name, value) in self.constants {
            if let Constant::Specialised { switch, value } = value {
                s += &format!("#define {name} ({} ? {} : {name})\n", switch.name, value.name);
            }
        }
        s
    }

    /// The file name the shaders include.
    pub fn include_name(&self) -> String {
        format!("{}.glsl", self.name)
    }
}
