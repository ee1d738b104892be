//! The Vulkan instance, device, queue and allocator, and the validation
//! layer's messages. Every other GPU object holds an `Arc<Gpu>`, so the
//! context is destroyed last.

use std::ffi::{c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use ash::{ext::debug_utils, khr, vk};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// The window a viewer draws into: the instance gets the display's surface
/// extensions, the device must present to it.
#[derive(Clone, Copy, Debug)]
pub struct WindowHandles {
    pub display: raw_window_handle::RawDisplayHandle,
    pub window: raw_window_handle::RawWindowHandle,
}

#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Turn on VK_LAYER_KHRONOS_validation and record its messages.
    pub validation: bool,
    /// Pick the first device whose name contains this (case-insensitive).
    pub device: Option<String>,
    /// Create a surface for this window and a device that presents to it.
    pub window: Option<WindowHandles>,
}

impl GpuOptions {
    /// Options from the environment: FIBERPENCIL_VALIDATION=1 turns on the
    /// validation layer, FIBERPENCIL_DEVICE picks a device by name.
    pub fn from_env() -> Self {
        GpuOptions {
            validation: std::env::var("FIBERPENCIL_VALIDATION").is_ok_and(|v| v == "1"),
            device: std::env::var("FIBERPENCIL_DEVICE").ok(),
            window: None,
        }
    }
}

/// What the benchmark reports about the device.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub name: String,
    pub driver_name: String,
    pub driver_info: String,
    pub driver_version: u32,
    pub api_version: String,
    /// Nanoseconds per timestamp tick, or None where graphics and compute
    /// queues cannot take timestamps.
    pub timestamp_period_ns: Option<f64>,
    pub timestamp_valid_bits: u32,
}

type Messages = Mutex<Vec<String>>;

pub struct Gpu {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<(debug_utils::Instance, vk::DebugUtilsMessengerEXT, *mut Messages)>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub allocator: ManuallyDrop<Mutex<Allocator>>,
    pub command_pool: Mutex<vk::CommandPool>,
    pub info: DeviceInfo,
    /// The window's surface, where `GpuOptions::window` was given.
    pub surface: Option<(khr::surface::Instance, vk::SurfaceKHR)>,
}

// SAFETY: the raw pointer is the validation callback's message list, a
// Mutex owned by this struct and only freed in Drop.
unsafe impl Send for Gpu {}
unsafe impl Sync for Gpu {}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let text = unsafe { (*data).message_as_c_str() }.map(|m| m.to_string_lossy().into_owned()).unwrap_or_default();
    let line = format!("{severity:?}: {text}");
    eprintln!("vulkan validation: {line}");
    if let Ok(mut list) = unsafe { &*(user as *const Messages) }.lock() {
        list.push(line);
    }
    vk::FALSE
}

fn pick_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
    surface: Option<&(khr::surface::Instance, vk::SurfaceKHR)>,
) -> Result<(vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> {
    let devices = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let mut candidates = Vec::new();
    for pd in devices {
        let props = unsafe { instance.get_physical_device_properties(pd) };
        let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let presents = |family: usize| match surface {
            Some((loader, surface)) => unsafe {
                loader.get_physical_device_surface_support(pd, family as u32, *surface).unwrap_or(false)
            },
            None => true,
        };
        let Some(family) =
            (0..families.len()).find(|&i| families[i].queue_flags.contains(vk::QueueFlags::GRAPHICS) && presents(i))
        else {
            continue;
        };
        if wanted.is_some_and(|w| !name.to_lowercase().contains(&w.to_lowercase())) {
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
            _ if surface.is_some() => "no Vulkan device can present to this window's surface".into(),
            Some(w) => format!("no Vulkan device with graphics and compute whose name contains {w:?} was found"),
            None => "no Vulkan device with graphics and compute was found: install a Vulkan driver (on Debian: apt-get install mesa-vulkan-drivers)".into(),
        })
    })
}

