//! The renderer's construction, step by step: the Vulkan device (and the
//! size check against its limits), the pipeline, the uniform buffers, the
//! rig's parts on the GPU, the render targets and the readback ring.

use super::*;
use wgpu::util::DeviceExt;

/// The adapter and device; sizes past the device's limits are refused.
pub(super) fn open_device(
    config: &RenderConfig,
) -> Result<(wgpu::Device, wgpu::Queue, String), RenderError> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::VULKAN;
    let instance = wgpu::Instance::new(desc);
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|_| RenderError::NoAdapter)?;
    let adapter_name = adapter.get_info().name;
    let limits = adapter.limits();
    let max = limits.max_texture_dimension_2d;
    // The readback buffer (rows padded to 256 bytes) must fit too.
    let readback_bytes = ((config.width as u64 * 4).div_ceil(ROW_ALIGN as u64) * ROW_ALIGN as u64)
        .saturating_mul(config.height as u64);
    if config.width == 0
        || config.height == 0
        || config.width > max
        || config.height > max
        || readback_bytes > limits.max_buffer_size
    {
        return Err(RenderError::Size {
            width: config.width,
            height: config.height,
            max,
        });
    }
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("headmotion"),
        required_features: wgpu::Features::empty(),
        required_limits: limits,
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .map_err(|e| RenderError::Device(e.to_string()))?;
    Ok((device, queue, adapter_name))
}

/// Which pipeline draws a part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct PipelineKey {
    /// Through the textured entry points (a texture, or alpha that
    /// matters); opaque untextured parts skip the per-pixel texture read,
    /// which costs a fifth of the frame on lavapipe at 512x512.
    pub textured: bool,
    pub double_sided: bool,
    /// Alpha blending, no depth writes.
    pub blend: bool,
    /// The bundled head's detail shading (rest positions and look masks
    /// as two more vertex buffers).
    pub detail: bool,
    /// Its hair and brow shells (instanced, one instance a layer).
    pub shell: bool,
    /// The bundled head's lashes (alpha-tested strands).
    pub lashes: bool,
    /// Detail and shell pipelines: what the draw computes ([`features`]).
    pub features: u8,
    /// An eye (the lids' shadow and the catch light), or the mouth or
    /// teeth (a highlight dimmed in their shade): the shader's `PART_EYE`
    /// and `PART_MOUTH`, compiled out of every other part's pipelines.
    pub eye: bool,
    pub mouth: bool,
}

/// What a detail pipeline computes (the shader's `DETAIL_*` constants).
pub(super) mod features {
    /// The hair's strands and highlight.
    pub const HAIR: u8 = 1;
    /// The brows' strands.
    pub const BROW: u8 = 2;
    /// The lips' lines and tight highlight.
    pub const LIPS: u8 = 4;
    /// Pores and lip lines as a bump.
    pub const PORES: u8 = 8;
    /// The hair's and brows' single strands (without: clumps of them, for
    /// pixels too wide for single ones).
    pub const STRANDS: u8 = 16;
    pub const ALL: u8 = HAIR | BROW | LIPS | PORES | STRANDS;
}

impl PipelineKey {
    pub fn of(part: &crate::face::Part) -> PipelineKey {
        use crate::face::AlphaMode;
        let textured = part.texture.is_some() || part.alpha != AlphaMode::Opaque;
        PipelineKey {
            textured,
            double_sided: part.double_sided,
            blend: part.alpha == AlphaMode::Blend,
            detail: part.look.is_some() && !textured,
            shell: false,
            lashes: part.name == "Lashes",
            features: 0,
            eye: matches!(part.attach, crate::face::Attach::Eye { .. }),
            mouth: part.narrow.is_some(),
        }
    }

    /// The key of this detail part's shells computing `features`.
    pub fn shell(self, features: u8) -> PipelineKey {
        PipelineKey {
            shell: true,
            features,
            ..self
        }
    }

    /// The key of this detail part's triangles that need `features`.
    pub fn with(self, features: u8) -> PipelineKey {
        PipelineKey { features, ..self }
    }
}

