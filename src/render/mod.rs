//! The renderer: draws a posed, morphed rig headless with wgpu (Vulkan;
//! on machines without a GPU, Mesa's lavapipe) and reads the frames back.
//!
//! This is the only module that touches the GPU. Morphing happens on the
//! CPU (see [`crate::face`]); the GPU gets the deformed vertices each frame,
//! one uniform block per part (head pose about the neck pivot, gaze about
//! each eye), draws into an sRGB target (optionally 4× MSAA, resolved), and
//! copies it into one of a ring of readback buffers. While frame n is read
//! back, frame n+1 is already being drawn, and PNG encoding runs on other
//! threads (see [`crate::sink`]).
//!
//! Output is a pure function of (rig, configuration, frame input): each
//! frame is drawn from scratch, so frames come out the same whatever else
//! was rendered, and lavapipe's rasteriser is deterministic across thread
//! counts.

use crate::face::{morph_part, srgb_to_linear, Attach, Rig, ShapeMap, SHAPE_COUNT};
use crate::motion::{gaze_quat, Pose};
pub use crate::track::FrameInput;
use glam::{Mat4, Vec3};
use std::time::{Duration, Instant};

mod background;
pub mod bench;
pub mod light;
pub mod lips;
pub mod lod;
mod setup;

pub use background::{BackgroundError, BackgroundImage};
pub use light::LightPreset;

/// Row pitch of texture-to-buffer copies must be a multiple of this.
const ROW_ALIGN: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
/// The level of detail's default error bound, in output pixels.
pub const DEFAULT_LOD_PIXELS: f32 = 0.5;
/// Shell layers over the bundled head's hair and brows (each a pass over
/// their triangles; more read as denser hair and cost fill).
const SHELL_LAYERS: u32 = 4;
/// The pores and lip lines are drawn where a pixel at the rig's nearest
/// vertex is under 0.2 mm (less than half a 0.45 mm pore cell); the shader
/// also fades them out as a pixel's footprint grows toward 0.9 mm.
const PORE_PIXEL: f32 = 0.0002;
/// The hair's and brows' single strands (and their shells) are drawn where
/// a pixel at the rig's nearest vertex is under 0.2 mm: the hair's strands
/// (1,400 round the whorl, 0.45 mm apart at the sides of the head, closer
/// toward it) then span two pixels or more, the brows' hairs (0.34 mm)
/// about two. The shader fades them to their mean as a pixel's footprint
/// nears a strand.
const STRAND_PIXEL: f32 = 0.0002;
/// Where a pixel is wider than this (metres) the strands are gathered into
/// clumps as many times wider: a clump of the hair's (0.43 mm apart at the
/// sides of the head) then spans 2.7 pixels, one of the brows' (0.34 mm,
/// half as many again to a clump in the shader) 3.2.
const CLUMP_PIXEL: f32 = 0.00016;

/// How much of the bundled head's detail shading a renderer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Detail {
    /// By the size of a pixel on the head ([`DetailLevel::for_pixel`]).
    #[default]
    Auto,
    /// Everything, in one draw per part, with every shell layer: the
    /// reference the automatic level is checked against.
    Full,
}

/// What a renderer draws of the detail shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetailLevel {
    /// Pores and lip lines as a bump.
    pub pores: bool,
    /// The hair's and brows' single strands; without them, clumps of
    /// strands (smooth bands over the strands' mean coverage) that hold
    /// still where a pixel is too wide for single ones.
    pub strands: bool,
    /// Strands to a clump: 1 where they are drawn one by one, more where a
    /// pixel is wider (each clump then spans over two pixels).
    pub clump: f32,
    /// Shell layers over the hair and over the brows (0: none).
    pub shell_layers: u32,
    /// The skin's triangles drawn in groups by what their corners carry
    /// (hair, brow, lips), each group's pipeline computing only that: the
    /// same pixels as one draw computing everything, for less work.
    pub grouped: bool,
}

impl DetailLevel {
    /// Everything, in one draw per part.
    pub const FULL: DetailLevel = DetailLevel {
        pores: true,
        strands: true,
        clump: 1.0,
        shell_layers: SHELL_LAYERS,
        grouped: false,
    };

