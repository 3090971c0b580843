//! Unit meshes the renderer instances: a cube (±1), a cylinder along x (radius 1, x ∈ ±1) and a
//! sphere (radius 1). A capsule is drawn as a cylinder and two spheres.

use bytemuck::{Pod, Zeroable};

/// One mesh vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position.
    pub pos: [f32; 3],
    /// Outward normal.
    pub normal: [f32; 3],
}

/// Triangle list of the cube with half extent 1.
pub fn cube() -> Vec<Vertex> {
    let mut v = Vec::with_capacity(36);
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = [0.0f32; 3];
            n[axis] = sign;
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = [0.0f32; 3];
                p[axis] = sign;
                p[u] = a;
                p[w] = b;
                Vertex { pos: p, normal: n }
            };
            let quad = [
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ];
            let tri = if sign > 0.0 {
                [0, 1, 2, 0, 2, 3]
            } else {
                [0, 2, 1, 0, 3, 2]
            };
            v.extend(tri.iter().map(|&i| quad[i]));
        }
    }
    v
}

/// Triangle list of the cylinder along x with radius 1 and x ∈ [−1, 1] (sides only; the caps are
/// covered by the capsule's spheres).
pub fn cylinder(segments: usize) -> Vec<Vertex> {
    let mut v = Vec::with_capacity(6 * segments);
    let ring = |k: usize| {
        let a = std::f32::consts::TAU * k as f32 / segments as f32;
        (a.cos(), a.sin())
    };
    for k in 0..segments {
        let (c0, s0) = ring(k);
        let (c1, s1) = ring(k + 1);
        let p = |x: f32, c: f32, s: f32| Vertex {
            pos: [x, c, s],
            normal: [0.0, c, s],
        };
        v.extend([
            p(-1.0, c0, s0),
            p(1.0, c0, s0),
            p(1.0, c1, s1),
            p(-1.0, c0, s0),
            p(1.0, c1, s1),
            p(-1.0, c1, s1),
        ]);
    }
    v
}

/// Triangle list of the unit sphere (latitude–longitude).
pub fn sphere(rings: usize, segments: usize) -> Vec<Vertex> {
    let mut v = Vec::with_capacity(6 * rings * segments);
    let point = |i: usize, k: usize| {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        let ph = std::f32::consts::TAU * k as f32 / segments as f32;
        let p = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
        Vertex { pos: p, normal: p }
    };
    for i in 0..rings {
        for k in 0..segments {
            let (a, b, c, d) = (
                point(i, k),
                point(i + 1, k),
                point(i + 1, k + 1),
                point(i, k + 1),
            );
            v.extend([a, b, c, a, c, d]);
        }
    }
    v
}

/// Triangle list of the cone along x: base disc of radius 1 at x = −1, apex at x = +1.
pub fn cone(segments: usize) -> Vec<Vertex> {
    let mut v = Vec::with_capacity(6 * segments);
    let ring = |k: usize| {
        let a = std::f32::consts::TAU * k as f32 / segments as f32;
        (a.cos(), a.sin())
    };
    // Side normals lean forward: the slope is 2 along x per 1 of radius.
    let side = |c: f32, s: f32| {
        let n = [0.5f32, c, s];
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        [n[0] / l, n[1] / l, n[2] / l]
    };
    for k in 0..segments {
        let (c0, s0) = ring(k);
        let (c1, s1) = ring(k + 1);
        let (cm, sm) = (0.5 * (c0 + c1), 0.5 * (s0 + s1));
        v.extend([
            Vertex {
                pos: [-1.0, c0, s0],
                normal: side(c0, s0),
            },
            Vertex {
                pos: [-1.0, c1, s1],
                normal: side(c1, s1),
            },
            Vertex {
                pos: [1.0, 0.0, 0.0],
                normal: side(cm, sm),
            },
        ]);
        let base = [-1.0f32, 0.0, 0.0];
        v.extend([
            Vertex {
                pos: [-1.0, 0.0, 0.0],
                normal: base,
            },
            Vertex {
                pos: [-1.0, c1, s1],
                normal: base,
            },
            Vertex {
                pos: [-1.0, c0, s0],
                normal: base,
            },
        ]);
    }
    v
}
