// Translucent planes (Poincaré-section tangent planes): a see-through fill with a stronger rim
// and a faint grid, alpha-blended over what is already drawn.

struct View {
    view_proj: mat4x4<f32>,
    size_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct Vertex {
    @location(0) pos: vec3<f32>,
    @location(1) color: vec4<f32>,
    @location(2) uv: vec2<f32>,
};

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) uv: vec2<f32>,
};

@vertex
fn vs_main(v: Vertex) -> VsOut {
    var out: VsOut;
    let c = view.view_proj * vec4<f32>(v.pos, 1.0);
    out.pos = vec4<f32>(c.xy, clamp(c.z, 0.0, c.w), c.w);
    out.color = v.color;
    out.uv = v.uv;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let e = max(abs(in.uv.x), abs(in.uv.y));
    let w = max(fwidth(e), 1e-4);
    // Rim: about two pixels wide, opaque-ish.
    let rim = smoothstep(1.0 - 3.0 * w, 1.0 - w, e);
    // Grid every 0.5 in plane coordinates.
    let g = abs(fract(in.uv * 2.0 + 0.5) - 0.5) / max(fwidth(in.uv * 2.0), vec2<f32>(1e-4));
    let grid = 1.0 - clamp(min(g.x, g.y), 0.0, 1.0);
    let alpha = clamp(in.color.a + 0.15 * grid + (0.9 - in.color.a) * rim, 0.0, 1.0);
    return vec4<f32>(in.color.rgb, alpha);
}