/// A detail part's triangles in draws by what they need, and the triangles
/// its shells repeat.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct DetailPlan {
    /// The part's triangles, grouped by the features they need.
    pub indices: Vec<u32>,
    /// (features, first index, index count) of each group.
    pub groups: Vec<(u8, u32, u32)>,
    /// The hair's shell triangles (a corner with hair) and their features.
    pub hair: Vec<u32>,
    pub hair_features: u8,
    /// The brows' shell triangles (a corner with brow, none with hair) and
    /// their features.
    pub brow: Vec<u32>,
    pub brow_features: u8,
}

impl DetailPlan {
    /// The same triangles in one draw computing every feature, as are the
    /// shells (the reference the groups are checked against).
    pub fn ungrouped(self) -> DetailPlan {
        let count = self.indices.len() as u32;
        DetailPlan {
            groups: vec![(features::ALL, 0, count)],
            hair_features: features::ALL,
            brow_features: features::ALL,
            ..self
        }
    }
}

/// Groups a detail part's drawn `triangles` by what their corners carry:
/// hair (where `hair` is on), brow, lips (gloss over 0.8, where the lip
/// lines and the lips' highlight begin), with the `base` features (pores,
/// strands) the level draws everywhere. A
/// triangle whose corners all lack a feature computes nothing for it (its
/// masks interpolate to exactly 0), so its pixels come out as with every
/// feature on. The lashes stay one draw and repeat nothing.
pub(super) fn plan_detail(
    part: &crate::face::Part,
    look: &crate::face::Look,
    triangles: &[u32],
    hair: bool,
    base: u8,
) -> DetailPlan {
    if part.name == "Lashes" {
        return DetailPlan {
            indices: triangles.to_vec(),
            groups: vec![(0, 0, triangles.len() as u32)],
            ..Default::default()
        };
    }
    let any = |t: &[u32], f: &dyn Fn([u8; 4]) -> bool| t.iter().any(|&v| f(look.masks[v as usize]));
    let mut by_features: Vec<Vec<u32>> = vec![Vec::new(); features::ALL as usize + 1];
    let mut plan = DetailPlan::default();
    for t in triangles.chunks_exact(3) {
        let has_hair = any(t, &|m| m[0] > 0);
        let has_brow = any(t, &|m| m[1] > 0);
        let mut f = base;
        if has_hair && hair {
            f |= features::HAIR;
        }
        if has_brow {
            f |= features::BROW;
        }
        // 204 / 255 is 0.8, where smoothstep(0.8, 0.95, gloss) starts.
        if any(t, &|m| m[2] > 204) {
            f |= features::LIPS;
        }
        by_features[f as usize].extend_from_slice(t);
        if has_hair {
            plan.hair.extend_from_slice(t);
            plan.hair_features |= base | features::HAIR | if has_brow { features::BROW } else { 0 };
        } else if has_brow {
            plan.brow.extend_from_slice(t);
            plan.brow_features = base | features::BROW;
        }
    }
    for (f, group) in by_features.into_iter().enumerate() {
        if !group.is_empty() {
            plan.groups
                .push((f as u8, plan.indices.len() as u32, group.len() as u32));
            plan.indices.extend(group);
        }
    }
    plan
}

/// A detail part's extra buffers: rest positions, look masks, the draws of
/// its triangles (features, first index, index count), and the triangles
/// its hair and brow shells repeat (with their index counts and features).
pub(super) struct DetailGpu {
    pub rest: wgpu::Buffer,
    pub masks: wgpu::Buffer,
    pub groups: Vec<(u8, u32, u32)>,
    pub hair: Option<(wgpu::Buffer, u32, u8)>,
    pub brow: Option<(wgpu::Buffer, u32, u8)>,
}

/// The render pipelines a rig needs, by key.
pub(super) struct Pipelines {
    pub by_key: Vec<(PipelineKey, wgpu::RenderPipeline)>,
}

impl Pipelines {
    pub fn get(&self, key: PipelineKey) -> &wgpu::RenderPipeline {
        &self
            .by_key
            .iter()
            .find(|(k, _)| *k == key)
            .expect("a pipeline for every part's key is built")
            .1
    }
}

