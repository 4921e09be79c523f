//! The headless GPU: an instance, adapter, device and queue on any backend
//! ([`Backend`], `--backend`), CPU adapters included, with the limits asked
//! for ([`DeviceLimits`], `--limits`). The adapter is picked by
//! `WGPU_ADAPTER_NAME` where it is set (a name that matches none is a usage
//! error listing the adapters there are), else by wgpu; a backend that is
//! not there is a usage error naming `--backend`.

use anyhow::{Context as _, anyhow};
use image::RgbaImage;

use super::flags::UsageError;
use crate::render::target_texture;

/// A headless GPU: instance, adapter, device and queue.
pub struct Gpu {
    /// The instance.
    pub instance: wgpu::Instance,
    /// The adapter wgpu chose.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// The graphics API a headless picture is drawn with (`--backend`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// Whatever wgpu picks, honouring `WGPU_BACKEND` where it is set.
    #[default]
    Any,
    /// Vulkan (Mesa's lavapipe on a machine without a GPU).
    Vulkan,
    /// OpenGL / OpenGL ES (Mesa's llvmpipe through EGL; what WebGL2 is like).
    Gl,
    /// Metal (macOS).
    Metal,
    /// Direct3D 12 (Windows).
    Dx12,
}

impl Backend {
    /// wgpu's set for this choice (`None` for [`Backend::Any`]).
    #[must_use]
    pub fn backends(self) -> Option<wgpu::Backends> {
        match self {
            Self::Any => None,
            Self::Vulkan => Some(wgpu::Backends::VULKAN),
            Self::Gl => Some(wgpu::Backends::GL),
            Self::Metal => Some(wgpu::Backends::METAL),
            Self::Dx12 => Some(wgpu::Backends::DX12),
        }
    }

    /// The flag's value (`None` for [`Backend::Any`]).
    #[must_use]
    pub fn label(self) -> Option<&'static str> {
        match self {
            Self::Any => None,
            Self::Vulkan => Some("vulkan"),
            Self::Gl => Some("gl"),
            Self::Metal => Some("metal"),
            Self::Dx12 => Some("dx12"),
        }
    }
}

/// The device limits a headless picture asks for (`--limits`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum DeviceLimits {
    /// What the cloud needs where the adapter computes (wgpu's downlevel
    /// limits), else WebGL2's.
    #[default]
    Adapter,
    /// WebGL2's, as the page's WebGL2 path has: no compute, so a cloud runs
    /// on the CPU and is drawn as instanced sprites.
    Webgl2,
}

impl DeviceLimits {
    /// Applies the choice to `limits` (the adapter's, as [`Gpu::open`]
    /// starts from).
    pub fn apply(self, limits: &mut wgpu::Limits) {
        if self == Self::Webgl2 {
            *limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(limits.clone());
        }
    }
}

/// Why [`pick_adapter`] found none.
enum Pick {
    /// `WGPU_ADAPTER_NAME` is set and no adapter's name contains it.
    NoMatch(String),
    /// wgpu offered no adapter on the instance's backends.
    None(wgpu::RequestAdapterError),
}

/// The adapter on `instance`'s backends whose name contains
/// `WGPU_ADAPTER_NAME` (case-insensitive; e.g. "llvmpipe" for reproducible
/// snapshots), or wgpu's default choice where it is not set. (wgpu's own
/// `initialize_adapter_from_env` panics on a name that matches nothing.)
fn pick_adapter(instance: &wgpu::Instance) -> Result<wgpu::Adapter, Pick> {
    match std::env::var("WGPU_ADAPTER_NAME") {
        Ok(name) if !name.is_empty() => {
            let wanted = name.to_lowercase();
            pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
                .into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&wanted))
                .ok_or(Pick::NoMatch(name))
        }
        _ => pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            ..Default::default()
        }))
        .map_err(Pick::None),
    }
}

/// Every adapter wgpu finds on this machine, on any backend, as
/// `Backend: name` (for the message of a `--backend` that is not there).
#[must_use]
pub fn available_adapters() -> Vec<String> {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    descriptor.backends = wgpu::Backends::all();
    let instance = wgpu::Instance::new(descriptor);
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(|a| {
            let info = a.get_info();
            format!("{:?}: {}", info.backend, info.name)
        })
        .collect()
}

