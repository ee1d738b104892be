//! Render passes, pipelines and descriptor layouts, described as data.

use std::io::Cursor;
use std::sync::Arc;

use ash::vk;

use super::Gpu;
use crate::error::{Result, VkContext};

/// One attachment of a render pass: always stored at the end.
#[derive(Clone, Copy)]
pub struct Attachment {
    pub format: vk::Format,
    pub load: vk::AttachmentLoadOp,
    pub initial: vk::ImageLayout,
    pub final_layout: vk::ImageLayout,
}

impl Attachment {
    /// Cleared at the start, sampled by later passes.
    pub fn cleared_for_sampling(format: vk::Format) -> Self {
        Attachment {
            format,
            load: vk::AttachmentLoadOp::CLEAR,
            initial: vk::ImageLayout::UNDEFINED,
            final_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        }
    }

    /// Kept as an attachment across passes: cleared or loaded.
    pub fn kept(format: vk::Format, clear: bool) -> Self {
        let layout = if super::memory::is_depth(format) {
            vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL
        } else {
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL
        };
        Attachment {
            format,
            load: if clear { vk::AttachmentLoadOp::CLEAR } else { vk::AttachmentLoadOp::LOAD },
            initial: if clear { vk::ImageLayout::UNDEFINED } else { layout },
            final_layout: layout,
        }
    }
}

/// A single-subpass render pass. Its two external dependencies order it
/// after every earlier pass's attachment writes and shader reads, and
/// make its writes visible to every later pass's reads and writes: each
/// pass of the frame consumes what the one before produced.
pub fn render_pass(gpu: &Gpu, colors: &[Attachment], depth: Option<Attachment>) -> Result<vk::RenderPass> {
    let describe = |a: &Attachment| {
        vk::AttachmentDescription::default()
            .format(a.format)
            .samples(vk::SampleCountFlags::TYPE_1)
            .load_op(a.load)
            .store_op(vk::AttachmentStoreOp::STORE)
            .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
            .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
            .initial_layout(a.initial)
            .final_layout(a.final_layout)
    };
    let mut attachments: Vec<_> = colors.iter().map(describe).collect();
    let color_refs: Vec<_> = (0..colors.len() as u32)
        .map(|i| vk::AttachmentReference { attachment: i, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL })
        .collect();
    let depth_ref = vk::AttachmentReference {
        attachment: colors.len() as u32,
        layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    };
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color_refs);
    if let Some(d) = &depth {
        attachments.push(describe(d));
        subpass = subpass.depth_stencil_attachment(&depth_ref);
    }
    // Inside the subpass only graphics stages may be named; outside, the
    // compute and transfer work of other passes too.
    let graphics = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS
        | vk::PipelineStageFlags::FRAGMENT_SHADER;
    let outside = graphics | vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER;
    let graphics_writes = vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    let graphics_all = graphics_writes
        | vk::AccessFlags::COLOR_ATTACHMENT_READ
        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ
        | vk::AccessFlags::SHADER_READ;
    let outside_writes = graphics_writes | vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE;
    let outside_all = graphics_all | outside_writes | vk::AccessFlags::TRANSFER_READ;
    let incoming = vk::SubpassDependency::default()
        .src_subpass(vk::SUBPASS_EXTERNAL)
        .dst_subpass(0)
        .src_stage_mask(outside)
        .dst_stage_mask(graphics)
        .src_access_mask(outside_writes)
        .dst_access_mask(graphics_all);
    let outgoing = vk::SubpassDependency::default()
        .src_subpass(0)
        .dst_subpass(vk::SUBPASS_EXTERNAL)
        .src_stage_mask(graphics)
        .dst_stage_mask(outside)
        .src_access_mask(graphics_writes)
        .dst_access_mask(outside_all);
    let dependencies = [incoming, outgoing];
    let subpasses = [subpass];
    let info =
        vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses).dependencies(&dependencies);
    unsafe { gpu.device.create_render_pass(&info, None) }.vk("vkCreateRenderPass")
}