    /// The level for a pixel `pixel` metres wide at the rig's nearest
    /// vertex: pores and lip lines where a pixel is under 0.2 mm, less than
    /// half a pore cell (the 1024² face framing, 0.157 mm; at 1080p, 0.268
    /// mm, they would be faint and shimmer, and cost most of the frame);
    /// the hair's and brows' single strands and their four shells where a
    /// pixel is under 0.2 mm too (the face framing); at 512² and 1080p
    /// they would fall between pixels and boil from frame to frame, so
    /// there the hair and brows are drawn as clumps, without shells.
    pub fn for_pixel(pixel: f32) -> DetailLevel {
        let strands = pixel < STRAND_PIXEL;
        DetailLevel {
            pores: pixel < PORE_PIXEL,
            strands,
            clump: (pixel / CLUMP_PIXEL).max(1.0),
            shell_layers: if strands { SHELL_LAYERS } else { 0 },
            grouped: true,
        }
    }

    /// The features every detail draw of this level computes.
    fn base_features(&self) -> u8 {
        let f = |on: bool, feature: u8| if on { feature } else { 0 };
        f(self.pores, setup::features::PORES) | f(self.strands, setup::features::STRANDS)
    }
}
/// Frames in flight between drawing and readback.
const RING: usize = 3;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no Vulkan adapter found: install Mesa's software Vulkan driver (apt-get install mesa-vulkan-drivers) or a GPU driver"
    )]
    NoAdapter,
    #[error("could not open the Vulkan device: {0}")]
    Device(String),
    #[error(
        "size {width}x{height} is outside what the device supports (1 to {max} pixels per side)"
    )]
    Size { width: u32, height: u32, max: u32 },
    #[error("GPU error: {0}")]
    Gpu(String),
}

/// Background of the rendered frames.
#[derive(Clone, Debug, PartialEq)]
pub enum Background {
    /// Alpha is coverage: 0 outside the head, 255 on it.
    Transparent,
    /// An sRGB colour.
    Solid([u8; 3]),
    /// A vertical gradient between two sRGB colours, top to bottom
    /// (blended in linear light; drawn behind the head after readback).
    Gradient { top: [u8; 3], bottom: [u8; 3] },
    /// An image file scaled to cover the frame (cropped about its centre;
    /// drawn behind the head after readback).
    Image(BackgroundImage),
}

/// How frames are drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderConfig {
    pub width: u32,
    pub height: u32,
    /// 1 (off) or 4.
    pub msaa: u32,
    pub background: Background,
    /// Level of detail: how far, in output pixels, the simplified mesh may
    /// stray from the full one (0: every triangle; see [`lod`]).
    pub lod_pixels: f32,
    /// The lighting set-up.
    pub light: LightPreset,
    /// The bundled head's hair: strands and shells (true), or a bald scalp
    /// (`--hair none`). Other rigs have none to draw.
    pub hair: bool,
    /// How much of the bundled head's detail shading is drawn.
    pub detail: Detail,
}

impl Default for RenderConfig {
    fn default() -> Self {
        RenderConfig {
            width: 512,
            height: 512,
            msaa: 1,
            background: Background::Solid([40, 44, 52]),
            lod_pixels: DEFAULT_LOD_PIXELS,
            light: LightPreset::Portrait,
            hair: true,
            detail: Detail::Auto,
        }
    }
}

/// A rendered frame: tightly packed RGBA8, sRGB, straight alpha.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Time spent in each stage on the rendering thread.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimes {
    /// Blendshape deformation on the CPU.
    pub morph: Duration,
    /// Uploads, command encoding and submission.
    pub submit: Duration,
    /// Waiting for the device to finish drawing and copying.
    pub gpu_wait: Duration,
    /// Copying the mapped readback rows out.
    pub readback: Duration,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    key_dir: [f32; 4],
    key_color: [f32; 4],
    fill_dir: [f32; 4],
    fill_color: [f32; 4],
    rim_dir: [f32; 4],
    rim_color: [f32; 4],
    sky: [f32; 4],
    ground: [f32; 4],
    catch_dir: [f32; 4],
    head_rot: [[f32; 4]; 4],
    look: [f32; 4],
}

