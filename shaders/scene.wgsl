// Lit, shaded bodies of the scene snapshot: one instance per shape, Lambert + ambient + a soft
// rim, with an underwater depth tint when the scene is in water; and the hover outline's
// unlit shell.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light_dir: vec4<f32>,
    // x: 1 in water, 0 on ground; y: ground height (m); z: grid spacing (m); w: fog distance (m)
    env: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;

struct VsIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) n0: vec3<f32>,
    @location(7) n1: vec3<f32>,
    @location(8) n2: vec3<f32>,
    @location(9) colour: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
};

fn transform(in: VsIn) -> VsOut {
    let model = mat4x4<f32>(in.m0, in.m1, in.m2, in.m3);
    let normal_m = mat3x3<f32>(in.n0, in.n1, in.n2);
    let world = model * vec4<f32>(in.pos, 1.0);
    var out: VsOut;
    out.clip = cam.view_proj * world;
    out.world = world.xyz;
    out.normal = normalize(normal_m * in.normal);
    out.colour = in.colour;
    return out;
}

@vertex
fn vs_main(in: VsIn) -> VsOut {
    return transform(in);
}

// The hover outline's shell (the part grown by its instance), unlit.
@fragment
fn fs_flat(in: VsOut) -> @location(0) vec4<f32> {
    return in.colour;
}

fn water_tint(colour: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let d = distance(world, cam.eye.xyz);
    let k = clamp(d / cam.env.w, 0.0, 1.0) * cam.env.x;
    return mix(colour, vec3<f32>(0.05, 0.22, 0.32), k * 0.6);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = normalize(-cam.light_dir.xyz);
    let v = normalize(cam.eye.xyz - in.world);
    let diffuse = max(dot(n, l), 0.0);
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.25;
    let lit = in.colour.rgb * (0.28 + 0.72 * diffuse) + vec3<f32>(rim);
    return vec4<f32>(water_tint(lit, in.world), in.colour.a);
}
