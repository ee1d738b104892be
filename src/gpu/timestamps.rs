//! Named GPU timestamps: one query pool per frame in flight, reset when the
//! frame is recorded, read after the frame's fence.

use std::sync::Arc;

use ash::vk;

use super::{Gpu, Owned};
use crate::error::{Result, VkContext};

/// GPU time of one named span of a frame, and what it counted.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    pub name: String,
    pub ms: f64,
    /// With `Renderer::set_counters`, on a device that has them.
    pub counters: Option<super::Counters>,
}

pub struct Timestamps {
    gpu: Arc<Gpu>,
    pool: Option<Owned<vk::QueryPool>>,
    capacity: u32,
    names: Vec<String>,
}

impl Timestamps {
    pub fn new(gpu: &Arc<Gpu>) -> Self {
        Timestamps { gpu: gpu.clone(), pool: None, capacity: 0, names: Vec::new() }
    }

    pub fn enabled(&self) -> bool {
        self.gpu.info.timestamp_period_ns.is_some()
    }

    /// Makes room for `spans` marks after the start, resets the pool and
    /// writes the frame's first timestamp. The frame that used the pool
    /// before must have completed.
    pub fn begin(&mut self, cmd: vk::CommandBuffer, spans: usize) -> Result<()> {
        self.names.clear();
        if !self.enabled() {
            return Ok(());
        }
        let needed = spans as u32 + 1;
        if self.pool.is_none() || needed > self.capacity {
            let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(needed);
            self.pool = None;
            // SAFETY: a plain create on a live device; the old pool's frame has completed.
            let pool = unsafe { self.gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
            self.pool = Some(Owned::new(&self.gpu, pool, "timestamps"));
            self.capacity = needed;
        }
        let pool = **self.pool.as_ref().expect("made above");
        // SAFETY: `cmd` is recording; the pool lives as long as this struct.
        unsafe {
            self.gpu.device.cmd_reset_query_pool(cmd, pool, 0, self.capacity);
            self.gpu.device.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, pool, 0);
        }
        Ok(())
    }

    /// Marks the end of the span `name`, which began at the previous mark.
    pub fn mark(&mut self, cmd: vk::CommandBuffer, name: &str) {
        let Some(pool) = self.pool.as_ref().filter(|_| self.enabled()) else { return };
        let index = self.names.len() as u32 + 1;
        assert!(index < self.capacity, "more marks than `begin` made room for");
        // SAFETY: `cmd` is recording; the query was reset in `begin`.
        unsafe { self.gpu.device.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, **pool, index) };
        self.names.push(name.to_string());
    }

    /// The spans of the last recorded frame, which must have completed,
    /// and the time from its first to its last timestamp. Nothing where
    /// the device cannot take timestamps.
    pub fn read(&self) -> Result<(Vec<PassTime>, Option<f64>)> {
        let (Some(period), Some(pool)) = (self.gpu.info.timestamp_period_ns, self.pool.as_ref()) else {
            return Ok((Vec::new(), None));
        };
        let mut ticks = vec![0u64; self.names.len() + 1];
        // SAFETY: the queries were written by a completed frame.
        unsafe {
            self.gpu.device.get_query_pool_results(
                **pool,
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
        let spans = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| PassTime { name: name.clone(), ms: ms(i, i + 1), counters: None })
            .collect();
        Ok((spans, Some(ms(0, self.names.len()))))
    }
}