impl Globals {
    /// The globals for a camera, its lights (the preset turned with it,
    /// `l`) and a head pose (`head` turns what is fixed in the head).
    fn new(
        view_proj: Mat4,
        camera: &crate::face::Camera,
        l: &light::Lights,
        config: &RenderConfig,
        head: Mat4,
        shell_layers: u32,
        clump: f32,
    ) -> Globals {
        let mut head_rot = head;
        head_rot.w_axis = glam::Vec4::W;
        let v = |d: Vec3, w: f32| d.extend(w).to_array();
        Globals {
            view_proj: view_proj.to_cols_array_2d(),
            camera_pos: v(camera.position, 1.0),
            key_dir: v(l.key_dir, 0.0),
            key_color: v(l.key_color, l.specular),
            fill_dir: v(l.fill_dir, 0.0),
            fill_color: v(l.fill_color, 0.0),
            rim_dir: v(l.rim_dir, 0.0),
            rim_color: v(l.rim_color, 0.0),
            sky: v(l.sky, 0.0),
            ground: v(l.ground, 0.0),
            catch_dir: v((camera.rotation * light::CATCH_DIR).normalize(), 0.0),
            head_rot: head_rot.to_cols_array_2d(),
            look: [
                if config.hair { 1.0 } else { 0.0 },
                shell_layers as f32,
                0.0,
                clump,
            ],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ModelUniform {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 4],
    /// Alpha mode (0 opaque, 1 mask, 2 blend), mask cutoff, 1 for eyes,
    /// 1 for the mouth and teeth (a highlight that dims in their shade).
    material: [f32; 4],
    /// Eyes: the ball's centre in the world.
    centre: [f32; 4],
}

struct GpuPart {
    vertices: wgpu::Buffer,
    colors: wgpu::Buffer,
    /// Texture coordinates, for parts with a texture (drawn by the
    /// textured pipeline).
    uvs: Option<wgpu::Buffer>,
    key: setup::PipelineKey,
    indices: wgpu::Buffer,
    index_count: u32,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    morphed: bool,
    /// The bundled head's detail buffers.
    detail: Option<setup::DetailGpu>,
    /// The mouth's and teeth's colours follow the lips' gap.
    narrow: Option<setup::MouthGpu>,
}

struct Slot {
    buffer: wgpu::Buffer,
    submission: Option<wgpu::SubmissionIndex>,
    frame: u64,
}

/// A headless renderer for one rig at one configuration.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipelines: setup::Pipelines,
    globals: wgpu::Buffer,
    globals_bind: wgpu::BindGroup,
    parts: Vec<GpuPart>,
    color_target: wgpu::Texture,
    msaa_target: Option<wgpu::Texture>,
    depth_target: wgpu::Texture,
    slots: Vec<Slot>,
    padded_row: u32,
    rig: Rig,
    shape_map: ShapeMap,
    config: RenderConfig,
    scratch: Vec<[f32; 6]>,
    rig_weights: Vec<f32>,
    last_weights: Option<[f32; SHAPE_COUNT]>,
    last_gaze: Option<(f32, f32)>,
    last_pose: Option<Pose>,
    /// The rig shape each of a track's extra weights sets
    /// ([`FrameInput::extra`]), where the rig has one of that name.
    extra_slots: Vec<Option<usize>>,
    last_extra: Option<Vec<f32>>,
    /// The rig has no eye parts but eye-direction shapes.
    gaze_by_shapes: bool,
    /// The colour target's format, and whether the shader encodes sRGB.
    color: setup::ColorTarget,
    /// What a gradient or image background lays under each frame.
    backdrop: Option<background::Backdrop>,
    /// What is drawn of the bundled head's detail shading.
    level: DetailLevel,
    /// The part whose inner lip contour shades the key inside the mouth
    /// ([`lips`]), that ring's vertices, and their positions under the
    /// current weights (rig space).
    lips_part: Option<usize>,
    lips_vertices: Vec<u32>,
    lips_ring: Vec<Vec3>,
    pub times: StageTimes,
    adapter_name: String,
}

/// The WGSL source of the head shader.
pub const SHADER_SOURCE: &str = include_str!("../../shaders/head.wgsl");

impl Renderer {
    /// Opens the Vulkan device and uploads the rig, in named steps.
    pub fn new(rig: Rig, config: RenderConfig) -> Result<Self, RenderError> {
        let (device, queue, adapter_name) = setup::open_device(&config)?;
        // With 4× MSAA edges are resolved to half a pixel: half the error.
        let lod_pixels = config.lod_pixels / if config.msaa > 1 { 2.0 } else { 1.0 };
        let lod_error = lod::error_bound(&rig.parts, &rig.camera, config.height, lod_pixels);
        let drawable: Vec<&crate::face::Part> =
            rig.parts.iter().filter(|p| !p.indices.is_empty()).collect();
        let triangles: Vec<Vec<u32>> = drawable
            .iter()
            .map(|p| lod::simplified_indices(p, lod_error))
            .collect();
        // The detail by the size of a pixel on the head.
        let pixel = lod::nearest_pixel(&rig.parts, &rig.camera, config.height);
        let level = match config.detail {
            Detail::Auto => DetailLevel::for_pixel(pixel),
            Detail::Full => DetailLevel::FULL,
        };
        let plans: Vec<Option<setup::DetailPlan>> = drawable
            .iter()
            .zip(&triangles)
            .map(|(p, t)| {
                let key = setup::PipelineKey::of(p);
                let look = p.look.as_ref().filter(|_| key.detail)?;
                let plan = setup::plan_detail(p, look, t, config.hair, level.base_features());
                Some(if level.grouped {
                    plan
                } else {
                    plan.ungrouped()
                })
            })
            .collect();
        // Detail parts (the bundled head's) draw through a pipeline per
        // group of their triangles and one per shell.
        let mut keys = Vec::new();
        for (p, plan) in drawable.iter().zip(&plans) {
            let key = setup::PipelineKey::of(p);
            match plan {
                None => keys.push(key),
                Some(plan) => {
                    keys.extend(plan.groups.iter().map(|g| key.with(g.0)));
                    if level.shell_layers > 0 && !plan.hair.is_empty() && config.hair {
                        keys.push(key.shell(plan.hair_features));
                    }
                    if level.shell_layers > 0 && !plan.brow.is_empty() {
                        keys.push(key.shell(plan.brow_features));
                    }
                }
            }
        }
        let backdrop = match &config.background {
            Background::Gradient { top, bottom } => {
                Some(background::Backdrop::gradient(*top, *bottom, config.height))
            }
            Background::Image(image) => Some(background::Backdrop::image(
                image,
                config.width,
                config.height,
            )),
            Background::Transparent | Background::Solid(_) => None,
        };
        let color = setup::ColorTarget::choose(&config, &keys);
        let (pipelines, globals_layout, model_layout) =
            setup::build_pipeline(&device, config.msaa, &keys, color);
        let (globals, globals_bind) = setup::create_globals(&device, &globals_layout);
        let parts = setup::upload_parts(&device, &queue, &rig, &model_layout, &triangles, &plans);
        // Keep only drawable parts on the CPU side too, in the same order.
        let mut rig = rig;
        rig.parts.retain(|p| !p.indices.is_empty());
        let (color_target, msaa_target, depth_target) =
            setup::create_targets(&device, &config, color);
        let (slots, padded_row) = setup::create_readback_slots(&device, &config);
        let shape_map = ShapeMap::new(&rig.shape_names);
        let rig_weights = vec![0.0; rig.shape_names.len()];
        // The ring only shades parts whose key it dims (the mouth's).
        let lips_part = rig
            .parts
            .iter()
            .position(|p| p.opening.len() >= 3)
            .filter(|_| rig.parts.iter().any(|p| p.narrow.is_some()));
        let lips_vertices = lips_part
            .map(|i| lips::ring_vertices(&rig.parts[i].opening, &rig.parts[i].positions))
            .unwrap_or_default();
        let lips_ring = lips_part
            .map(|i| {
                let positions = &rig.parts[i].positions;
                lips_vertices
                    .iter()
                    .filter_map(|&v| positions.get(v as usize).copied())
                    .collect()
            })
            .unwrap_or_default();
        let gaze_by_shapes = !shape_map.gaze.is_empty()
            && !rig
                .parts
                .iter()
                .any(|p| matches!(p.attach, Attach::Eye { .. }));
        Ok(Renderer {
            device,
            queue,
            pipelines,
            globals,
            globals_bind,
            parts,
            color_target,
            msaa_target,
            depth_target,
            slots,
            padded_row,
            rig,
            shape_map,
            config,
            scratch: Vec::new(),
            rig_weights,
            last_weights: None,
            last_gaze: None,
            last_pose: None,
            extra_slots: Vec::new(),
            last_extra: None,
            gaze_by_shapes,
            color,
            backdrop,
            level,
            lips_part,
            lips_vertices,
            lips_ring,
            times: StageTimes::default(),
            adapter_name,
        })
    }

