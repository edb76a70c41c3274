// Thick line segments, one instance per segment, expanded to a screen-space quad of the
// requested pixel width (square caps, so polylines join without gaps).

struct View {
    view_proj: mat4x4<f32>,
    size_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct Segment {
    @location(0) a: vec3<f32>,
    @location(1) width_px: f32,
    @location(2) b: vec3<f32>,
    @location(3) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, seg: Segment) -> VsOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let corner = corners[vi % 6u];
    let ca = view.view_proj * vec4<f32>(seg.a, 1.0);
    let cb = view.view_proj * vec4<f32>(seg.b, 1.0);
    var out: VsOut;
    out.color = seg.color;
    if (ca.w <= 1e-6 || cb.w <= 1e-6) {
        // Behind the camera: a degenerate triangle.
        out.pos = vec4<f32>(0.0, 0.0, 2.0, 1.0);
        return out;
    }
    let half_size = 0.5 * view.size_px;
    let sa = ca.xy / ca.w * half_size;
    let sb = cb.xy / cb.w * half_size;
    let d = sb - sa;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let hw = 0.5 * seg.width_px;
    let t = corner.x;
    let p = mix(sa, sb, t) + dir * (2.0 * t - 1.0) * hw + nrm * corner.y * hw;
    let z = mix(ca.z / ca.w, cb.z / cb.w, t);
    out.pos = vec4<f32>(p / half_size, clamp(z, 0.0, 1.0), 1.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return in.color;
}
