//! The wgpu renderer: draws the core's plain-data [`Scene`] into any texture view — the window's
//! surface or an off-screen texture read back to a PNG — with our WGSL pipelines in `shaders/`.
//!
//! A long-lived [`Renderer`] holds the pipelines and unit meshes; each frame turns the scene into
//! per-instance data (model and normal matrices, colour) and draws the floor, then the bodies.

pub mod mesh;
pub mod pick;

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Quat, Vec3};
use thiserror::Error;
use wgpu::util::DeviceExt;

use crate::sim::scene::{LoadKind, Part, Scene, SceneBody, Shape};

/// Colour format the renderer draws in.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Set (to anything) to make a missing GPU adapter fail GPU tests instead of skipping them.
pub const REQUIRE_ADAPTER_VAR: &str = "CHAOSLAB_REQUIRE_ADAPTER";

/// Why rendering could not happen.
#[derive(Debug, Error)]
pub enum RenderError {
    /// No adapter (GPU or software) was found.
    #[error(
        "no GPU adapter found ({0}). On a machine without a GPU install a software Vulkan/GL \
         driver: `apt-get install -y mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri libegl-mesa0` \
         (force one with WGPU_BACKEND=vulkan or gl)"
    )]
    NoAdapter(String),
    /// The device could not be created.
    #[error("cannot create the GPU device: {0}")]
    Device(String),
    /// Reading the image back failed.
    #[error("cannot read the rendered image back: {0}")]
    Readback(String),
    /// Bad image size.
    #[error("image size {0}×{1} is out of range: allowed 16–8192 per side")]
    Size(u32, u32),
}

/// An orbit camera around a target point, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at (m).
    pub target: [f32; 3],
    /// Azimuth about z (rad).
    pub yaw_rad: f32,
    /// Elevation above the ground plane (rad).
    pub pitch_rad: f32,
    /// Distance from the target (m).
    pub distance_m: f32,
    /// Vertical field of view (rad).
    pub fov_rad: f32,
}

impl OrbitCamera {
    /// A view that frames the robot of `scene`, centred on its centre of mass: 2.2 m (water)
    /// or 2.6 m (ground) away, or farther for a robot larger than about a metre across (three
    /// times the reach of its farthest part from the centre of mass, which the field of view
    /// holds with room to move).
    pub fn framing(scene: &Scene) -> Self {
        let base: f32 = if scene.in_water { 2.2 } else { 2.6 };
        Self {
            target: scene.com,
            yaw_rad: -0.9,
            pitch_rad: if scene.in_water { 0.95 } else { 0.5 },
            distance_m: base.max(3.0 * scene.reach_m()),
            fov_rad: 0.8,
        }
    }
    /// Camera position (m).
    pub fn eye(&self) -> Vec3 {
        let dir = Vec3::new(
            self.pitch_rad.cos() * self.yaw_rad.cos(),
            self.pitch_rad.cos() * self.yaw_rad.sin(),
            self.pitch_rad.sin(),
        );
        Vec3::from(self.target) + dir * self.distance_m
    }
    /// Projection × view for an image of aspect `aspect`.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view =
            glam::camera::rh::view::look_at_mat4(self.eye(), Vec3::from(self.target), Vec3::Z);
        let proj = glam::camera::rh::proj::directx::perspective(self.fov_rad, aspect, 0.02, 400.0);
        proj * view
    }
    /// A world-space ray (origin, unit direction) through pixel (`x`, `y`) of a `w`×`h` image.
    pub fn ray(&self, x: f32, y: f32, w: f32, h: f32) -> (Vec3, Vec3) {
        let inv = self.view_proj(w / h).inverse();
        let ndc = Vec3::new(2.0 * x / w - 1.0, 1.0 - 2.0 * y / h, 0.0);
        let near = inv.project_point3(ndc);
        let far = inv.project_point3(Vec3::new(ndc.x, ndc.y, 1.0));
        (near, (far - near).normalize())
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    env: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Instance {
    model: [[f32; 4]; 4],
    normal: [[f32; 3]; 3],
    colour: [f32; 4],
}

impl Instance {
    fn new(translation: Vec3, rotation: Quat, scale: Vec3, colour: [f32; 4]) -> Self {
        let model = Mat4::from_scale_rotation_translation(scale, rotation, translation);
        let normal = Mat3::from_mat4(model).inverse().transpose();
        Self {
            model: model.to_cols_array_2d(),
            normal: normal.to_cols_array_2d(),
            colour,
        }
    }
}

/// Optional overlays drawn over the bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlays {
    /// The centre-of-mass trail (white).
    pub trail: bool,
    /// Fluid-force arrows (cyan), from each body's centre of mass.
    pub fluid_forces: bool,
    /// Muscle-torque arrows (magenta) along each joint axis, right-hand rule.
    pub joint_torques: bool,
    /// Multiplies the base arrow lengths ([`ARROW_M_PER_UNIT_WATER`], [`ARROW_M_PER_UNIT_LAND`]).
    pub arrow_scale: f32,
}