    /// Names the extra weights of the frames to come (a track's columns
    /// that name no canonical shape, [`crate::track::Track::extra`], or
    /// `still --weights` of the rig's own shapes): each sets, over what the
    /// canonical weights give it, the rig's shape of that name (folded as in
    /// [`crate::face::names::same_name`]). Returns the names the rig lacks.
    pub fn set_extra_names(&mut self, names: &[String]) -> Vec<String> {
        self.extra_slots = names.iter().map(|n| self.rig.shape_named(n)).collect();
        self.last_weights = None;
        names
            .iter()
            .zip(&self.extra_slots)
            .filter(|(_, s)| s.is_none())
            .map(|(n, _)| n.clone())
            .collect()
    }

    /// Triangles drawn per frame, after the level of detail.
    pub fn drawn_triangles(&self) -> usize {
        self.parts.iter().map(|g| g.index_count as usize / 3).sum()
    }

    /// What this renderer draws of the bundled head's detail shading
    /// (chosen once, from the configuration and the camera).
    pub fn detail_level(&self) -> DetailLevel {
        self.level
    }

    pub fn adapter_name(&self) -> &str {
        &self.adapter_name
    }

    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// Canonical shapes this rig cannot show.
    pub fn missing_shapes(&self) -> &[crate::shapes::Shape] {
        &self.shape_map.missing
    }

