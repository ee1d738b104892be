//! Named GPU timestamps: one query pool per frame in flight, reset when the
//! frame is recorded, read after the frame's fence.

use std::sync::Arc;

use ash::vk;

use super::Gpu;
use crate::error::{Result, VkContext};

/// GPU time of one named span of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    pub name: String,
    pub ms: f64,
}

pub struct Timestamps {
    gpu: Arc<Gpu>,
    pool: vk::QueryPool,
    capacity: u32,
    names: Vec<String>,
}

impl Timestamps {
    pub fn new(gpu: &Arc<Gpu>, capacity: u32) -> Result<Self> {
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity);
        let pool = unsafe { gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        Ok(Timestamps { gpu: gpu.clone(), pool, capacity, names: Vec::new() })
    }

    pub fn enabled(&self) -> bool {
        self.gpu.info.timestamp_period_ns.is_some()
    }

    /// Resets the pool and writes the frame's first timestamp.
    pub fn begin(&mut self, cmd: vk::CommandBuffer) {
        self.names.clear();
        if self.enabled() {
            unsafe {
                self.gpu.device.cmd_reset_query_pool(cmd, self.pool, 0, self.capacity);
                self.gpu.device.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, self.pool, 0);
            }
        }
    }

    /// Marks the end of the span `name`, which began at the previous mark.
    pub fn mark(&mut self, cmd: vk::CommandBuffer, name: String) {
        if !self.enabled() {
            return;
        }
        let index = self.names.len() as u32 + 1;
        assert!(index < self.capacity, "more timestamps than the pool holds");
        unsafe { self.gpu.device.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.pool, index) };
        self.names.push(name);
    }

    /// The spans of the last recorded frame, which must have completed,
    /// and the time from its first to its last timestamp. Nothing where
    /// the device cannot take timestamps.
    pub fn read(&self) -> Result<(Vec<PassTime>, Option<f64>)> {
        let Some(period) = self.gpu.info.timestamp_period_ns else {
            return Ok((Vec::new(), None));
        };
        let mut ticks = vec![0u64; self.names.len() + 1];
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.pool,
                0,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        let mask = if self.gpu.info.timestamp_valid_bits >= 64 {
            u64::MAX
        } else {
            (1u64 << self.gpu.info.timestamp_valid_bits) - 1
        };
        let ms = |from: usize, to: usize| (ticks[to].wrapping_sub(ticks[from]) & mask) as f64 * period * 1e-6;
        let spans =
            self.names.iter().enumerate().map(|(i, name)| PassTime { name: name.clone(), ms: ms(i, i + 1) }).collect();
        Ok((spans, Some(ms(0, self.names.len()))))
    }
}

impl Drop for Timestamps {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_query_pool(self.pool, None) };
    }
}
