//! A headless wgpu device for offscreen rendering (tests, CI, batch runs). The console
//! brings its own device instead; the renderer only ever borrows one.

use crate::error::{EngineError, Result};

/// How to install a software rasterizer when no adapter is found.
pub const NO_ADAPTER_HELP: &str = "no GPU adapter found; for software rendering install Mesa's \
lavapipe Vulkan driver (Debian: apt-get install mesa-vulkan-drivers libvulkan1), or run in lite \
mode, which needs no GPU";

/// A device and queue with what adapter they came from.
#[derive(Clone, Debug)]
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, backend, device type).
    pub adapter: wgpu::AdapterInfo,
}

impl Gpu {
    /// A headless device: Vulkan (Mesa's lavapipe in CI), Metal or DX12, or what
    /// `WGPU_BACKEND` names. `HEROIC_ADAPTER=cpu` prefers a software adapter.
    pub fn headless() -> Result<Self> {
        let backends = wgpu::Backends::from_env()
            .unwrap_or(wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let prefer_cpu = std::env::var("HEROIC_ADAPTER").is_ok_and(|v| v == "cpu");
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: if prefer_cpu {
                wgpu::PowerPreference::LowPower
            } else {
                wgpu::PowerPreference::HighPerformance
            },
            force_fallback_adapter: prefer_cpu,
            ..Default::default()
        }))
        .or_else(|_| {
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        })
        .map_err(|e| EngineError::Gpu(format!("{NO_ADAPTER_HELP} ({e})")))?;
        Self::from_adapter(&adapter)
    }

    /// Opens a device on `adapter` with the limits the renderer needs.
    pub fn from_adapter(adapter: &wgpu::Adapter) -> Result<Self> {
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("heroic headless"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| EngineError::Gpu(format!("could not open a device on {}: {e}", info.name)))?;
        Ok(Self {
            device,
            queue,
            adapter: info,
        })
    }

    /// "name (backend, device type)".
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.adapter.name, self.adapter.backend, self.adapter.device_type
        )
    }
}