    pub fn config(&self) -> &RenderConfig {
        &self.config
    }

    /// Transform of the head for a pose: about the pivot.
    pub fn head_transform(&self, pose: Pose) -> Mat4 {
        let pivot = self.rig.pivot;
        Mat4::from_translation(pivot)
            * Mat4::from_quat(pose.to_quat())
            * Mat4::from_translation(-pivot)
    }

    /// Projects a rig-space point at a pose to pixel coordinates (x right,
    /// y down), for tests and tools.
    pub fn project(&self, point: Vec3, pose: Pose) -> (f32, f32) {
        let world = self.head_transform(pose).transform_point3(point);
        let clip = self.view_proj() * world.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        (
            (ndc.x * 0.5 + 0.5) * self.config.width as f32,
            (0.5 - ndc.y * 0.5) * self.config.height as f32,
        )
    }

    fn view_proj(&self) -> Mat4 {
        let aspect = self.config.width as f32 / self.config.height as f32;
        self.rig.camera.projection(aspect) * self.rig.camera.view()
    }

    /// Uploads vertices and uniforms for a frame and submits its drawing
    /// and its copy into `slot`.
    fn submit(&mut self, input: &FrameInput, slot: usize) -> wgpu::SubmissionIndex {
        let t0 = Instant::now();
        let weights_changed = self.update_rig_weights(input);
        let pose_changed = self.last_pose != Some(input.pose);
        self.last_pose = Some(input.pose);
        let head = self.head_transform(input.pose);
        // The preset's lights turned with the camera, into the world.
        let lights = self.config.light.lights().turned(self.rig.camera.rotation);
        let morph_time = self.upload_parts(input, head, &lights, weights_changed, pose_changed);
        self.last_weights = Some(input.weights);
        self.last_extra = Some(input.extra.clone());
        let g = Globals::new(
            self.view_proj(),
            &self.rig.camera,
            &lights,
            &self.config,
            head,
            self.level.shell_layers,
            self.level.clump,
        );
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.draw(&mut encoder);
        self.copy_to_slot(&mut encoder, slot);
        let index = self.queue.submit([encoder.finish()]);
        self.slots[slot]
            .buffer
            .map_async(wgpu::MapMode::Read, .., |_| {});
        let elapsed = t0.elapsed();
        self.times.morph += morph_time;
        self.times.submit += elapsed.saturating_sub(morph_time);
        index
    }

    /// Sets the rig's own weights from the frame's canonical weights, extra
    /// weights and (for rigs that look through shapes) gaze, when any of
    /// them changed since the last frame; says whether they did.
    fn update_rig_weights(&mut self, input: &FrameInput) -> bool {
        // Rigs without eyes of their own look through their eye-direction
        // shapes, so the gaze is part of what the shapes depend on.
        let gaze_changed = self.gaze_by_shapes && self.last_gaze != Some(input.gaze);
        let weights_changed = self.last_weights.as_ref() != Some(&input.weights)
            || self.last_extra.as_ref() != Some(&input.extra)
            || gaze_changed;
        if weights_changed {
            self.shape_map.apply(&input.weights, &mut self.rig_weights);
            if self.gaze_by_shapes {
                self.shape_map.apply_gaze(input.gaze, &mut self.rig_weights);
            }
            for (slot, &w) in self.extra_slots.iter().zip(&input.extra) {
                if let Some(weight) = slot.and_then(|i| self.rig_weights.get_mut(i)) {
                    *weight = w;
                }
            }
        }
        self.last_gaze = Some(input.gaze);
        weights_changed
    }

