//! Formulas on the GPU: a system's formulas compiled to WGSL
//! (`casimir::render::kernels`) against the core's f64 evaluation, and the
//! kernels' fates against the CPU's, for typed systems on ℝ³ ([`typed`]) and
//! systems on ℝⁿ ([`rn`]).
//!
//! They need an adapter that computes; `scripts/check.sh` runs them on Mesa's
//! lavapipe (and again on llvmpipe's GL), hence `#[ignore]` for a plain
//! `cargo test`. Both evaluate generated WGSL through [`dispatch`].

mod rn;
mod typed;

use casimir::native::headless::Gpu;
use wgpu::util::DeviceExt as _;

/// Runs the compute shader `source` (entry point `main`, binding 0 the
/// `input` read-only, binding 1 an output of the same size) over `count`
/// invocations in workgroups of 64, and reads the output back.
fn dispatch(gpu: &Gpu, source: String, input: &[u8], count: usize) -> Vec<u8> {
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: None,
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: None,
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: input,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = input.size();
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((count as u32).div_ceil(64), 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &staging, 0, size);
    gpu.queue.submit(Some(encoder.finish()));
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.expect("the output maps"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the GPU finishes");
    staging
        .slice(..)
        .get_mapped_range()
        .expect("the mapped output")
        .to_vec()
}
