//! The raster pipelines on the GPU: a compute pass writes an rgba8uint
//! storage texture, which is copied to a buffer (rows padded to 256 bytes,
//! as wgpu requires) and read back.

use super::Raster;
use super::colorize::FieldImage;
use super::view::ViewParams;
use crate::backend::gpu::GpuContext;
use crate::error::{Error, Result};

const COLORIZE: &str = include_str!("../../shaders/colorize.wgsl");
const VIEW: &str = include_str!("../../shaders/view.wgsl");

/// The colorize and view pipelines, compiled once per device.
pub struct RasterPipelines {
    colorize: Pipeline,
    view: Pipeline,
}

struct Pipeline {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

fn pipeline(ctx: &GpuContext, label: &str, source: &str) -> Pipeline {
    let device = &ctx.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let buffer = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[
            buffer(0, wgpu::BufferBindingType::Uniform),
            buffer(1, wgpu::BufferBindingType::Storage { read_only: true }),
            buffer(2, wgpu::BufferBindingType::Storage { read_only: true }),
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: wgpu::TextureFormat::Rgba8Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                count: None,
            },
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    Pipeline { layout, pipeline }
}

impl RasterPipelines {
    pub fn new(ctx: &GpuContext) -> Result<Self> {
        let p = RasterPipelines { colorize: pipeline(ctx, "colorize.wgsl", COLORIZE), view: pipeline(ctx, "view.wgsl", VIEW) };
        ctx.check("compiling the raster shaders")?;
        Ok(p)
    }

    /// colorize.wgsl: the GPU twin of [`super::colorize::colorize_cpu`].
    pub fn colorize(&self, ctx: &GpuContext, image: &FieldImage) -> Result<Raster> {
        let params = image.params();
        run(
            ctx,
            &self.colorize,
            bytemuck::bytes_of(&params),
            bytemuck::cast_slice(&image.field_for_shader()),
            bytemuck::cast_slice(&image.lut()),
            (params.width, params.height),
        )
    }

    /// view.wgsl: the GPU twin of [`super::view::view_cpu`].
    pub fn view(&self, ctx: &GpuContext, params: &ViewParams, volume: &[u32], lut: &[u32]) -> Result<Raster> {
        run(
            ctx,
            &self.view,
            bytemuck::bytes_of(params),
            bytemuck::cast_slice(volume),
            bytemuck::cast_slice(lut),
            (params.width, params.height),
        )
    }
}

/// Dispatch one raster pipeline over a `size` image and read the texture back.
fn run(ctx: &GpuContext, p: &Pipeline, uniform: &[u8], data: &[u8], lut: &[u8], size: (u32, u32)) -> Result<Raster> {
    use wgpu::util::DeviceExt;
    let (width, height) = size;
    let max = ctx.limits.max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(Error::BeyondGpu(format!("a {width}×{height} image exceeds the GPU's {max}-pixel texture limit")));
    }
    let device = &ctx.device;
    let init = |label, contents: &[u8], usage| {
        // Storage bindings may not be empty.
        let contents = if contents.is_empty() { &[0u8; 4][..] } else { contents };
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    };
    let uniform = init("params", uniform, wgpu::BufferUsages::UNIFORM);
    let data = init("data", data, wgpu::BufferUsages::STORAGE);
    let lut = init("lut", lut, wgpu::BufferUsages::STORAGE);
    let extent = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("raster"),
        size: extent,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Uint,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("raster"),
        layout: &p.layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: data.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: lut.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&view) },
        ],
    });
    // Texture-to-buffer copies need rows padded to 256 bytes.
    let row_bytes = width * 4;
    let padded = row_bytes.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("raster readback"),
        size: padded as u64 * height as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("raster") });
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("raster"), timestamp_writes: None });
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(width.div_ceil(16), height.div_ceil(16), 1);
    }
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(height) },
        },
        extent,
    );
    let submission = ctx.queue.submit([encoder.finish()]);
    ctx.map_read(&readback, padded as u64 * height as u64, submission)?;
    let mut raster = Raster::new(width, height);
    {
        let mapped = readback.slice(..).get_mapped_range().map_err(|e| Error::Gpu(format!("{e}")))?;
        for (y, row) in mapped.chunks(padded as usize).take(height as usize).enumerate() {
            for (x, px) in row[..row_bytes as usize].chunks_exact(4).enumerate() {
                raster.pixels[y * width as usize + x] = [px[0], px[1], px[2], px[3]];
            }
        }
    }
    readback.unmap();
    ctx.check("rendering a raster")?;
    Ok(raster)
}