/// The render pipelines for `keys` and their two bind group layouts
/// (globals; a part's transform, material and texture).
pub(super) fn build_pipeline(
    device: &wgpu::Device,
    msaa: u32,
    keys: &[PipelineKey],
    target: ColorTarget,
) -> (Pipelines, wgpu::BindGroupLayout, wgpu::BindGroupLayout) {
    let flag = |on: bool| if on { 1.0 } else { 0.0 };
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("head.wgsl"),
        source: wgpu::ShaderSource::Wgsl(SHADER_SOURCE.into()),
    });
    let buffer_entry = |ty| wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("globals"),
        entries: &[buffer_entry(wgpu::BufferBindingType::Uniform)],
    });
    // Per part: its transform and material, its base-colour texture and
    // sampler. The part's block is a read-only storage buffer, not a
    // uniform one: lavapipe specialises a shader on the uniform values its
    // branches read, and since the block is rewritten every frame (the
    // head's transform) it compiled a new variant of the pipelines every
    // frame, keeping each (1.5 MiB a frame, and most of a frame's time at
    // 512x512); storage buffers are not specialised.
    let model_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("model"),
        entries: &[
            buffer_entry(wgpu::BufferBindingType::Storage { read_only: true }),
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("head"),
        bind_group_layouts: &[Some(&globals_layout), Some(&model_layout)],
        immediate_size: 0,
    });
    let position_normal = wgpu::VertexBufferLayout {
        array_stride: 24,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
    let color = wgpu::VertexBufferLayout {
        array_stride: 4,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![2 => Unorm8x4],
    };
    let uv = wgpu::VertexBufferLayout {
        array_stride: 8,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![3 => Float32x2],
    };
    let rest = wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![4 => Float32x3],
    };
    let masks = wgpu::VertexBufferLayout {
        array_stride: 4,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![5 => Unorm8x4],
    };
    let plain_layouts = [Some(position_normal.clone()), Some(color.clone())];
    let detail_layouts = [
        Some(position_normal.clone()),
        Some(color.clone()),
        Some(rest),
        Some(masks),
    ];
    let textured_layouts = [Some(position_normal), Some(color), Some(uv)];
    let make = |key: PipelineKey| {
        // Plain parts' entry points read none of the detail constants.
        let f = if key.detail || key.shell {
            key.features
        } else {
            features::ALL
        };
        let constants = [
            ("ENCODE_SRGB", flag(target.shader_encodes)),
            ("DETAIL_HAIR", flag(f & features::HAIR != 0)),
            ("DETAIL_BROW", flag(f & features::BROW != 0)),
            ("DETAIL_LIPS", flag(f & features::LIPS != 0)),
            ("DETAIL_PORES", flag(f & features::PORES != 0)),
            ("DETAIL_STRANDS", flag(f & features::STRANDS != 0)),
            ("PART_EYE", flag(key.eye)),
            ("PART_MOUTH", flag(key.mouth)),
        ];
        let vertex_constants = [
            ("PART_EYE", flag(key.eye)),
            ("PART_MOUTH", flag(key.mouth)),
            ("DETAIL_HAIR", flag(f & features::HAIR != 0)),
            ("DETAIL_BROW", flag(f & features::BROW != 0)),
        ];
        let (vs, fs, buffers): (&str, &str, &[Option<wgpu::VertexBufferLayout>]) = if key.textured {
            ("vs_textured", "fs_textured", &textured_layouts)
        } else if key.shell {
            ("vs_shell", "fs_shell", &detail_layouts)
        } else if key.detail && key.lashes {
            ("vs_detail", "fs_lashes", &detail_layouts)
        } else if key.detail {
            ("vs_detail", "fs_detail", &detail_layouts)
        } else {
            ("vs_main", "fs_main", &plain_layouts)
        };
        let blend = key.blend.then_some(wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::SrcAlpha,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
        });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(vs),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some(vs),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &vertex_constants,
                    ..Default::default()
                },
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: (!key.double_sided).then_some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(!key.blend),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: msaa,
                mask: !0,
                alpha_to_coverage_enabled: false,
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some(fs),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                targets: &[Some(wgpu::ColorTargetState {
                    format: target.format,
                    blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let mut by_key: Vec<(PipelineKey, wgpu::RenderPipeline)> = Vec::new();
    for &key in keys {
        if !by_key.iter().any(|(k, _)| *k == key) {
            by_key.push((key, make(key)));
        }
    }
    let pipelines = Pipelines { by_key };
    (pipelines, globals_layout, model_layout)
}

/// A detail part's rest positions, masks, draws and shell triangles.
fn upload_detail(
    device: &wgpu::Device,
    part: &crate::face::Part,
    look: &crate::face::Look,
    plan: &DetailPlan,
) -> DetailGpu {
    let buffer = |label: &str, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    let rest: Vec<[f32; 3]> = part.positions.iter().map(|p| p.to_array()).collect();
    let shells = |label: &str, indices: &[u32], features: u8| {
        (!indices.is_empty()).then(|| {
            (
                buffer(
                    label,
                    bytemuck::cast_slice(indices),
                    wgpu::BufferUsages::INDEX,
                ),
                indices.len() as u32,
                features,
            )
        })
    };
    DetailGpu {
        rest: buffer(
            "rest",
            bytemuck::cast_slice(&rest),
            wgpu::BufferUsages::VERTEX,
        ),
        masks: buffer(
            "masks",
            bytemuck::cast_slice(&look.masks),
            wgpu::BufferUsages::VERTEX,
        ),
        groups: plan.groups.clone(),
        hair: shells("hair shells", &plan.hair, plan.hair_features),
        brow: shells("brow shells", &plan.brow, plan.brow_features),
    }
}

/// The per-frame globals buffer and its bind group.
pub(super) fn create_globals(
    device: &wgpu::Device,
    globals_layout: &wgpu::BindGroupLayout,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let globals = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("globals"),
        size: std::mem::size_of::<Globals>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let globals_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("globals"),
        layout: globals_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: globals.as_entire_binding(),
        }],
    });
    (globals, globals_bind)
}

