//! Render passes, pipelines, layouts, descriptor sets and samplers, made
//! from plain descriptions (src/passes/mod.rs derives them from the passes'
//! declarations).

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::memory::is_depth;
use super::{Gpu, Owned};
use crate::error::{Error, Result, VkContext};

/// A render pass of one subpass over `attachments` (colour ones, then a
/// depth one where its format is a depth format), each loaded with its op
/// and stored. Every attachment starts and ends in its attachment layout:
/// the frame's recorder places the barriers that bring it there.
pub fn render_pass(
    gpu: &Arc<Gpu>,
    name: &str,
    attachments: &[(vk::Format, vk::AttachmentLoadOp)],
) -> Result<Owned<vk::RenderPass>> {
    let mut descriptions = Vec::new();
    let mut colors = Vec::new();
    let mut depth = None;
    for (i, &(format, load)) in attachments.iter().enumerate() {
        let layout = if is_depth(format) {
            vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL
        } else {
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL
        };
        descriptions.push(
            vk::AttachmentDescription::default()
                .format(format)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(load)
                .store_op(vk::AttachmentStoreOp::STORE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(layout)
                .final_layout(layout),
        );
        let reference = vk::AttachmentReference { attachment: i as u32, layout };
        if is_depth(format) {
            depth = Some(reference);
        } else {
            colors.push(reference);
        }
    }
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&colors);
    if let Some(depth) = depth.as_ref() {
        subpass = subpass.depth_stencil_attachment(depth);
    }
    let subpasses = [subpass];
    let info = vk::RenderPassCreateInfo::default().attachments(&descriptions).subpasses(&subpasses);
    // SAFETY: the create info and what it points to live across the call.
    Ok(Owned::new(gpu, unsafe { gpu.device.create_render_pass(&info, None) }.vk("vkCreateRenderPass")?, name))
}

pub fn shader_module(gpu: &Arc<Gpu>, name: &str, spirv: &[u8]) -> Result<Owned<vk::ShaderModule>> {
    let words = ash::util::read_spv(&mut Cursor::new(spirv))
        .map_err(|e| Error::Shader(format!("{name} is not SPIR-V ({e})")))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    // SAFETY: the words are SPIR-V from shaderc; the create info lives across the call.
    Ok(Owned::new(gpu, unsafe { gpu.device.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?, name))
}

/// A set layout with one descriptor of each type, in binding order, seen
/// by every stage this program uses.
pub fn set_layout(gpu: &Arc<Gpu>, name: &str, types: &[vk::DescriptorType]) -> Result<Owned<vk::DescriptorSetLayout>> {
    let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE;
    let bindings: Vec<_> = types
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i as u32)
                .descriptor_type(t)
                .descriptor_count(1)
                .stage_flags(stages)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    // SAFETY: the create info and what it points to live across the call.
    let layout = unsafe { gpu.device.create_descriptor_set_layout(&info, None) }.vk("vkCreateDescriptorSetLayout")?;
    Ok(Owned::new(gpu, layout, name))
}

/// A layout of one set and `push_bytes` of push constants seen by `stages`.
pub fn pipeline_layout(
    gpu: &Arc<Gpu>,
    name: &str,
    set: vk::DescriptorSetLayout,
    push_bytes: u32,
    stages: vk::ShaderStageFlags,
) -> Result<Owned<vk::PipelineLayout>> {
    let sets = [set];
    let ranges = [vk::PushConstantRange::default().stage_flags(stages).size(push_bytes)];
    let ranges: &[_] = if push_bytes > 0 { &ranges } else { &[] };
    let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets).push_constant_ranges(ranges);
    // SAFETY: the create info and what it points to live across the call.
    Ok(Owned::new(gpu, unsafe { gpu.device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?, name))
}

/// What differs between this program's graphics pipelines.
pub struct GraphicsDesc<'a> {
    pub name: &'a str,
    pub vertex: &'a Owned<vk::ShaderModule>,
    pub fragment: &'a Owned<vk::ShaderModule>,
    pub layout: vk::PipelineLayout,
    pub render_pass: vk::RenderPass,
    pub color_targets: u32,
    /// Depth test LESS with writes, else no depth at all.
    pub depth: bool,
    /// Back faces (clockwise in the framebuffer) are culled.
    pub cull_back: bool,
    /// Specialisation constants of both stages, constant i at constant_id i.
    pub constants: &'a [u32],
}

/// The map of `constants`, each 32 bits at constant_id i.
fn specialisation_entries(constants: &[u32]) -> Vec<vk::SpecializationMapEntry> {
    (0..constants.len() as u32).map(|i| vk::SpecializationMapEntry { constant_id: i, offset: 4 * i, size: 4 }).collect()
}

pub fn graphics_pipeline(gpu: &Arc<Gpu>, desc: &GraphicsDesc) -> Result<Owned<vk::Pipeline>> {
    let entries = specialisation_entries(desc.constants);
    let specialisation =
        vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(desc.constants));
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(**desc.vertex)
            .name(c"main")
            .specialization_info(&specialisation),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(**desc.fragment)
            .name(c"main")
            .specialization_info(&specialisation),
    ];
    // The shaders pull what they need (no vertex buffers).
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(if desc.cull_back { vk::CullModeFlags::BACK } else { vk::CullModeFlags::NONE })
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth)
        .depth_write_enable(desc.depth)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend: Vec<_> = (0..desc.color_targets)
        .map(|_| vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA))
        .collect();
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let info = [vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(desc.layout)
        .render_pass(desc.render_pass)];
    // SAFETY: the create info, the modules and the layout live across the call.
    let pipelines = unsafe { gpu.device.create_graphics_pipelines(vk::PipelineCache::null(), &info, None) }
        .map_err(|(_, r)| r)
        .vk("vkCreateGraphicsPipelines")?;
    Ok(Owned::new(gpu, pipelines[0], desc.name))
}

