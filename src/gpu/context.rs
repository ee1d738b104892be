//! The Vulkan instance, device, queue and allocator, and the validation
//! layer's messages. Every other GPU object holds an `Arc<Gpu>`, so the
//! context is destroyed last. The queue and the one-shot command pool,
//! which Vulkan requires to be externally synchronised, are reached only
//! through methods that hold their lock, so any thread may use a `Gpu`.

use std::ffi::{c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

use ash::{ext::debug_utils, khr, vk};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use crate::error::{Error, Result, VkContext};

/// The Vulkan version the instance asks for: a device runs the lower of
/// it and its own.
pub const API_VERSION: u32 = vk::API_VERSION_1_2;

pub use super::options::{GpuOptions, WindowHandles};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// What the benchmark reports about the device.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub name: String,
    pub driver_name: String,
    pub driver_info: String,
    pub driver_version: u32,
    pub api_version: String,
    /// Nanoseconds per timestamp tick, or None where the queue's family
    /// takes no timestamps (no valid bits).
    pub timestamp_period_ns: Option<f64>,
    pub timestamp_valid_bits: u32,
    /// Dynamic uniform buffer offsets are multiples of this.
    pub min_uniform_offset: u64,
    /// The largest range a storage buffer binding may have.
    pub max_storage_buffer_range: u64,
    /// Pipeline-statistics queries (the passes' counters) are enabled.
    pub pipeline_statistics: bool,
    /// Objects have names and passes labels for capture tools (VK_EXT_debug_utils).
    pub debug_names: bool,
    /// A CPU device (lavapipe): its rasteriser bins the triangles of a
    /// render pass in host memory.
    pub cpu: bool,
}

type Messages = Mutex<Vec<String>>;

/// The validation layer's messenger and the list its callback fills.
struct Messenger {
    loader: debug_utils::Instance,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Boxed: the callback holds its address.
    messages: Box<Messages>,
}

/// The instance and what hangs off it, destroyed together after the device.
struct Instance {
    entry: ash::Entry,
    instance: ash::Instance,
    /// VK_EXT_debug_utils is enabled.
    debug_utils: bool,
    messenger: Option<Messenger>,
    surface: Option<(khr::surface::Instance, vk::SurfaceKHR)>,
}

pub struct Gpu {
    pub device: ash::Device,
    /// Names and labels, where VK_EXT_debug_utils is enabled.
    debug_utils: Option<debug_utils::Device>,
    pub physical: vk::PhysicalDevice,
    pub queue_family: u32,
    pub info: DeviceInfo,
    queue: Mutex<vk::Queue>,
    /// `one_shot`'s command buffers, allocated, recorded and freed under its lock.
    one_shot_pool: Mutex<vk::CommandPool>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// How many times the host waited for the whole device or queue
    /// (`wait_idle`, `one_shot`): none in a viewer's steady state.
    idle_waits: std::sync::atomic::AtomicU64,
    /// The compute passes' workgroups are this square (src/gpu/limits.rs).
    pub workgroup_side: u32,
    /// Pass 2's pipelines have their kernel size as a constant.
    pub specialise_kernel: bool,
    /// The depth targets' format (src/gpu/limits.rs).
    pub depth_format: vk::Format,
    instance: Instance,
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call.
    let text = unsafe { (*data).message_as_c_str() }.map(|m| m.to_string_lossy().into_owned()).unwrap_or_default();
    // SAFETY: as above: the arrays hold the counts they give.
    let (objects, labels) = unsafe { named_objects_and_labels(&*data) };
    let line = format!("{severity:?}: {text} [objects: {objects}] [labels: {labels}]");
    // SAFETY: `user` is the address of `Messenger::messages`, which outlives the messenger.
    if let Ok(mut list) = unsafe { &*(user as *const Messages) }.lock() {
        list.push(line);
    }
    vk::FALSE
}

/// The names of the objects a message is about, and the command-buffer
/// labels open when it was made.
///
/// # Safety
/// `data` is what the layer passed to the callback.
unsafe fn named_objects_and_labels(data: &vk::DebugUtilsMessengerCallbackDataEXT) -> (String, String) {
    fn slice<'a, T>(p: *const T, n: u32) -> &'a [T] {
        if p.is_null() || n == 0 {
            &[]
        } else {
            // SAFETY: the caller's `data` holds `n` items at `p` for the callback's duration.
            unsafe { std::slice::from_raw_parts(p, n as usize) }
        }
    }
    let objects: &[vk::DebugUtilsObjectNameInfoEXT] = slice(data.p_objects, data.object_count);
    let names: Vec<String> = objects
        .iter()
        // SAFETY: the names are NUL-terminated strings the layer gives, or null.
        .filter_map(|o| unsafe { o.object_name_as_c_str() })
        .map(|n| n.to_string_lossy().into_owned())
        .collect();
    let labels: &[vk::DebugUtilsLabelEXT] = slice(data.p_cmd_buf_labels, data.cmd_buf_label_count);
    let labels: Vec<String> = labels
        .iter()
        // SAFETY: as above.
        .filter_map(|l| unsafe { l.label_name_as_c_str() })
        .map(|n| n.to_string_lossy().into_owned())
        .collect();
    (names.join(", "), labels.join(" > "))
}