pub fn shader_module(gpu: &Gpu, spirv: &[u8]) -> Result<vk::ShaderModule> {
    let words = ash::util::read_spv(&mut Cursor::new(spirv)).expect("build.rs wrote valid SPIR-V");
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    unsafe { gpu.device.create_shader_module(&info, None) }.vk("vkCreateShaderModule")
}

/// Descriptor set layout of combined image samplers and uniform buffers,
/// in binding order, all visible to the vertex and fragment stages.
pub fn set_layout(gpu: &Gpu, types: &[vk::DescriptorType]) -> Result<vk::DescriptorSetLayout> {
    let bindings: Vec<_> = types
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i as u32)
                .descriptor_type(t)
                .descriptor_count(1)
                .stage_flags(
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE,
                )
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
    unsafe { gpu.device.create_descriptor_set_layout(&info, None) }.vk("vkCreateDescriptorSetLayout")
}

/// A layout of one set and push constants for the fragment stage.
pub fn pipeline_layout(gpu: &Gpu, set: vk::DescriptorSetLayout, push_bytes: u32) -> Result<vk::PipelineLayout> {
    pipeline_layout_for(gpu, set, push_bytes, vk::ShaderStageFlags::FRAGMENT)
}

pub fn pipeline_layout_for(
    gpu: &Gpu,
    set: vk::DescriptorSetLayout,
    push_bytes: u32,
    stages: vk::ShaderStageFlags,
) -> Result<vk::PipelineLayout> {
    let sets = [set];
    let ranges = [vk::PushConstantRange::default().stage_flags(stages).size(push_bytes)];
    let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets).push_constant_ranges(if push_bytes > 0 {
        &ranges
    } else {
        &[]
    });
    unsafe { gpu.device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")
}

/// What differs between this program's graphics pipelines.
pub struct PipelineDesc<'a> {
    pub vertex: &'a [u8],
    pub fragment: &'a [u8],
    pub layout: vk::PipelineLayout,
    pub render_pass: vk::RenderPass,
    pub color_targets: u32,
    /// Vertex attributes as (location, byte offset), all vec3, from one binding.
    pub vertex_attributes: &'a [(u32, u32)],
    pub vertex_stride: u32,
    /// Depth test LESS with writes, else no depth at all.
    pub depth: bool,
}

pub fn graphics_pipeline(gpu: &Gpu, desc: &PipelineDesc) -> Result<vk::Pipeline> {
    let vs = shader_module(gpu, desc.vertex)?;
    let fs = shader_module(gpu, desc.fragment)?;
    let stages = [
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vs).name(c"main"),
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(fs).name(c"main"),
    ];
    let bindings = [vk::VertexInputBindingDescription::default().binding(0).stride(desc.vertex_stride)];
    let attributes: Vec<_> = desc
        .vertex_attributes
        .iter()
        .map(|&(location, offset)| {
            vk::VertexInputAttributeDescription::default()
                .location(location)
                .format(vk::Format::R32G32B32_SFLOAT)
                .offset(offset)
        })
        .collect();
    let vertex_input = if attributes.is_empty() {
        vk::PipelineVertexInputStateCreateInfo::default()
    } else {
        vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes)
    };
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::NONE)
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
    let pipeline = unsafe { gpu.device.create_graphics_pipelines(vk::PipelineCache::null(), &info, None) }
        .map_err(|(_, r)| r)
        .vk("vkCreateGraphicsPipelines");
    unsafe {
        gpu.device.destroy_shader_module(vs, None);
        gpu.device.destroy_shader_module(fs, None);
    }
    Ok(pipeline?[0])
}

impl<'a> PipelineDesc<'a> {
    /// A full-screen pass: one triangle from `vertex` (fullscreen.vert), no vertex input.
    pub fn fullscreen(
        vertex: &'a [u8],
        fragment: &'a [u8],
        layout: vk::PipelineLayout,
        render_pass: vk::RenderPass,
        depth: bool,
    ) -> Self {
        PipelineDesc {
            vertex,
            fragment,
            layout,
            render_pass,
            color_targets: 1,
            vertex_attributes: &[],
            vertex_stride: 0,
            depth,
        }
    }
}

