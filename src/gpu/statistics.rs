//! Pipeline-statistics queries: how much work each pass of a frame did
//! (primitives in, vertex and fragment shader invocations, clipping,
//! compute invocations). One query pool per frame in flight, one query per
//! pass, read after the frame's fence; counts are the same on every
//! device for the same frame, so they compare where times do not.

use std::sync::Arc;

use ash::vk;

use super::{Gpu, Owned};
use crate::error::{Result, VkContext};

/// The counts of one pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counters {
    pub input_assembly_primitives: u64,
    pub vertex_shader_invocations: u64,
    pub clipping_invocations: u64,
    pub clipping_primitives: u64,
    pub fragment_shader_invocations: u64,
    pub compute_shader_invocations: u64,
}

/// What the queries count; Vulkan returns them in the order of their bits.
fn flags() -> vk::QueryPipelineStatisticFlags {
    use vk::QueryPipelineStatisticFlags as F;
    F::INPUT_ASSEMBLY_PRIMITIVES
        | F::VERTEX_SHADER_INVOCATIONS
        | F::CLIPPING_INVOCATIONS
        | F::CLIPPING_PRIMITIVES
        | F::FRAGMENT_SHADER_INVOCATIONS
        | F::COMPUTE_SHADER_INVOCATIONS
}

pub struct Statistics {
    gpu: Arc<Gpu>,
    pool: Option<Owned<vk::QueryPool>>,
    capacity: u32,
    used: u32,
}

impl Statistics {
    pub fn new(gpu: &Arc<Gpu>) -> Self {
        Statistics { gpu: gpu.clone(), pool: None, capacity: 0, used: 0 }
    }

    /// Makes room for `passes` queries and resets them; the frame that used
    /// the pool before must have completed.
    pub fn begin(&mut self, cmd: vk::CommandBuffer, passes: usize) -> Result<()> {
        self.used = 0;
        let needed = (passes as u32).max(1);
        if self.pool.is_none() || needed > self.capacity {
            let info = vk::QueryPoolCreateInfo::default()
                .query_type(vk::QueryType::PIPELINE_STATISTICS)
                .query_count(needed)
                .pipeline_statistics(flags());
            self.pool = None;
            // SAFETY: a plain create on a live device with pipeline statistics enabled (the caller checks).
            let pool = unsafe { self.gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
            self.pool = Some(Owned::new(&self.gpu, pool, "pass counters"));
            self.capacity = needed;
        }
        let pool = **self.pool.as_ref().expect("made above");
        // SAFETY: `cmd` is recording outside a render pass; the pool lives as long as this struct.
        unsafe { self.gpu.device.cmd_reset_query_pool(cmd, pool, 0, self.capacity) };
        Ok(())
    }

    /// Starts counting the next pass (outside a render pass).
    pub fn start(&self, cmd: vk::CommandBuffer) {
        let pool = **self.pool.as_ref().expect("begin() first");
        assert!(self.used < self.capacity, "more passes than `begin` made room for");
        // SAFETY: `cmd` is recording outside a render pass; the query was reset in `begin`.
        unsafe { self.gpu.device.cmd_begin_query(cmd, pool, self.used, vk::QueryControlFlags::empty()) };
    }

    /// Stops counting the pass `start` began.
    pub fn stop(&mut self, cmd: vk::CommandBuffer) {
        let pool = **self.pool.as_ref().expect("begin() first");
        // SAFETY: the query `start` began in this command buffer, outside a render pass.
        unsafe { self.gpu.device.cmd_end_query(cmd, pool, self.used) };
        self.used += 1;
    }

    /// The counts of the last recorded frame, which must have completed.
    pub fn read(&self) -> Result<Vec<Counters>> {
        let Some(pool) = self.pool.as_ref().filter(|_| self.used > 0) else { return Ok(Vec::new()) };
        let mut values = vec![[0u64; 6]; self.used as usize];
        // SAFETY: the queries were written by a completed frame; each result is six u64 in bit order.
        unsafe {
            self.gpu.device.get_query_pool_results(
                **pool,
                0,
                &mut values,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(values
            .iter()
            .map(|v| Counters {
                input_assembly_primitives: v[0],
                vertex_shader_invocations: v[1],
                clipping_invocations: v[2],
                clipping_primitives: v[3],
                fragment_shader_invocations: v[4],
                compute_shader_invocations: v[5],
            })
            .collect())
    }
}
