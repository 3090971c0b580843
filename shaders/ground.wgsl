// The floor under the robot: a seabed (in water) or ground plane with a metre grid, drawn as one
// large quad at the ground height, fading into the background with distance.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light_dir: vec4<f32>,
    env: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    // Two triangles of a 200 m square centred under the camera.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[i] * 100.0 + cam.eye.xy;
    let world = vec3<f32>(c, cam.env.y);
    var out: VsOut;
    out.clip = cam.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let spacing = cam.env.z;
    let g = in.world.xy / spacing;
    let w = fwidth(g);
    let line = abs(fract(g - 0.5) - 0.5) / max(w, vec2<f32>(1e-4));
    let on_line = 1.0 - min(min(line.x, line.y), 1.0);
    let water = cam.env.x;
    let base = mix(vec3<f32>(0.55, 0.56, 0.52), vec3<f32>(0.36, 0.42, 0.40), water);
    let line_colour = mix(vec3<f32>(0.30, 0.31, 0.30), vec3<f32>(0.22, 0.30, 0.32), water);
    var colour = mix(base, line_colour, on_line * 0.8);
    let d = distance(in.world, cam.eye.xyz);
    let fog = clamp(d / (cam.env.w * mix(2.0, 0.6, water)), 0.0, 1.0);
    let sky = mix(vec3<f32>(0.78, 0.82, 0.86), vec3<f32>(0.05, 0.22, 0.32), water);
    colour = mix(colour, sky, fog);
    return vec4<f32>(colour, 1.0);
}