/// Sets the viewport and scissor to the whole `extent`.
pub fn set_viewport(gpu: &Gpu, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let viewport = [vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D { offset: vk::Offset2D::default(), extent }];
    unsafe {
        gpu.device.cmd_set_viewport(cmd, 0, &viewport);
        gpu.device.cmd_set_scissor(cmd, 0, &scissor);
    }
}

/// The objects one pass owns, destroyed together.
pub struct PassObjects {
    gpu: Arc<Gpu>,
    pub render_pass: vk::RenderPass,
    pub set_layout: vk::DescriptorSetLayout,
    pub layout: vk::PipelineLayout,
    pub pipeline: vk::Pipeline,
}

impl PassObjects {
    pub fn new(
        gpu: &Arc<Gpu>,
        render_pass: vk::RenderPass,
        set_layout: vk::DescriptorSetLayout,
        layout: vk::PipelineLayout,
        pipeline: vk::Pipeline,
    ) -> Self {
        PassObjects { gpu: gpu.clone(), render_pass, set_layout, layout, pipeline }
    }
}

impl Drop for PassObjects {
    fn drop(&mut self) {
        unsafe {
            self.gpu.device.destroy_pipeline(self.pipeline, None);
            self.gpu.device.destroy_pipeline_layout(self.layout, None);
            self.gpu.device.destroy_descriptor_set_layout(self.set_layout, None);
            self.gpu.device.destroy_render_pass(self.render_pass, None);
        }
    }
}

/// A descriptor pool sized for a fixed number of sets; freed with its sets.
pub struct DescriptorPool {
    gpu: Arc<Gpu>,
    pool: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(gpu: &Arc<Gpu>, max_sets: u32, sizes: &[(vk::DescriptorType, u32)]) -> Result<Self> {
        let sizes: Vec<_> = sizes
            .iter()
            .map(|&(ty, descriptor_count)| vk::DescriptorPoolSize { ty, descriptor_count: descriptor_count.max(1) })
            .collect();
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets.max(1)).pool_sizes(&sizes);
        let pool = unsafe { gpu.device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        Ok(DescriptorPool { gpu: gpu.clone(), pool })
    }

    pub fn allocate(&self, layout: vk::DescriptorSetLayout) -> Result<vk::DescriptorSet> {
        let layouts = [layout];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.pool).set_layouts(&layouts);
        Ok(unsafe { self.gpu.device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0])
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_descriptor_pool(self.pool, None) };
    }
}

/// Writes combined image samplers (in SHADER_READ_ONLY_OPTIMAL) to the
/// given bindings of `set`.
pub fn write_images(gpu: &Gpu, set: vk::DescriptorSet, images: &[(u32, vk::ImageView, vk::Sampler)]) {
    let infos: Vec<[vk::DescriptorImageInfo; 1]> = images
        .iter()
        .map(|&(_, view, sampler)| {
            [vk::DescriptorImageInfo {
                sampler,
                image_view: view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            }]
        })
        .collect();
    let writes: Vec<_> = images
        .iter()
        .zip(&infos)
        .map(|(&(binding, _, _), info)| {
            vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(binding)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(info)
        })
        .collect();
    unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
}

/// Writes a storage image (in GENERAL layout) to `binding` of `set`.
pub fn write_storage(gpu: &Gpu, set: vk::DescriptorSet, binding: u32, view: vk::ImageView) {
    let info = [vk::DescriptorImageInfo {
        sampler: vk::Sampler::null(),
        image_view: view,
        image_layout: vk::ImageLayout::GENERAL,
    }];
    let write = [vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
        .image_info(&info)];
    unsafe { gpu.device.update_descriptor_sets(&write, &[]) };
}

pub struct Sampler {
    gpu: Arc<Gpu>,
    pub sampler: vk::Sampler,
}

impl Sampler {
    /// Nearest filtering: the passes read whole texels, as the CPU reference does.
    pub fn nearest(gpu: &Arc<Gpu>, address: vk::SamplerAddressMode) -> Result<Self> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(address)
            .address_mode_v(address)
            .address_mode_w(address)
            .max_lod(0.0);
        let sampler = unsafe { gpu.device.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        Ok(Sampler { gpu: gpu.clone(), sampler })
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_sampler(self.sampler, None) };
    }
}