/// A part's base-colour texture (sRGB, decoded by the sampler) and its
/// sampler; a 1x1 white texture for parts without one, so that the shader
/// multiplies by exactly 1.
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: Option<&crate::face::texture::Texture>,
) -> (wgpu::TextureView, wgpu::Sampler) {
    use crate::face::texture::Wrap;
    let white = [255u8; 4];
    let (w, h, data, wrap, nearest) = match texture {
        Some(t) => (t.width, t.height, t.rgba.as_slice(), t.wrap, t.nearest),
        None => (1, 1, white.as_slice(), [Wrap::Clamp; 2], true),
    };
    let size = wgpu::Extent3d {
        width: w,
        height: h,
        depth_or_array_layers: 1,
    };
    let tex = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("albedo"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        data,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * w),
            rows_per_image: Some(h),
        },
        size,
    );
    let address = |m: Wrap| match m {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::Clamp => wgpu::AddressMode::ClampToEdge,
        Wrap::Mirror => wgpu::AddressMode::MirrorRepeat,
    };
    let filter = if nearest {
        wgpu::FilterMode::Nearest
    } else {
        wgpu::FilterMode::Linear
    };
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("albedo"),
        address_mode_u: address(wrap[0]),
        address_mode_v: address(wrap[1]),
        mag_filter: filter,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    (tex.create_view(&Default::default()), sampler)
}

