//! Copying a rendered texture back to the CPU without blocking the frame.
//!
//! [`Readback::start`] records a copy of the texture into a buffer (rows padded
//! to wgpu's 256-byte alignment), submits it and asks for the buffer to be
//! mapped; the map's callback sets a flag. [`Readback::try_take`] polls the
//! device (natively; in the browser the callback comes from its event loop),
//! and once the flag is set returns the unpadded RGBA rows. The app's scaled
//! PNG export polls it once a frame; the headless renderer waits on it.

use std::sync::{Arc, Mutex};

type Mapped = Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>;

/// A texture copy on its way to the CPU.
pub struct Readback {
    buffer: wgpu::Buffer,
    size: (u32, u32),
    padded_row: u32,
    mapped: Mapped,
}

/// Width, height and RGBA8 pixels, rows top to bottom.
pub type Pixels = (u32, u32, Vec<u8>);

impl Readback {
    /// Records and submits the copy of `texture` (4 bytes a pixel) and asks
    /// for the buffer's mapping.
    #[must_use]
    pub fn start(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Self {
        let (w, h) = (texture.width(), texture.height());
        let padded_row = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size: u64::from(padded_row) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("read-back encoder"),
        });
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(h),
                },
            },
            texture.size(),
        );
        queue.submit(Some(encoder.finish()));
        let mapped = Mapped::default();
        let done = mapped.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut slot) = done.lock() {
                *slot = Some(r);
            }
        });
        Self {
            buffer,
            size: (w, h),
            padded_row,
            mapped,
        }
    }

    /// The pixels once the copy has arrived, `None` while it has not; an error
    /// if mapping failed (the device was lost, for one).
    pub fn try_take(&self, device: &wgpu::Device) -> Option<Result<Pixels, String>> {
        let _ = device.poll(wgpu::PollType::Poll);
        let state = self.mapped.lock().ok()?.take()?;
        Some(
            state
                .map_err(|e| format!("reading the image back from the GPU: {e}"))
                .and_then(|()| self.unpad()),
        )
    }

    /// Waits for the copy (native only: the browser cannot block).
    ///
    /// # Errors
    /// Waiting for the device or mapping failed.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait(self, device: &wgpu::Device) -> Result<Pixels, String> {
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("waiting for the GPU: {e}"))?;
        self.try_take(device)
            .unwrap_or_else(|| Err("the read-back did not arrive after the wait".to_owned()))
    }

    fn unpad(&self) -> Result<Pixels, String> {
        let (w, h) = self.size;
        let data = self
            .buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| format!("reading the mapped buffer: {e:?}"))?;
        let mut pixels = Vec::with_capacity((w * h * 4) as usize);
        for row in data.chunks(self.padded_row as usize).take(h as usize) {
            pixels.extend_from_slice(&row[..(w * 4) as usize]);
        }
        drop(data);
        self.buffer.unmap();
        Ok((w, h, pixels))
    }
}