    /// Writes each part's vertices (morphed and neck-blended again where the
    /// weights or, for blended parts, the pose changed) and its transform
    /// (`head`, the frame's head transform) and material, and the mouth's
    /// and teeth's colours with the share of the key (`lights.key_dir`)
    /// through the lips; returns the time spent morphing.
    fn upload_parts(
        &mut self,
        input: &FrameInput,
        head: Mat4,
        lights: &light::Lights,
        weights_changed: bool,
        pose_changed: bool,
    ) -> Duration {
        let mut morph_time = Duration::ZERO;
        for (i, (gpu, part)) in self.parts.iter_mut().zip(&self.rig.parts).enumerate() {
            let blended = !part.head_weights.is_empty();
            if (gpu.morphed && weights_changed) || (blended && (weights_changed || pose_changed)) {
                let tm = Instant::now();
                morph_part(part, &self.rig_weights, &mut self.scratch);
                if self.lips_part == Some(i) {
                    // Before the neck's blend: the lips turn with the head.
                    self.lips_ring.clear();
                    self.lips_ring
                        .extend(self.lips_vertices.iter().filter_map(|&v| {
                            let m = self.scratch.get(v as usize)?;
                            Some(Vec3::new(m[0], m[1], m[2]))
                        }));
                }
                if blended {
                    blend_head(&mut self.scratch, &part.head_weights, head);
                }
                morph_time += tm.elapsed();
                self.queue
                    .write_buffer(&gpu.vertices, 0, bytemuck::cast_slice(&self.scratch));
                if let Some(mouth) = &mut gpu.narrow {
                    mouth.set_positions(&self.scratch);
                }
            }
            if let (Some(mouth), Some(narrow), true) =
                (&mut gpu.narrow, &part.narrow, weights_changed)
            {
                mouth.set_colors(&part.colors, &narrow.colors, &self.rig_weights);
            }
            let u = part_uniform(part, head, input.gaze);
            self.queue
                .write_buffer(&gpu.uniform, 0, bytemuck::bytes_of(&u));
        }
        // The mouth's and teeth's colours, with the key's share through the
        // lips (which moves with the weights and the head's turn).
        if weights_changed || pose_changed {
            let lips = lips::KeyThroughLips::new(&self.lips_ring, head, lights.key_dir);
            for gpu in &self.parts {
                if let Some(mouth) = &gpu.narrow {
                    let colors = mouth.lit_colors(lips.as_ref());
                    self.queue
                        .write_buffer(&gpu.colors, 0, bytemuck::cast_slice(&colors));
                }
            }
        }
        morph_time
    }

    /// The colour the target is cleared to: transparent under a gradient
    /// or an image (laid behind the head after readback) or a transparent
    /// background; a solid colour as the target stores it (sRGB codes on a
    /// plain target, linear on an sRGB one).
    fn clear_colour(&self) -> wgpu::Color {
        match &self.config.background {
            Background::Transparent | Background::Gradient { .. } | Background::Image(_) => {
                wgpu::Color::TRANSPARENT
            }
            Background::Solid(c) if self.color.shader_encodes => wgpu::Color {
                r: c[0] as f64 / 255.0,
                g: c[1] as f64 / 255.0,
                b: c[2] as f64 / 255.0,
                a: 1.0,
            },
            Background::Solid(c) => wgpu::Color {
                r: srgb_to_linear(c[0]),
                g: srgb_to_linear(c[1]),
                b: srgb_to_linear(c[2]),
                a: 1.0,
            },
        }
    }