impl Instance {
    fn new(options: &GpuOptions) -> Result<Instance> {
        // SAFETY: loading the Vulkan library runs no code of ours; nothing else loads it concurrently.
        let entry = unsafe { ash::Entry::load() }.map_err(|_| {
            Error::NoDevice(
                "no Vulkan loader (libvulkan.so.1) was found: install one and a driver (on Debian: apt-get install libvulkan1 mesa-vulkan-drivers)".into(),
            )
        })?;
        let (layers, extensions) = instance_layers_and_extensions(&entry, options)?;
        let debug_utils = extensions.contains(&debug_utils::NAME.as_ptr());
        let app = vk::ApplicationInfo::default().application_name(c"fiberpencil").api_version(API_VERSION);
        let info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        // SAFETY: the create info and the names it points to live across the call.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|r| match r {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice(
                "no Vulkan driver was found: install one (on Debian: apt-get install mesa-vulkan-drivers)".into(),
            ),
            result => Error::Vulkan { call: "vkCreateInstance", result },
        })?;
        // From here on, dropping `made` destroys what was made so far.
        let mut made = Instance { entry, instance, debug_utils, messenger: None, surface: None };
        if options.validation {
            made.messenger = Some(made.messenger()?);
        }
        if let Some(w) = &options.window {
            // SAFETY: the window outlives the surface: the viewer drops the GPU before its window.
            let surface = unsafe { ash_window::create_surface(&made.entry, &made.instance, w.display, w.window, None) }
                .map_err(|r| Error::NoDevice(format!("no Vulkan surface could be made for the window ({r})")))?;
            made.surface = Some((khr::surface::Instance::new(&made.entry, &made.instance), surface));
        }
        Ok(made)
    }

    fn messenger(&self) -> Result<Messenger> {
        let messages = Box::new(Mutex::new(Vec::new()));
        let loader = debug_utils::Instance::new(&self.entry, &self.instance);
        let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(on_message))
            .user_data(&*messages as *const Messages as *mut c_void);
        // SAFETY: the user data stays at its address until the messenger is destroyed (`Instance::drop`).
        let messenger =
            unsafe { loader.create_debug_utils_messenger(&info, None) }.vk("vkCreateDebugUtilsMessengerEXT")?;
        Ok(Messenger { loader, messenger, messages })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the device and everything made on it are gone (Gpu::drop ran,
        // or no device was made); each handle is destroyed once, children first.
        unsafe {
            if let Some((loader, surface)) = self.surface.take() {
                loader.destroy_surface(surface, None);
            }
            if let Some(m) = self.messenger.take() {
                m.loader.destroy_debug_utils_messenger(m.messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// The validation layer and its extension where asked for, and the
/// window's surface extensions; a sentence where one is missing.
fn instance_layers_and_extensions(
    entry: &ash::Entry,
    options: &GpuOptions,
) -> Result<(Vec<*const i8>, Vec<*const i8>)> {
    let mut layers = Vec::new();
    let mut extensions = Vec::new();
    if options.validation {
        // SAFETY: a query with no pointers of ours.
        let available =
            unsafe { entry.enumerate_instance_layer_properties() }.vk("vkEnumerateInstanceLayerProperties")?;
        if !available.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)) {
            return Err(Error::NoDevice(
                "validation was asked for but VK_LAYER_KHRONOS_validation is not installed (on Debian: apt-get install vulkan-validationlayers)".into(),
            ));
        }
        layers.push(VALIDATION_LAYER.as_ptr());
    }
    // Names and labels for capture tools, wherever the loader offers them.
    // SAFETY: a query with no pointers of ours.
    let available =
        unsafe { entry.enumerate_instance_extension_properties(None) }.vk("vkEnumerateInstanceExtensionProperties")?;
    let offered = available.iter().any(|a| a.extension_name_as_c_str() == Ok(debug_utils::NAME));
    if options.validation || (options.debug_names && offered) {
        extensions.push(debug_utils::NAME.as_ptr());
    }
    if let Some(w) = &options.window {
        let needed = ash_window::enumerate_required_extensions(w.display).map_err(|_| {
            Error::NoDevice("Vulkan cannot draw to windows on this display (no surface extension for it)".into())
        })?;
        for &ext in needed {
            // SAFETY: ash-window's names are static NUL-terminated strings.
            let name = unsafe { CStr::from_ptr(ext) };
            if !available.iter().any(|a| a.extension_name_as_c_str() == Ok(name)) {
                return Err(Error::NoDevice(format!(
                    "the Vulkan loader lacks {}, needed to draw to a window on this display",
                    name.to_string_lossy()
                )));
            }
        }
        extensions.extend_from_slice(needed);
    }
    Ok((layers, extensions))
}

/// The best device with a graphics queue (that presents to `surface`, if
/// given) whose name contains `wanted`: discrete before integrated before
/// virtual before CPU.
fn pick_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
    surface: Option<&(khr::surface::Instance, vk::SurfaceKHR)>,
) -> Result<(vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> {
    // SAFETY: queries on a live instance.
    let devices = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let mut candidates = Vec::new();
    let (mut names, mut named) = (Vec::new(), false);
    let matches = |name: &str| wanted.is_none_or(|w| name.to_lowercase().contains(&w.to_lowercase()));
    for pd in devices {
        // SAFETY: queries on a device of this instance.
        let (props, families) = unsafe {
            (instance.get_physical_device_properties(pd), instance.get_physical_device_queue_family_properties(pd))
        };
        let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        names.push(format!("{name:?}"));
        named |= matches(&name);
        let presents = |family: usize| match surface {
            // SAFETY: the surface belongs to this instance.
            Some((loader, surface)) => unsafe {
                loader.get_physical_device_surface_support(pd, family as u32, *surface).unwrap_or(false)
            },
            None => true,
        };
        let Some(family) =
            // The passes record graphics and compute work on one queue.
            (0..families.len()).find(|&i| {
                families[i].queue_flags.contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE) && presents(i)
            })
        else {
            continue;
        };
        if !matches(&name) {
            continue;
        }
        let rank = match props.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            _ => 3,
        };
        candidates.push((rank, pd, family as u32, props));
    }
    candidates.sort_by_key(|c| c.0);
    candidates.into_iter().next().map(|(_, pd, f, p)| (pd, f, p)).ok_or_else(|| {
        Error::NoDevice(match wanted {
            _ if named && surface.is_some() => {
                "no Vulkan device can present to this window's surface".into()
            }
            Some(w) => format!(
                "no Vulkan device with graphics and compute whose name contains {w:?} was found (FIBERPENCIL_DEVICE; the devices: {})",
                if names.is_empty() { "none".into() } else { names.join(", ") }
            ),
            None => "no Vulkan device with graphics and compute was found: install a Vulkan driver (on Debian: apt-get install mesa-vulkan-drivers)".into(),
        })
    })
}