pub fn compute_pipeline(
    gpu: &Arc<Gpu>,
    name: &str,
    shader: &Owned<vk::ShaderModule>,
    layout: vk::PipelineLayout,
    constants: &[u32],
) -> Result<Owned<vk::Pipeline>> {
    let entries = specialisation_entries(constants);
    let specialisation = vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(constants));
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(**shader)
        .name(c"main")
        .specialization_info(&specialisation);
    let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout)];
    // SAFETY: the create info, the module and the layout live across the call.
    let pipelines = unsafe { gpu.device.create_compute_pipelines(vk::PipelineCache::null(), &info, None) }
        .map_err(|(_, r)| r)
        .vk("vkCreateComputePipelines")?;
    Ok(Owned::new(gpu, pipelines[0], name))
}

/// One descriptor set in a pool of its own, sized for it, freed together.
pub struct DescriptorSet {
    gpu: Arc<Gpu>,
    pub set: vk::DescriptorSet,
    _pool: Owned<vk::DescriptorPool>,
}

/// What a binding of a set receives.
pub enum Descriptor {
    /// A combined image sampler, the image in SHADER_READ_ONLY_OPTIMAL.
    Sampled(vk::ImageView, vk::Sampler),
    /// A storage image, in GENERAL.
    Storage(vk::ImageView),
    /// A dynamic uniform buffer range.
    Uniform(vk::Buffer, u64),
    /// A whole storage buffer.
    Buffer(vk::Buffer),
}

impl DescriptorSet {
    /// A set of `layout`, whose bindings have `types`, filled with `descriptors` in binding order.
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        layout: vk::DescriptorSetLayout,
        types: &[vk::DescriptorType],
        descriptors: &[Descriptor],
    ) -> Result<Self> {
        let sizes: Vec<_> = types.iter().map(|&ty| vk::DescriptorPoolSize { ty, descriptor_count: 1 }).collect();
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: the create info and what it points to live across the call.
        let pool = Owned::new(
            gpu,
            unsafe { gpu.device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?,
            name,
        );
        let layouts = [layout];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(*pool).set_layouts(&layouts);
        // SAFETY: the pool was sized for exactly this layout.
        let set = unsafe { gpu.device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        gpu.name(set, name);
        let set = DescriptorSet { gpu: gpu.clone(), set, _pool: pool };
        set.write(types, descriptors);
        Ok(set)
    }

    fn write(&self, types: &[vk::DescriptorType], descriptors: &[Descriptor]) {
        assert_eq!(types.len(), descriptors.len(), "one descriptor per binding");
        let infos: Vec<([vk::DescriptorImageInfo; 1], [vk::DescriptorBufferInfo; 1])> = descriptors
            .iter()
            .map(|d| {
                let (image_view, sampler, image_layout, buffer, range) = match *d {
                    Descriptor::Sampled(view, sampler) => {
                        (view, sampler, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, vk::Buffer::null(), 0)
                    }
                    Descriptor::Storage(view) => {
                        (view, vk::Sampler::null(), vk::ImageLayout::GENERAL, vk::Buffer::null(), 0)
                    }
                    Descriptor::Uniform(buffer, range) => {
                        (vk::ImageView::null(), vk::Sampler::null(), vk::ImageLayout::UNDEFINED, buffer, range)
                    }
                    Descriptor::Buffer(buffer) => {
                        (vk::ImageView::null(), vk::Sampler::null(), vk::ImageLayout::UNDEFINED, buffer, vk::WHOLE_SIZE)
                    }
                };
                (
                    [vk::DescriptorImageInfo { sampler, image_view, image_layout }],
                    [vk::DescriptorBufferInfo { buffer, offset: 0, range }],
                )
            })
            .collect();
        let writes: Vec<_> = types
            .iter()
            .zip(&infos)
            .enumerate()
            .map(|(binding, (&ty, (image, buffer)))| {
                let write =
                    vk::WriteDescriptorSet::default().dst_set(self.set).dst_binding(binding as u32).descriptor_type(ty);
                if matches!(ty, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC | vk::DescriptorType::STORAGE_BUFFER) {
                    write.buffer_info(buffer)
                } else {
                    write.image_info(image)
                }
            })
            .collect();
        // SAFETY: the set is not in use by any frame yet; the views, samplers and buffers are alive.
        unsafe { self.gpu.device.update_descriptor_sets(&writes, &[]) };
    }
}

/// A sampler without mipmaps. The passes read whole texels (nearest), as
/// the CPU reference does; the slices are filtered (linear).
pub fn sampler(
    gpu: &Arc<Gpu>,
    name: &str,
    filter: vk::Filter,
    address: vk::SamplerAddressMode,
) -> Result<Owned<vk::Sampler>> {
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(filter)
        .min_filter(filter)
        .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
        .address_mode_u(address)
        .address_mode_v(address)
        .address_mode_w(address)
        .max_lod(0.0);
    // SAFETY: a plain create on a live device.
    Ok(Owned::new(gpu, unsafe { gpu.device.create_sampler(&info, None) }.vk("vkCreateSampler")?, name))
}