/// Vertex, colour, texture, index and uniform buffers of every drawable
/// part.
/// `triangles` and `plans` are the drawable parts' (simplified) triangles
/// and, for detail parts, their draws.
pub(super) fn upload_parts(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    rig: &Rig,
    model_layout: &wgpu::BindGroupLayout,
    triangles: &[Vec<u32>],
    plans: &[Option<DetailPlan>],
) -> Vec<GpuPart> {
    rig.parts
        .iter()
        .filter(|p| !p.indices.is_empty())
        .zip(triangles.iter().zip(plans))
        .map(|(p, (triangles, plan))| {
            let mut verts = Vec::new();
            morph_part(p, &[], &mut verts);
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            });
            let key = PipelineKey::of(p);
            // The detail shading paints hair and brows itself: it draws
            // the colours beneath them.
            let look = p.look.as_ref().filter(|_| key.detail);
            // The mouth's colours follow the lips' gap, and their alpha the
            // key's share through the lips: rewritten when the weights or
            // the pose change.
            let narrow = p
                .narrow
                .as_ref()
                .map(|n| MouthGpu::new(rig, p, n, triangles));
            let initial = match &narrow {
                Some(m) => m.lit_colors(None),
                None => look.map_or(&p.colors, |l| &l.base).clone(),
            };
            let colors = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("colors"),
                contents: bytemuck::cast_slice(&initial),
                usage: if narrow.is_some() {
                    wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST
                } else {
                    wgpu::BufferUsages::VERTEX
                },
            });
            let detail = look
                .zip(plan.as_ref())
                .map(|(l, plan)| upload_detail(device, p, l, plan));
            let triangles = plan.as_ref().map_or(triangles, |plan| &plan.indices);
            let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: bytemuck::cast_slice(triangles),
                usage: wgpu::BufferUsages::INDEX,
            });
            let uniform = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("model"),
                size: std::mem::size_of::<ModelUniform>() as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            // Only the textured path reads texture coordinates (zeros for
            // an untextured part whose alpha matters).
            let uvs = key.textured.then(|| {
                let uvs: Vec<[f32; 2]> = if p.uvs.len() == p.positions.len() {
                    p.uvs.clone()
                } else {
                    vec![[0.0; 2]; p.positions.len()]
                };
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("uvs"),
                    contents: bytemuck::cast_slice(&uvs),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            });
            let (view, sampler) = upload_texture(device, queue, p.texture.as_deref());
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("model"),
                layout: model_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                ],
            });
            GpuPart {
                vertices,
                colors,
                uvs,
                key,
                indices,
                index_count: triangles.len() as u32,
                uniform,
                bind_group,
                morphed: !p.targets.is_empty(),
                detail,
                narrow,
            }
        })
        .collect()
}

/// A part whose colours follow the lips' gap (the bundled head's mouth
/// and teeth, [`crate::rig::Narrow`]): the gap's model over the rig's
/// shapes.
pub(super) struct MouthGpu {
    rest: f32,
    /// (rig shape, what it adds to the gap at weight 1), for the shapes
    /// the rig has.
    shapes: Vec<(usize, f32)>,
    gap: crate::rig::LipGap,
    /// The part's vertices under the current weights (rig space) and its
    /// colours at the current gap (alpha 255).
    positions: Vec<Vec3>,
    colors: Vec<[u8; 4]>,
    /// The vertices the drawn triangles use (the level of detail's), the
    /// only ones whose key share is worked out.
    used: Vec<u32>,
}

impl MouthGpu {
    fn new(
        rig: &Rig,
        part: &crate::face::Part,
        narrow: &crate::rig::Narrow,
        triangles: &[u32],
    ) -> MouthGpu {
        let mut used = triangles.to_vec();
        used.sort_unstable();
        used.dedup();
        let mut mouth = MouthGpu {
            rest: narrow.gap.rest,
            shapes: narrow
                .gap
                .shapes
                .iter()
                .filter_map(|(name, d)| Some((rig.shape_named(name)?, *d)))
                .collect(),
            gap: narrow.gap.clone(),
            positions: part.positions.clone(),
            colors: Vec::new(),
            used,
        };
        mouth.set_colors(&part.colors, &narrow.colors, &[]);
        mouth
    }

    /// Takes the part's vertices as morphed (position then normal).
    pub(super) fn set_positions(&mut self, morphed: &[[f32; 6]]) {
        self.positions.clear();
        self.positions
            .extend(morphed.iter().map(|m| Vec3::new(m[0], m[1], m[2])));
    }

    /// Takes the colours at the rig's weights ([`MouthGpu::colors`]).
    pub(super) fn set_colors(&mut self, wide: &[[u8; 4]], narrow: &[[u8; 4]], rig_weights: &[f32]) {
        self.colors = self.colors(wide, narrow, rig_weights);
    }