fn device_info(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    props: &vk::PhysicalDeviceProperties,
    family: u32,
    pipeline_statistics: bool,
    debug_names: bool,
) -> DeviceInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: queries on a device of this instance; `props2` chains only `driver`, alive here.
    let family = unsafe {
        instance.get_physical_device_properties2(physical, &mut props2);
        instance.get_physical_device_queue_family_properties(physical)[family as usize]
    };
    // The queue's own family says whether it takes timestamps
    // (timestampComputeAndGraphics says whether every such family does).
    let timestamps = family.timestamp_valid_bits > 0;
    let v = props.api_version;
    DeviceInfo {
        name: props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
        driver_name: driver.driver_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
        driver_info: driver.driver_info_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
        driver_version: props.driver_version,
        api_version: format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v)),
        timestamp_period_ns: timestamps.then_some(props.limits.timestamp_period as f64),
        timestamp_valid_bits: family.timestamp_valid_bits,
        min_uniform_offset: props.limits.min_uniform_buffer_offset_alignment.max(1),
        max_storage_buffer_range: props.limits.max_storage_buffer_range as u64,
        pipeline_statistics,
        debug_names,
        cpu: props.device_type == vk::PhysicalDeviceType::CPU,
    }
}

/// The device with one queue of `family`, the swapchain extension where it
/// draws to a window, and pipeline-statistics queries where it has them
/// (whether it does is returned).
fn create_device(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    family: u32,
    (window, workgroup_side, depth16): (bool, Option<u32>, bool),
) -> Result<(ash::Device, bool, super::limits::Enable)> {
    let priorities = [1.0];
    let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&priorities)];
    let extensions = if window { vec![khr::swapchain::NAME.as_ptr()] } else { Vec::new() };
    // SAFETY: queries on a device of this instance.
    let (supported, props) =
        unsafe { (instance.get_physical_device_features(physical), instance.get_physical_device_properties(physical)) };
    let statistics = supported.pipeline_statistics_query == vk::TRUE;
    // SAFETY: a query on a device of this instance.
    let format = |f| unsafe { instance.get_physical_device_format_properties(physical, f) }.optimal_tiling_features;
    let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
    let mut enable =
        super::limits::check((props.api_version, &props.limits), &supported, &format).map_err(|lacks| {
            Error::NoDevice(format!("the Vulkan device {name} cannot draw fiberpencil's frames: {}", lacks.join("; ")))
        })?;
    if let Some(side) = workgroup_side {
        if ![8, 16].contains(&side) || !super::limits::takes_workgroups(&props.limits, side) {
            return Err(Error::Usage(format!("{name} cannot run the compute passes in {side}x{side} workgroups")));
        }
        enable.workgroup_side = side;
    }
    if depth16 {
        enable.depth_format = super::limits::FALLBACK_DEPTH_FORMAT;
    }
    let features = vk::PhysicalDeviceFeatures::default()
        .pipeline_statistics_query(statistics)
        .multi_draw_indirect(true)
        .draw_indirect_first_instance(true)
        .full_draw_index_uint32(enable.full_draw_index_uint32);
    let info = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queues)
        .enabled_extension_names(&extensions)
        .enabled_features(&features);
    // SAFETY: the create info and what it points to live across the call.
    let device = unsafe { instance.create_device(physical, &info, None) }.vk("vkCreateDevice")?;
    Ok((device, statistics, enable))
}