    /// The render pass: clears the targets and draws the parts, opaque and
    /// masked ones first, blended ones over them.
    fn draw(&self, encoder: &mut wgpu::CommandEncoder) {
        let resolve_view = self.color_target.create_view(&Default::default());
        let msaa_view = self
            .msaa_target
            .as_ref()
            .map(|t| t.create_view(&Default::default()));
        let depth_view = self.depth_target.create_view(&Default::default());
        let (view, resolve_target) = match &msaa_view {
            Some(m) => (m, Some(&resolve_view)),
            None => (&resolve_view, None),
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("head"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.clear_colour()),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.globals_bind, &[]);
        let mut current = None;
        // Opaque and masked parts first, then the hair and brow shells
        // over them, blended parts last: (pipeline, part, triangles,
        // index count, instances).
        let hair = self.config.hair;
        let layers = self.level.shell_layers;
        // (pipeline, part, triangles, first index, index count, instances).
        type Draw<'a> = (
            setup::PipelineKey,
            &'a GpuPart,
            &'a wgpu::Buffer,
            u32,
            u32,
            u32,
        );
        // A part in one draw, or a detail part in a draw per group.
        fn whole(g: &GpuPart) -> Vec<Draw<'_>> {
            match &g.detail {
                Some(d) => d
                    .groups
                    .iter()
                    .map(|&(f, first, count)| (g.key.with(f), g, &g.indices, first, count, 1))
                    .collect(),
                None => vec![(g.key, g, &g.indices, 0, g.index_count, 1)],
            }
        }
        let shells = self.parts.iter().flat_map(|g| {
            let d = g.detail.as_ref();
            [
                d.and_then(|d| d.hair.as_ref()).filter(|_| hair),
                d.and_then(|d| d.brow.as_ref()),
            ]
            .into_iter()
            .flatten()
            .filter(move |_| layers > 0)
            .map(move |(indices, count, f)| (g.key.shell(*f), g, indices, 0, *count, layers))
        });
        let draws = self
            .parts
            .iter()
            .filter(|g| !g.key.blend)
            .flat_map(whole)
            .chain(shells)
            .chain(self.parts.iter().filter(|g| g.key.blend).flat_map(whole));
        for (key, gpu, indices, first, count, instances) in draws {
            if current != Some(key) {
                current = Some(key);
                pass.set_pipeline(self.pipelines.get(key));
            }
            pass.set_bind_group(1, &gpu.bind_group, &[]);
            pass.set_vertex_buffer(0, gpu.vertices.slice(..));
            pass.set_vertex_buffer(1, gpu.colors.slice(..));
            if let Some(uvs) = &gpu.uvs {
                pass.set_vertex_buffer(2, uvs.slice(..));
            }
            if let Some(d) = &gpu.detail {
                pass.set_vertex_buffer(2, d.rest.slice(..));
                pass.set_vertex_buffer(3, d.masks.slice(..));
            }
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(first..first + count, 0, 0..instances);
        }
    }

    /// The copy of the finished colour target into `slot`'s buffer.
    fn copy_to_slot(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color_target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.slots[slot].buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.config.height),
                },
            },
            wgpu::Extent3d {
                width: self.config.width,
                height: self.config.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the frame in `slot` and copies it out.
    fn collect(&mut self, slot: usize) -> Result<Frame, RenderError> {
        let t0 = Instant::now();
        let index = self.slots[slot].submission.take();
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: index,
                timeout: None,
            })
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        let t1 = Instant::now();
        self.times.gpu_wait += t1 - t0;
        let (w, h) = (self.config.width as usize, self.config.height as usize);
        // Rows copied straight into uninitialised capacity (zeroing 8 MB
        // first cost a tenth of the readback at 1080p).
        let mut rgba = Vec::with_capacity(w * h * 4);
        {
            let buffer = &self.slots[slot].buffer;
            let mapped = buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Gpu(format!("readback: {e:?}")))?;
            let row = self.padded_row as usize;
            // One copy when rows are unpadded (1080p: 1.14 against 1.31–1.37
            // ms a frame for the copy row by row).
            if row == w * 4 {
                rgba.extend_from_slice(&mapped[..w * h * 4]);
            } else {
                for y in 0..h {
                    rgba.extend_from_slice(&mapped[y * row..y * row + w * 4]);
                }
            }
        }
        self.slots[slot].buffer.unmap();
        let covered = !matches!(self.config.background, Background::Solid(_));
        if covered && self.config.msaa > 1 {
            unpremultiply(&mut rgba);
        }
        if let Some(backdrop) = &self.backdrop {
            backdrop.composite(&mut rgba, w);
        }
        self.times.readback += t1.elapsed();
        Ok(Frame {
            width: self.config.width,
            height: self.config.height,
            rgba,
        })
    }

    /// Renders one frame and waits for it.
    pub fn render_frame(&mut self, input: &FrameInput) -> Result<Frame, RenderError> {
        let index = self.submit(input, 0);
        self.slots[0].submission = Some(index);
        self.collect(0)
    }

    /// Renders a sequence of frames, overlapping drawing with readback:
    /// `sink` gets each frame (with its number) in order.
    pub fn render_sequence<I, E>(
        &mut self,
        frames: I,
        mut sink: impl FnMut(u64, Frame) -> Result<(), E>,
    ) -> Result<(), E>
    where
        I: IntoIterator<Item = (u64, FrameInput)>,
        E: From<RenderError>,
    {
        let mut in_flight = std::collections::VecDeque::new();
        for (k, (number, input)) in frames.into_iter().enumerate() {
            let slot = k % RING;
            if in_flight.len() == RING {
                let done: usize = in_flight.pop_front().expect("ring is full");
                let frame = self.collect(done)?;
                sink(self.slots[done].frame, frame)?;
            }
            let index = self.submit(&input, slot);
            self.slots[slot].submission = Some(index);
            self.slots[slot].frame = number;
            in_flight.push_back(slot);
        }
        while let Some(done) = in_flight.pop_front() {
            let frame = self.collect(done)?;
            sink(self.slots[done].frame, frame)?;
        }
        Ok(())
    }
}

