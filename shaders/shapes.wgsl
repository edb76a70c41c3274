// Filled triangles with a colour per vertex: the mechanism, markers and view backgrounds.

struct View {
    view_proj: mat4x4<f32>,
    size_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct Vertex {
    @location(0) pos: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(v: Vertex) -> VsOut {
    var out: VsOut;
    let c = view.view_proj * vec4<f32>(v.pos, 1.0);
    out.pos = vec4<f32>(c.xy, clamp(c.z, 0.0, c.w), c.w);
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.color;
}