/// The allocator and the one-shot command pool of a new device.
fn device_objects(
    instance: &ash::Instance,
    device: &ash::Device,
    physical: vk::PhysicalDevice,
    family: u32,
) -> Result<(Allocator, vk::CommandPool)> {
    let allocator = Allocator::new(&AllocatorCreateDesc {
        instance: instance.clone(),
        device: device.clone(),
        physical_device: physical,
        debug_settings: Default::default(),
        buffer_device_address: false,
        allocation_sizes: Default::default(),
    })
    .map_err(|e| Error::NoDevice(format!("the GPU memory allocator could not start: {e}")))?;
    let info = vk::CommandPoolCreateInfo::default().queue_family_index(family);
    // SAFETY: a plain create on a live device.
    match unsafe { device.create_command_pool(&info, None) } {
        Ok(pool) => Ok((allocator, pool)),
        Err(result) => Err(Error::Vulkan { call: "vkCreateCommandPool", result }),
    }
}

impl Gpu {
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>> {
        let instance = Instance::new(options)?;
        let (physical, queue_family, props) =
            pick_device(&instance.instance, options.device.as_deref(), instance.surface.as_ref())?;
        let (device, statistics, enable) = create_device(
            &instance.instance,
            physical,
            queue_family,
            (instance.surface.is_some(), options.workgroup_side, options.depth16),
        )?;
        let (allocator, pool) = match device_objects(&instance.instance, &device, physical, queue_family) {
            Ok(objects) => objects,
            Err(e) => {
                // SAFETY: nothing was made on the device (a failed allocator frees what it made).
                unsafe { device.destroy_device(None) };
                return Err(e);
            }
        };
        // SAFETY: the device was made with one queue of this family.
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let debug_utils = instance.debug_utils.then(|| debug_utils::Device::new(&instance.instance, &device));
        let info = device_info(&instance.instance, physical, &props, queue_family, statistics, debug_utils.is_some());
        let gpu = Arc::new(Gpu {
            info,
            debug_utils,
            device,
            physical,
            queue_family,
            queue: Mutex::new(queue),
            one_shot_pool: Mutex::new(pool),
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            idle_waits: Default::default(),
            workgroup_side: enable.workgroup_side,
            depth_format: enable.depth_format,
            specialise_kernel: options.specialise_kernel.unwrap_or(true),
            instance,
        });
        gpu.with_queue(|queue| gpu.name(queue, "queue"));
        Ok(gpu)
    }