    /// The colours to draw: the current ones, each with the share of the
    /// key that reaches its vertex through the lips in its alpha (all of
    /// it without a ring).
    pub(super) fn lit_colors(&self, lips: Option<&super::lips::KeyThroughLips>) -> Vec<[u8; 4]> {
        let mut colors = self.colors.clone();
        if let Some(lips) = lips {
            let points: Vec<Vec3> = self
                .used
                .iter()
                .map(|&v| self.positions.get(v as usize).copied().unwrap_or_default())
                .collect();
            for (&v, key) in self.used.iter().zip(lips.keys_at(&points)) {
                if let Some(c) = colors.get_mut(v as usize) {
                    c[3] = (key * 255.0).round() as u8;
                }
            }
        }
        colors
    }

    /// The lips' gap under the rig's weights (metres).
    pub(super) fn gap(&self, rig_weights: &[f32]) -> f32 {
        self.rest
            + self
                .shapes
                .iter()
                .map(|&(i, d)| rig_weights.get(i).copied().unwrap_or(0.0) * d)
                .sum::<f32>()
    }

    /// The colours under the rig's weights: `narrow` toward `wide` as the
    /// lips open (linear light, per channel; each vertex over its own
    /// share of the gaps' range, `narrow`'s alpha).
    pub(super) fn colors(
        &self,
        wide: &[[u8; 4]],
        narrow: &[[u8; 4]],
        rig_weights: &[f32],
    ) -> Vec<[u8; 4]> {
        let gap = self.gap(rig_weights);
        wide.iter()
            .zip(narrow)
            .map(|(w, n)| {
                let t = self.gap.openness(gap, n[3] as f32 / 255.0);
                let mut c: [u8; 4] = std::array::from_fn(|k| {
                    (n[k] as f32 + (w[k] as f32 - n[k] as f32) * t).round() as u8
                });
                // Full key; `lit_colors` sets its share.
                c[3] = 255;
                c
            })
            .collect()
    }
}

/// The colour target's format, and who encodes sRGB.
#[derive(Clone, Copy, Debug)]
pub(super) struct ColorTarget {
    pub format: wgpu::TextureFormat,
    /// The fragment shader writes sRGB-encoded values into a plain target.
    pub shader_encodes: bool,
}

impl ColorTarget {
    /// lavapipe's encoding on write to an sRGB target took a tenth of a
    /// 1080p frame, so the shader encodes where it can: where no part is
    /// blended and nothing is multisampled (blending and the MSAA resolve
    /// must average linear values, which only an sRGB target does).
    pub fn choose(config: &RenderConfig, keys: &[PipelineKey]) -> ColorTarget {
        let shader_encodes = config.msaa == 1 && !keys.iter().any(|k| k.blend);
        ColorTarget {
            format: if shader_encodes {
                wgpu::TextureFormat::Rgba8Unorm
            } else {
                wgpu::TextureFormat::Rgba8UnormSrgb
            },
            shader_encodes,
        }
    }
}

/// Colour (and multisampled colour) and depth targets.
pub(super) fn create_targets(
    device: &wgpu::Device,
    config: &RenderConfig,
    color: ColorTarget,
) -> (wgpu::Texture, Option<wgpu::Texture>, wgpu::Texture) {
    let size = wgpu::Extent3d {
        width: config.width,
        height: config.height,
        depth_or_array_layers: 1,
    };
    let texture = |label, samples, format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size,
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    let color_target = texture(
        "color",
        1,
        color.format,
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
    );
    let msaa_target = (config.msaa > 1).then(|| {
        texture(
            "color-msaa",
            config.msaa,
            color.format,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
    });
    let depth_target = texture(
        "depth",
        config.msaa,
        DEPTH_FORMAT,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
    );
    (color_target, msaa_target, depth_target)
}

/// The readback ring (rows padded to 256 bytes) and the padded row size.
pub(super) fn create_readback_slots(
    device: &wgpu::Device,
    config: &RenderConfig,
) -> (Vec<Slot>, u32) {
    let padded_row = (config.width * 4).div_ceil(ROW_ALIGN) * ROW_ALIGN;
    let slots = (0..RING)
        .map(|_| Slot {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: padded_row as u64 * config.height as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            submission: None,
            frame: 0,
        })
        .collect();
    (slots, padded_row)
}