/// Arrow length per N or Nm in water (the swimmer's loads: mean ≈ 0.1, peaks ≈ 1).
pub const ARROW_M_PER_UNIT_WATER: f32 = 0.5;
/// Arrow length per Nm on land (the quadruped's torques: mean ≈ 5, peaks ≈ 20).
pub const ARROW_M_PER_UNIT_LAND: f32 = 0.03;

impl Default for Overlays {
    fn default() -> Self {
        Self {
            trail: true,
            fluid_forces: false,
            joint_torques: false,
            arrow_scale: 1.0,
        }
    }
}

/// Colour of the centre-of-mass trail.
pub const TRAIL_COLOUR: [f32; 4] = [0.95, 0.95, 0.92, 1.0];
/// Colour of fluid-force arrows.
pub const FORCE_COLOUR: [f32; 4] = [0.10, 0.95, 0.95, 1.0];
/// Colour of muscle-torque arrows.
pub const TORQUE_COLOUR: [f32; 4] = [0.95, 0.20, 0.95, 1.0];
/// Colour of a push arrow (orange).
const PUSH_COLOUR: [f32; 4] = [1.0, 0.55, 0.1, 1.0];
/// Longest arrow drawn (m); longer loads are clipped to it.
pub const MAX_ARROW_M: f32 = 0.6;
/// Most trail segments drawn; longer trails are thinned evenly.
pub const MAX_TRAIL_SEGMENTS: usize = 400;

/// Instances per built-in mesh (cube, cylinder, sphere, cone) in the order they are drawn: the
/// bodies and trail, the hover outline's shell, the highlighted part, then the load arrows.
type MeshInstances = [[Vec<Instance>; 4]; 4];

/// The layers a hull body is drawn in, in order: the bodies, the outline's shell, the
/// highlighted part.
const HULL_LAYERS: usize = 3;

/// A hull body's mesh, its instance, and its layer (below [`HULL_LAYERS`]).
type HullInstance = (u16, Instance, usize);

/// Colour of the hover outline (drawn unlit).
pub const OUTLINE_COLOUR: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// The hover outline's width on screen (pixels of the image), at any zoom.
pub const OUTLINE_PX: f32 = 2.5;

/// The world width (m) that [`OUTLINE_PX`] pixels span at `distance_m` from a camera of
/// vertical field of view `fov_rad` drawing an image `height_px` tall.
pub fn outline_width_m(distance_m: f32, fov_rad: f32, height_px: u32) -> f32 {
    OUTLINE_PX * 2.0 * distance_m * (0.5 * fov_rad).tan() / height_px.max(1) as f32
}

struct MeshBuf {
    vertices: wgpu::Buffer,
    count: u32,
}

/// Pipelines and meshes; draws scenes.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    scene_pipeline: wgpu::RenderPipeline,
    /// The hover outline: an unlit shell about the part, drawn after the other bodies without
    /// writing depth, then covered by the part itself: only its rim stays.
    outline_pipeline: wgpu::RenderPipeline,
    /// The scene pipeline without depth test, for load arrows that must show through bodies.
    arrow_pipeline: wgpu::RenderPipeline,
    ground_pipeline: wgpu::RenderPipeline,
    camera_buf: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: [MeshBuf; 4],
    /// The part drawn highlighted (hover or selection): brightened, with a white outline.
    pub highlight: Option<Part>,
    /// Which overlays to draw.
    pub overlays: Overlays,
}