/// `WGPU_BACKEND`, where it is set, names at least one graphics API (wgpu
/// would otherwise quietly enable none and report no adapter).
///
/// # Errors
/// A [`UsageError`] naming the variable and the values it takes.
fn check_backend_variable() -> Result<(), UsageError> {
    match std::env::var("WGPU_BACKEND") {
        Ok(value)
            if !value.trim().is_empty() && wgpu::Backends::from_comma_list(&value).is_empty() =>
        {
            Err(UsageError(format!(
                "WGPU_BACKEND={}: names no graphics API; use vulkan, gl, metal, dx12 or webgpu (comma-separated), or leave it unset and choose with --backend",
                crate::setting::params::shown(&value)
            )))
        }
        _ => Ok(()),
    }
}

impl Gpu {
    /// Any adapter wgpu finds (respecting `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`),
    /// CPU adapters included.
    ///
    /// # Errors
    /// No adapter or no device.
    pub fn new() -> anyhow::Result<Self> {
        Self::open(Backend::Any, |_| {})
    }

    /// [`Gpu::new`] on the given backend (`--backend`).
    ///
    /// # Errors
    /// No adapter on that backend (a [`UsageError`] naming `--backend` and
    /// listing the adapters there are), or no device.
    pub fn on(backend: Backend) -> anyhow::Result<Self> {
        Self::open(backend, |_| {})
    }

    /// [`Gpu::new`] with the device's limits changed by `edit` (the tests
    /// lower one to see what the renderer does at it).
    ///
    /// # Errors
    /// No adapter or no device.
    pub fn with_limits(edit: impl FnOnce(&mut wgpu::Limits)) -> anyhow::Result<Self> {
        Self::open(Backend::Any, edit)
    }

    /// [`Gpu::on`] with the device's limits changed by `edit`.
    ///
    /// # Errors
    /// As [`Gpu::on`].
    pub fn open(backend: Backend, edit: impl FnOnce(&mut wgpu::Limits)) -> anyhow::Result<Self> {
        check_backend_variable()?;
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if let Some(backends) = backend.backends() {
            descriptor.backends = backends;
        }
        let instance = wgpu::Instance::new(descriptor);
        let adapter = pick_adapter(&instance).map_err(|why| -> anyhow::Error {
            let there = available_adapters();
            let there = if there.is_empty() { "none".to_owned() } else { there.join(", ") };
            match (backend, why) {
                (_, Pick::NoMatch(name)) => UsageError(format!(
                    "WGPU_ADAPTER_NAME={name}: no adapter{} has that in its name; the adapters there are: {there}",
                    backend.label().map_or(String::new(), |b| format!(" on --backend {b}"))
                ))
                .into(),
                (Backend::Any, Pick::None(e)) => anyhow!(
                    "no graphics adapter found ({e}); on Linux install Mesa's lavapipe (mesa-vulkan-drivers) or llvmpipe (libegl-mesa0)"
                ),
                (_, Pick::None(_)) => {
                    let name = backend.label().unwrap_or_default();
                    UsageError(format!(
                        "--backend {name}: no {name} adapter here; the adapters there are: {there}"
                    ))
                    .into()
                }
            }
        })?;
        // The cloud's compute shader needs the downlevel limits where the
        // adapter computes; elsewhere WebGL2's, as the page has.
        let computes = adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS);
        let base = if computes {
            wgpu::Limits::downlevel_defaults()
        } else {
            wgpu::Limits::downlevel_webgl2_defaults()
        };
        let mut limits = base.using_resolution(adapter.limits());
        edit(&mut limits);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("casimir headless device"),
            required_limits: limits,
            ..Default::default()
        }))
        .context("creating a device on the graphics adapter")?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// The adapter's name and backend, for logs.
    #[must_use]
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    pub fn target(&self, size: (u32, u32)) -> wgpu::Texture {
        target_texture(&self.device, "headless target", size)
    }

    /// Copies a `TARGET_FORMAT` texture into an image.
    ///
    /// # Errors
    /// Mapping the read-back buffer failed.
    pub fn read(&self, texture: &wgpu::Texture) -> anyhow::Result<RgbaImage> {
        let (w, h, pixels) =
            crate::render::readback::Readback::start(&self.device, &self.queue, texture)
                .wait(&self.device)
                .map_err(|e| anyhow!(e))?;
        RgbaImage::from_raw(w, h, pixels).ok_or_else(|| anyhow!("read-back size mismatch"))
    }
}