/// A part's uniform for a frame: its transform (static, with the head, or
/// with the head and then the gaze about the eye's centre), the normals'
/// transform, and its material (alpha mode and cutoff; the catch light on
/// eyes).
fn part_uniform(part: &crate::face::Part, head: Mat4, gaze: (f32, f32)) -> ModelUniform {
    let mut centre = [0.0; 4];
    let model = match part.attach {
        Attach::Static => Mat4::IDENTITY,
        Attach::Head => head,
        Attach::Eye { centre: c } => {
            centre = head.transform_point3(c).extend(1.0).to_array();
            head * Mat4::from_translation(c)
                * Mat4::from_quat(gaze_quat(gaze.0, gaze.1))
                * Mat4::from_translation(-c)
        }
    };
    // Rigid transforms: the rotation part is its own inverse transpose.
    let mut normal = model;
    normal.w_axis = glam::Vec4::W;
    let mut material = match part.alpha {
        crate::face::AlphaMode::Opaque => [0.0, 0.0, 0.0, 0.0],
        crate::face::AlphaMode::Mask(cutoff) => [1.0, cutoff, 0.0, 0.0],
        crate::face::AlphaMode::Blend => [2.0, 0.0, 0.0, 0.0],
    };
    // Eyes are wet: a small, bright highlight of the key light (the
    // catch light).
    if matches!(part.attach, Attach::Eye { .. }) {
        material[2] = 1.0;
    }
    // The mouth and teeth, whose light follows the lips' gap: their
    // highlight dims with it.
    if part.narrow.is_some() {
        material[3] = 1.0;
    }
    ModelUniform {
        model: model.to_cols_array_2d(),
        normal: normal.to_cols_array_2d(),
        material,
        centre,
    }
}

/// Linear-blend skinning of a part bound partly to the head: each vertex
/// (interleaved position and normal, in place) moves `weights[i]` of the
/// way to where the head transform `head` takes it.
fn blend_head(vertices: &mut [[f32; 6]], weights: &[f32], head: Mat4) {
    let rotation = glam::Mat3::from_mat4(head);
    for (v, &w) in vertices.iter_mut().zip(weights) {
        if w == 0.0 {
            continue;
        }
        let p = glam::Vec3::new(v[0], v[1], v[2]);
        let n = glam::Vec3::new(v[3], v[4], v[5]);
        let p = p + (head.transform_point3(p) - p) * w;
        let n = (n + (rotation * n - n) * w).normalize_or(n);
        *v = [p.x, p.y, p.z, n.x, n.y, n.z];
    }
}

/// The resolved MSAA edge pixels hold colour × coverage; PNG wants straight
/// alpha. Colour is sRGB-encoded, so undo the encoding to divide.
fn unpremultiply(rgba: &mut [u8]) {
    for px in rgba.chunks_exact_mut(4) {
        let a = px[3];
        if a == 0 || a == 255 {
            continue;
        }
        let alpha = a as f64 / 255.0;
        for c in &mut px[..3] {
            let lin = srgb_to_linear(*c) / alpha;
            *c = (background::srgb_encode(lin) * 255.0).round() as u8;
        }
    }
}