const CUBE: usize = 0;
const CYLINDER: usize = 1;
const SPHERE: usize = 2;
const CONE: usize = 3;

/// The instances that draw body `b` in `colour`, its shapes grown by `grow` (m; 0 for the body
/// itself, the outline's width for its outline shell): built-in meshes into `out`, a hull into
/// `hulls` (in `layer`), grown about its own centre.
fn shape_instances(
    scene: &Scene,
    b: &SceneBody,
    colour: [f32; 4],
    grow: f32,
    out: &mut [Vec<Instance>; 4],
    hulls: &mut Vec<HullInstance>,
    layer: usize,
) {
    let t = Vec3::from(b.translation);
    let r = Quat::from_array(b.rotation);
    // The round side of a capsule or cylinder along x.
    let side = |half_height: f32, radius: f32| {
        Instance::new(t, r, Vec3::new(half_height, radius, radius), colour)
    };
    match b.shape {
        Shape::Cuboid { half_extents } => out[CUBE].push(Instance::new(
            t,
            r,
            Vec3::from(half_extents) + Vec3::splat(grow),
            colour,
        )),
        Shape::Capsule {
            half_height,
            radius,
        } => {
            let radius = radius + grow;
            out[CYLINDER].push(side(half_height, radius));
            for end in [-1.0f32, 1.0] {
                out[SPHERE].push(Instance::new(
                    t + r * Vec3::X * (end * half_height),
                    r,
                    Vec3::splat(radius),
                    colour,
                ));
            }
        }
        Shape::Sphere { radius } => {
            out[SPHERE].push(Instance::new(t, r, Vec3::splat(radius + grow), colour))
        }
        Shape::Hull { mesh, .. } => {
            let instance = if grow > 0.0 {
                // Scaled about the centre of its bounding box, each axis by as much as moves
                // the box's faces out by `grow` (a thin mesh gets the same rim as a thick one).
                let tris = scene.meshes.get(mesh as usize).map_or(&[][..], |m| &m[..]);
                let (lo, hi) = tris.iter().fold(
                    (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                    |(lo, hi), p| (lo.min(Vec3::from(*p)), hi.max(Vec3::from(*p))),
                );
                let (c, half) = if tris.is_empty() {
                    (Vec3::ZERO, Vec3::ONE)
                } else {
                    (0.5 * (lo + hi), (0.5 * (hi - lo)).max(Vec3::splat(1e-3)))
                };
                let k = Vec3::ONE + Vec3::splat(grow) / half;
                Instance::new(t + r * (c * (Vec3::ONE - k)), r, k, colour)
            } else {
                Instance::new(t, r, Vec3::ONE, colour)
            };
            hulls.push((mesh, instance, layer));
        }
        Shape::Cylinder {
            half_height,
            radius,
        } => {
            let (half_height, radius) = (half_height + grow, radius + grow);
            out[CYLINDER].push(side(half_height, radius));
            // The end caps: a cone flattened to its base disc, facing out.
            for (end, turn) in [
                (1.0f32, Quat::from_rotation_z(std::f32::consts::PI)),
                (-1.0, Quat::IDENTITY),
            ] {
                out[CONE].push(Instance::new(
                    t + r * Vec3::X * (end * half_height),
                    r * turn,
                    Vec3::new(1e-4, radius, radius),
                    colour,
                ));
            }
        }
    }
}

/// The renderer's pipelines.
struct Pipelines {
    scene: wgpu::RenderPipeline,
    outline: wgpu::RenderPipeline,
    arrow: wgpu::RenderPipeline,
    ground: wgpu::RenderPipeline,
}

/// Compiles the shaders and builds the pipelines drawing into `format` with the camera `layout`.
fn pipelines(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> Pipelines {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("scene pipeline layout"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let scene_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("scene.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
    });
    let ground_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("ground.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/ground.wgsl").into()),
    });
    let vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    let instance_attrs = wgpu::vertex_attr_array![
        2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
        6 => Float32x3, 7 => Float32x3, 8 => Float32x3, 9 => Float32x4
    ];
    let depth = Some(wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    });
    let target = [Some(wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState::REPLACE),
        write_mask: wgpu::ColorWrites::ALL,
    })];
    let scene_buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<mesh::Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &vertex_attrs,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &instance_attrs,
        }),
    ];
    let pipeline_with = |label: &str,
                         shader: &wgpu::ShaderModule,
                         (vs, fs): (&str, &str),
                         buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                         depth: Option<wgpu::DepthStencilState>| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: shader,
                entry_point: Some(vs),
                compilation_options: Default::default(),
                buffers,
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: depth,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: shader,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &target,
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let pipeline = |label: &str,
                    shader: &wgpu::ShaderModule,
                    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                    depth: Option<wgpu::DepthStencilState>| {
        pipeline_with(label, shader, ("vs_main", "fs_main"), buffers, depth)
    };
    let scene_pipeline = pipeline(
        "scene pipeline",
        &scene_shader,
        &scene_buffers,
        depth.clone(),
    );
    let outline_pipeline = pipeline_with(
        "outline pipeline",
        &scene_shader,
        ("vs_main", "fs_flat"),
        &scene_buffers,
        Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
    );
    // Arrows test depth among themselves only: drawn last, they always show.
    let arrow_pipeline = pipeline(
        "arrow pipeline",
        &scene_shader,
        &scene_buffers,
        Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
    );
    let ground_pipeline = pipeline("ground pipeline", &ground_shader, &[], depth);
    Pipelines {
        scene: scene_pipeline,
        outline: outline_pipeline,
        arrow: arrow_pipeline,
        ground: ground_pipeline,
    }
}