impl Gpu {
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>> {
        let entry = unsafe { ash::Entry::load() }.map_err(|_| {
            Error::NoDevice(
                "no Vulkan loader (libvulkan.so.1) was found: install one and a driver (on Debian: apt-get install libvulkan1 mesa-vulkan-drivers)".into(),
            )
        })?;
        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if options.validation {
            let available =
                unsafe { entry.enumerate_instance_layer_properties() }.vk("vkEnumerateInstanceLayerProperties")?;
            if !available.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER)) {
                return Err(Error::NoDevice(
                    "validation was asked for but VK_LAYER_KHRONOS_validation is not installed (on Debian: apt-get install vulkan-validationlayers)".into(),
                ));
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(debug_utils::NAME.as_ptr());
        }
        if let Some(w) = &options.window {
            let needed = ash_window::enumerate_required_extensions(w.display).map_err(|_| {
                Error::NoDevice("Vulkan cannot draw to windows on this display (no surface extension for it)".into())
            })?;
            let available = unsafe { entry.enumerate_instance_extension_properties(None) }
                .vk("vkEnumerateInstanceExtensionProperties")?;
            for &ext in needed {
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
        let app_name = CString::new("fiberpencil").unwrap();
        let app = vk::ApplicationInfo::default().application_name(&app_name).api_version(vk::API_VERSION_1_2);
        let instance_info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        let instance = unsafe { entry.create_instance(&instance_info, None) }.map_err(|r| match r {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDevice(
                "no Vulkan driver was found: install one (on Debian: apt-get install mesa-vulkan-drivers)".into(),
            ),
            result => Error::Vulkan { call: "vkCreateInstance", result },
        })?;

        let debug = if options.validation {
            let messages: *mut Messages = Box::into_raw(Box::new(Mutex::new(Vec::new())));
            let loader = debug_utils::Instance::new(&entry, &instance);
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
                .user_data(messages as *mut c_void);
            let messenger =
                unsafe { loader.create_debug_utils_messenger(&info, None) }.vk("vkCreateDebugUtilsMessengerEXT")?;
            Some((loader, messenger, messages))
        } else {
            None
        };

        let surface = match &options.window {
            Some(w) => {
                let surface = unsafe { ash_window::create_surface(&entry, &instance, w.display, w.window, None) }
                    .map_err(|r| Error::NoDevice(format!("no Vulkan surface could be made for the window ({r})")))?;
                Some((khr::surface::Instance::new(&entry, &instance), surface))
            }
            None => None,
        };
        let (physical, queue_family, props) = pick_device(&instance, options.device.as_deref(), surface.as_ref())?;
        let priorities = [1.0];
        let queues =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let device_extensions = if surface.is_some() { vec![khr::swapchain::NAME.as_ptr()] } else { Vec::new() };
        let device_info =
            vk::DeviceCreateInfo::default().queue_create_infos(&queues).enabled_extension_names(&device_extensions);
        let device = unsafe { instance.create_device(physical, &device_info, None) }.vk("vkCreateDevice")?;
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| Error::NoDevice(format!("the GPU memory allocator could not start: {e}")))?;

        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let command_pool = unsafe { device.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;

        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        unsafe { instance.get_physical_device_properties2(physical, &mut props2) };
        let family = unsafe { instance.get_physical_device_queue_family_properties(physical) }[queue_family as usize];
        let timestamps = props.limits.timestamp_compute_and_graphics == vk::TRUE && family.timestamp_valid_bits > 0;
        let v = props.api_version;
        let info = DeviceInfo {
            name: props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
            driver_name: driver.driver_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
            driver_info: driver.driver_info_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned(),
            driver_version: props.driver_version,
            api_version: format!(
                "{}.{}.{}",
                vk::api_version_major(v),
                vk::api_version_minor(v),
                vk::api_version_patch(v)
            ),
            timestamp_period_ns: timestamps.then_some(props.limits.timestamp_period as f64),
            timestamp_valid_bits: family.timestamp_valid_bits,
        };

        Ok(Arc::new(Gpu {
            entry,
            instance,
            debug,
            physical,
            device,
            queue,
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            command_pool: Mutex::new(command_pool),
            info,
            surface,
        }))
    }

    /// The validation layer's warnings and errors so far.
    pub fn validation_messages(&self) -> Vec<String> {
        match &self.debug {
            Some((_, _, list)) => unsafe { &**list }.lock().map(|l| l.clone()).unwrap_or_default(),
            None => Vec::new(),
        }
    }

    /// Fails if the validation layer said anything so far.
    pub fn check_validation(&self) -> Result<()> {
        match self.validation_messages().len() {
            0 => Ok(()),
            n => Err(Error::Usage(format!("the validation layer reported {n} messages (printed above)"))),
        }
    }

    /// Allocations still alive in the allocator (0 once every resource is dropped).
    pub fn live_allocations(&self) -> usize {
        self.allocator.lock().unwrap().generate_report().allocations.len()
    }

    pub fn allocate_command_buffer(&self) -> Result<vk::CommandBuffer> {
        let pool = self.command_pool.lock().unwrap();
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(*pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        Ok(unsafe { self.device.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0])
    }

    pub fn free_command_buffer(&self, cmd: vk::CommandBuffer) {
        let pool = self.command_pool.lock().unwrap();
        unsafe { self.device.free_command_buffers(*pool, &[cmd]) };
    }

    /// Records `f` into a command buffer, submits it and waits for it.
    pub fn one_shot(&self, f: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
        let cmd = self.allocate_command_buffer()?;
        let result = (|| {
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            unsafe { self.device.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
            f(cmd);
            unsafe { self.device.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
            unsafe { self.device.queue_submit(self.queue, &submit, vk::Fence::null()) }.vk("vkQueueSubmit")?;
            unsafe { self.device.queue_wait_idle(self.queue) }.vk("vkQueueWaitIdle")
        })();
        self.free_command_buffer(cmd);
        result
    }

    pub fn wait_idle(&self) {
        // Nothing useful can be done if this fails: the device is lost either way.
        let _ = unsafe { self.device.device_wait_idle() };
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        unsafe {
            self.wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_command_pool(*self.command_pool.get_mut().unwrap(), None);
            self.device.destroy_device(None);
            if let Some((loader, surface)) = self.surface.take() {
                loader.destroy_surface(surface, None);
            }
            if let Some((loader, messenger, list)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
                drop(Box::from_raw(list));
            }
            self.instance.destroy_instance(None);
        }
    }
}