    /// Names `handle` for capture tools and validation messages (nothing
    /// without VK_EXT_debug_utils).
    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        let (Some(d), Ok(name)) = (&self.debug_utils, CString::new(name)) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
        // SAFETY: the handle was made on this device and is alive; a failure only loses the name.
        let _ = unsafe { d.set_debug_utils_object_name(&info) };
    }

    /// Opens a label in `cmd` (a pass, a step) for capture tools.
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        let (Some(d), Ok(name)) = (&self.debug_utils, CString::new(name)) else { return };
        let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
        // SAFETY: `cmd` is recording; labels are balanced by `end_label`.
        unsafe { d.cmd_begin_debug_utils_label(cmd, &label) };
    }

    /// Closes the label `begin_label` opened last in `cmd`.
    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(d) = &self.debug_utils {
            // SAFETY: `cmd` is recording and has a label open.
            unsafe { d.cmd_end_debug_utils_label(cmd) };
        }
    }

    pub fn entry(&self) -> &ash::Entry {
        &self.instance.entry
    }

    pub fn instance(&self) -> &ash::Instance {
        &self.instance.instance
    }

    /// The window's surface, where `GpuOptions::window` was given.
    pub fn surface(&self) -> Option<(&khr::surface::Instance, vk::SurfaceKHR)> {
        self.instance.surface.as_ref().map(|(loader, surface)| (loader, *surface))
    }

    /// The validation layer's warnings and errors so far.
    pub fn validation_messages(&self) -> Vec<String> {
        match &self.instance.messenger {
            Some(m) => m.messages.lock().map(|l| l.clone()).unwrap_or_default(),
            None => Vec::new(),
        }
    }

    /// Fails if the validation layer said anything so far.
    pub fn check_validation(&self) -> Result<()> {
        self.check_validation_since(0)
    }

    /// Fails if the validation layer spoke after its first `seen` messages, naming the first new one.
    pub fn check_validation_since(&self, seen: usize) -> Result<()> {
        let messages = self.validation_messages();
        let new = messages.get(seen..).unwrap_or_default();
        let (n, s) = (new.len(), if new.len() == 1 { "" } else { "s" });
        match new.first() {
            None => Ok(()),
            Some(first) => {
                Err(Error::Usage(format!("the validation layer reported {n} message{s}, the first: {first}")))
            }
        }
    }

    pub(crate) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        self.allocator.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Allocations still alive in the allocator (0 once every resource is dropped).
    pub fn live_allocations(&self) -> usize {
        self.allocator().generate_report().allocations.len()
    }

    /// How many times the host has waited for the device or its queue to
    /// be idle.
    pub fn idle_waits(&self) -> u64 {
        self.idle_waits.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Runs `f` with the queue while no other thread submits to it.
    pub fn with_queue<R>(&self, f: impl FnOnce(vk::Queue) -> R) -> R {
        let queue = self.queue.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        f(*queue)
    }

    /// Submits to the queue.
    pub fn submit(&self, submits: &[vk::SubmitInfo], fence: vk::Fence) -> Result<()> {
        // SAFETY: the queue is locked; the caller's command buffers, semaphores and fence are alive and recorded.
        self.with_queue(|queue| unsafe { self.device.queue_submit(queue, submits, fence) }).vk("vkQueueSubmit")
    }

    /// Records `f` into a command buffer, submits it and waits for it.
    pub fn one_shot(&self, f: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let pool = self.one_shot_pool.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(*pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is locked for as long as its command buffer lives.
        let cmd = unsafe { self.device.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0];
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            // SAFETY: a new command buffer of the locked pool.
            unsafe { self.device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
            f(cmd);
            // SAFETY: as above; `f` recorded into it.
            unsafe { self.device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
            let cmds = [cmd];
            self.submit(&[vk::SubmitInfo::default().command_buffers(&cmds)], vk::Fence::null())?;
            self.idle_waits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            // SAFETY: the queue is locked while waited on.
            self.with_queue(|queue| unsafe { self.device.queue_wait_idle(queue) }).vk("vkQueueWaitIdle")
        })();
        // SAFETY: the buffer finished (waited on above) or was never submitted.
        unsafe { self.device.free_command_buffers(*pool, &[cmd]) };
        result
    }

    /// Waits until the device is idle (every queue locked, as Vulkan requires).
    pub fn wait_idle(&self) {
        self.idle_waits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        // Nothing useful can be done if this fails: the device is lost either way.
        // SAFETY: the only queue is locked.
        let _ = self.with_queue(|_| unsafe { self.device.device_wait_idle() });
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        self.wait_idle();
        // SAFETY: every object made on the device holds an Arc of this Gpu, so
        // all are gone; the allocator goes before the device it allocated from.
        unsafe {
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_command_pool(*self.one_shot_pool.get_mut().unwrap_or_else(|p| p.into_inner()), None);
            self.device.destroy_device(None);
        }
    }
}