/// A rod (unit cylinder scaled) from `a` to `b` of radius `r`, or `None` if degenerate.
fn rod(a: Vec3, b: Vec3, r: f32, colour: [f32; 4]) -> Option<Instance> {
    let d = b - a;
    let len = d.length();
    (len > 1e-6 && len.is_finite()).then(|| {
        Instance::new(
            0.5 * (a + b),
            Quat::from_rotation_arc(Vec3::X, d / len),
            Vec3::new(0.5 * len, r, r),
            colour,
        )
    })
}

impl Renderer {
    /// A renderer on its own device, for off-screen images (no window, no display).
    pub fn headless() -> Result<Self, RenderError> {
        // Vulkan (or the platform's native API) first; GL only if that finds nothing, because the
        // GL loader probes display servers and complains on machines that have none.
        let env = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let forced = std::env::var_os("WGPU_BACKEND").is_some();
        let mut tries = Vec::new();
        if !forced {
            let mut primary = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            primary.backends = wgpu::Backends::PRIMARY;
            tries.push(primary);
        }
        tries.push(env);
        let mut last_error = String::from("no backend tried");
        for desc in tries {
            let instance = wgpu::Instance::new(desc);
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    ..Default::default()
                }));
            let adapter = match adapter {
                Ok(a) => a,
                Err(e) => {
                    last_error = e.to_string();
                    continue;
                }
            };
            let (device, queue) = pollster::block_on(
                adapter.request_device(&wgpu::DeviceDescriptor {
                    label: Some("chaoslab device"),
                    required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                        .using_resolution(adapter.limits()),
                    ..Default::default()
                }),
            )
            .map_err(|e| RenderError::Device(e.to_string()))?;
            return Ok(Self::new(device, queue, COLOR_FORMAT));
        }
        Err(RenderError::NoAdapter(last_error))
    }

    /// For tests and tools that need an adapter: a headless renderer, or `None` after one loud
    /// line on stderr naming the fix when the machine has no adapter. With the environment
    /// variable [`REQUIRE_ADAPTER_VAR`] set (CI sets it), a missing adapter panics instead, so a
    /// CI run never skips what it installed an adapter for.
    pub fn headless_or_skip(what: &str) -> Option<Self> {
        match Self::headless() {
            Ok(r) => Some(r),
            Err(e) if std::env::var_os(REQUIRE_ADAPTER_VAR).is_some() => {
                panic!("{what}: {e} ({REQUIRE_ADAPTER_VAR} is set, so this is a failure)")
            }
            Err(e) => {
                // Straight to stderr, not `eprintln!`: the test harness captures the macros'
                // output of passing tests, and this line must be seen.
                use std::io::Write;
                let _ = writeln!(std::io::stderr(), "SKIPPED {what}: {e}");
                None
            }
        }
    }

    /// A renderer on a given device, drawing into textures of `format`.
    pub fn new(device: wgpu::Device, queue: wgpu::Queue, format: wgpu::TextureFormat) -> Self {
        let camera_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera uniform"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buf.as_entire_binding(),
            }],
        });
        let Pipelines {
            scene: scene_pipeline,
            outline: outline_pipeline,
            arrow: arrow_pipeline,
            ground: ground_pipeline,
        } = pipelines(&device, &layout, format);
        let upload = |name: &str, v: Vec<mesh::Vertex>| MeshBuf {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(name),
                contents: bytemuck::cast_slice(&v),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            count: v.len() as u32,
        };
        let meshes = [
            upload("cube mesh", mesh::cube()),
            upload("cylinder mesh", mesh::cylinder(24)),
            upload("sphere mesh", mesh::sphere(12, 24)),
            upload("cone mesh", mesh::cone(16)),
        ];
        Self {
            device,
            queue,
            scene_pipeline,
            outline_pipeline,
            arrow_pipeline,
            ground_pipeline,
            camera_buf,
            bind_group,
            meshes,
            highlight: None,
            overlays: Overlays::default(),
        }
    }

    /// The device (for callers that create their own targets).
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// Trail segments go with the bodies (`out`); load arrows into `arrows`.
    fn overlay_instances(
        &self,
        scene: &Scene,
        out: &mut [Vec<Instance>; 4],
        arrows: &mut [Vec<Instance>; 4],
    ) {
        let o = &self.overlays;
        // Slightly above the ground so the trail of a walker does not fight the grid.
        let lift = if scene.in_water { 0.0 } else { 0.01 };
        if o.trail && scene.trail.len() >= 2 {
            let n = scene.trail.len();
            let stride = (n - 1).div_ceil(MAX_TRAIL_SEGMENTS).max(1);
            let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
            if idx.last() != Some(&(n - 1)) {
                idx.push(n - 1);
            }
            for w in idx.windows(2) {
                let a = Vec3::from(scene.trail[w[0]]) + Vec3::Z * lift;
                let b = Vec3::from(scene.trail[w[1]]) + Vec3::Z * lift;
                out[CYLINDER].extend(rod(a, b, 0.006, TRAIL_COLOUR));
            }
        }
        let base = if scene.in_water {
            ARROW_M_PER_UNIT_WATER
        } else {
            ARROW_M_PER_UNIT_LAND
        };
        let scale = base * o.arrow_scale;
        for l in &scene.loads {
            let (on, colour) = match l.kind {
                LoadKind::FluidForce => (o.fluid_forces, FORCE_COLOUR),
                LoadKind::JointTorque => (o.joint_torques, TORQUE_COLOUR),
                LoadKind::Push => (true, PUSH_COLOUR),
            };
            let v = Vec3::from(l.vector) * scale;
            let len = v.length();
            if !on || !len.is_finite() || len <= 0.01 {
                continue;
            }
            let dir = v / len;
            let len = len.min(MAX_ARROW_M);
            let a = Vec3::from(l.origin);
            let head = (0.3 * len).min(0.06);
            let neck = a + dir * (len - head);
            arrows[CYLINDER].extend(rod(a, neck, 0.008, colour));
            arrows[CONE].extend(rod(neck, a + dir * len, 0.022, colour));
        }
    }

    /// Per-mesh instances of the bodies and trail, and of the load arrows; and each hull body's
    /// mesh with its instance.
    /// The highlighted part's outline is [`OUTLINE_PX`] wide at its distance from `camera`, in
    /// an image `height_px` tall.
    fn instances(
        &self,
        scene: &Scene,
        camera: &OrbitCamera,
        height_px: u32,
    ) -> (MeshInstances, Vec<HullInstance>) {
        let mut out: [Vec<Instance>; 4] = Default::default();
        let mut outline: [Vec<Instance>; 4] = Default::default();
        let mut highlighted: [Vec<Instance>; 4] = Default::default();
        let mut arrows: [Vec<Instance>; 4] = Default::default();
        let mut hulls = Vec::new();
        let grow = scene
            .bodies
            .iter()
            .find(|b| self.highlight == Some(b.part))
            .map_or(0.0, |b| {
                let d = (Vec3::from(b.translation) - camera.eye()).length();
                outline_width_m(d, camera.fov_rad, height_px)
            });
        for b in &scene.bodies {
            let mut colour = b.colour;
            if self.highlight == Some(b.part) {
                colour = [
                    (colour[0] * 1.4).min(1.0),
                    (colour[1] * 1.4).min(1.0),
                    (colour[2] * 1.4).min(1.0),
                    colour[3],
                ];
                // The outline: the same shapes grown by `grow`, in the outline's colour.
                shape_instances(scene, b, OUTLINE_COLOUR, grow, &mut outline, &mut hulls, 1);
                shape_instances(scene, b, colour, 0.0, &mut highlighted, &mut hulls, 2);
            } else {
                shape_instances(scene, b, colour, 0.0, &mut out, &mut hulls, 0);
            }
        }
        self.overlay_instances(scene, &mut out, &mut arrows);
        ([out, outline, highlighted, arrows], hulls)
    }

    /// The hulls' triangles with flat normals, one vertex range per hull body, in one buffer
    /// (the meshes are small and change only when a robot is loaded or damaged), and the hull
    /// bodies' instances; None where the scene has no hull.
    #[allow(clippy::type_complexity)]
    fn hull_buffers(
        &self,
        scene: &Scene,
        hulls: &[HullInstance],
    ) -> (
        Option<(wgpu::Buffer, wgpu::Buffer)>,
        Vec<std::ops::Range<u32>>,
    ) {
        let mut hull_vertices: Vec<mesh::Vertex> = Vec::new();
        let mut hull_ranges: Vec<std::ops::Range<u32>> = Vec::with_capacity(hulls.len());
        for &(m, _, _) in hulls {
            let start = hull_vertices.len() as u32;
            if let Some(tris) = scene.meshes.get(m as usize) {
                for t in tris.chunks_exact(3) {
                    let (a, b, c) = (Vec3::from(t[0]), Vec3::from(t[1]), Vec3::from(t[2]));
                    let n = (b - a).cross(c - a).normalize_or_zero().to_array();
                    for p in [a, b, c] {
                        hull_vertices.push(mesh::Vertex {
                            pos: p.to_array(),
                            normal: n,
                        });
                    }
                }
            }
            hull_ranges.push(start..hull_vertices.len() as u32);
        }
        let hull_buffers = (!hull_vertices.is_empty()).then(|| {
            let init = |label, contents: &[u8]| {
                self.device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(label),
                        contents,
                        usage: wgpu::BufferUsages::VERTEX,
                    })
            };
            let inst: Vec<Instance> = hulls.iter().map(|&(_, i, _)| i).collect();
            (
                init("hull vertices", bytemuck::cast_slice(&hull_vertices)),
                init("hull instances", bytemuck::cast_slice(&inst)),
            )
        });
        (hull_buffers, hull_ranges)
    }

    /// Draws `scene` seen by `camera` into `view` (a `width`×`height` texture of the renderer's
    /// format), with its own depth buffer.
    pub fn render(
        &self,
        view: &wgpu::TextureView,
        width: u32,
        height: u32,
        scene: &Scene,
        camera: &OrbitCamera,
    ) {
        let ground_z = if scene.in_water { -0.5 } else { 0.0 };
        let (instances, hulls) = self.instances(scene, camera, height);
        let uniform = CameraUniform {
            view_proj: camera
                .view_proj(width as f32 / height as f32)
                .to_cols_array_2d(),
            eye: camera.eye().extend(1.0).to_array(),
            light_dir: Vec3::new(-0.4, -0.3, -1.0)
                .normalize()
                .extend(0.0)
                .to_array(),
            env: [
                if scene.in_water { 1.0 } else { 0.0 },
                ground_z,
                if scene.in_water { 0.5 } else { 1.0 },
                12.0,
            ],
        };
        self.queue
            .write_buffer(&self.camera_buf, 0, bytemuck::bytes_of(&uniform));

        let (hull_buffers, hull_ranges) = self.hull_buffers(scene, &hulls);
        let buffers: Vec<Option<wgpu::Buffer>> = instances
            .iter()
            .flatten()
            .map(|v| {
                (!v.is_empty()).then(|| {
                    self.device
                        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("instances"),
                            contents: bytemuck::cast_slice(v),
                            usage: wgpu::BufferUsages::VERTEX,
                        })
                })
            })
            .collect();
        let depth = create_target(
            &self.device,
            "depth",
            width,
            height,
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let depth_view = depth.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("scene encoder"),
            });
        {
            let sky = if scene.in_water {
                wgpu::Color {
                    r: 0.004,
                    g: 0.04,
                    b: 0.08,
                    a: 1.0,
                }
            } else {
                wgpu::Color {
                    r: 0.58,
                    g: 0.64,
                    b: 0.72,
                    a: 1.0,
                }
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(sky),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_pipeline(&self.ground_pipeline);
            pass.draw(0..6, 0..1);
            // Layer by layer: the bodies, the outline's shell (tested against them, hiding
            // nothing), the highlighted part over it; then the arrows.
            let pipelines = [
                &self.scene_pipeline,
                &self.outline_pipeline,
                &self.scene_pipeline,
                &self.arrow_pipeline,
            ];
            for (group, pipeline) in pipelines.into_iter().enumerate() {
                pass.set_pipeline(pipeline);
                if let Some((vertices, inst)) =
                    hull_buffers.as_ref().filter(|_| group < HULL_LAYERS)
                {
                    pass.set_vertex_buffer(0, vertices.slice(..));
                    pass.set_vertex_buffer(1, inst.slice(..));
                    for (k, range) in hull_ranges.iter().enumerate() {
                        if hulls[k].2 == group {
                            pass.draw(range.clone(), k as u32..k as u32 + 1);
                        }
                    }
                }
                for k in 0..4 {
                    if let Some(buf) = &buffers[4 * group + k] {
                        pass.set_vertex_buffer(0, self.meshes[k].vertices.slice(..));
                        pass.set_vertex_buffer(1, buf.slice(..));
                        pass.draw(0..self.meshes[k].count, 0..instances[group][k].len() as u32);
                    }
                }
            }
        }
        self.queue.submit([encoder.finish()]);
    }

    /// Renders `scene` off-screen and returns `width`×`height` RGBA8 (sRGB) pixels, row-major.
    pub fn render_to_rgba(
        &self,
        scene: &Scene,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>, RenderError> {
        if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
            return Err(RenderError::Size(width, height));
        }
        let texture = create_target(
            &self.device,
            "offscreen colour",
            width,
            height,
            COLOR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.render(&view, width, height, scene, camera);
        // Rows of a texture-to-buffer copy are padded to 256 bytes.
        let row = 4 * width;
        let padded = row.div_ceil(256) * 256;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback encoder"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut out = Vec::with_capacity((row * height) as usize);
        for y in 0..height as usize {
            let start = y * padded as usize;
            out.extend_from_slice(&data[start..start + row as usize]);
        }
        drop(data);
        buffer.unmap();
        Ok(out)
    }
}

/// A 2D single-sample texture for rendering into (colour or depth).
pub fn create_target(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// Writes RGBA8 pixels to a PNG file.
pub fn write_png(
    path: &std::path::Path,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> std::io::Result<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(std::io::Error::other)?;
    w.write_image_data(rgba).map_err(std::io::Error::other)?;
    Ok(())
}
