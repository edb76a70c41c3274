// egui's meshes: a vertex colour (sRGB-encoded, premultiplied alpha) times a texture sample
// (the font atlas, whose white texel paints the untextured shapes).
//
// egui-wgpu's own shader branches on a uniform (software or hardware texture filtering) and
// carries the dithering and the manual bilinear filter in the same function; on the software
// rasterizer lavapipe that shader costs 3–4 times this one per pixel and per triangle
// (`examples/frame_stats`), so orbitscope draws egui's meshes with this one. Same vertex
// layout, same blending, the same pixels as egui-wgpu's hardware-filtering path.

struct Locals {
    screen_size_points: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> locals: Locals;

// The bind groups egui-wgpu made for its textures: texture, sampler, flags (unused here).
@group(1) @binding(0) var tex: texture_2d<f32>;
@group(1) @binding(1) var tex_sampler: sampler;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) pos_points: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: u32,
) -> VsOut {
    var out: VsOut;
    out.position = vec4<f32>(
        2.0 * pos_points.x / locals.screen_size_points.x - 1.0,
        1.0 - 2.0 * pos_points.y / locals.screen_size_points.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.color = vec4<f32>(
        f32(color & 255u),
        f32((color >> 8u) & 255u),
        f32((color >> 16u) & 255u),
        f32((color >> 24u) & 255u),
    ) / 255.0;
    return out;
}

// A target without sRGB encoding (what orbitscope uses): the gamma-space colour as it is.
@fragment
fn fs_gamma(in: VsOut) -> @location(0) vec4<f32> {
    return in.color * textureSample(tex, tex_sampler, in.uv);
}

// An sRGB target (a window surface with no other format): the hardware encodes, so decode.
@fragment
fn fs_linear(in: VsOut) -> @location(0) vec4<f32> {
    let c = in.color * textureSample(tex, tex_sampler, in.uv);
    let low = c.rgb / 12.92;
    let high = pow((c.rgb + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return vec4<f32>(select(high, low, c.rgb < vec3<f32>(0.04045)), c.a);
}

// Triangles on the font atlas's white texel (egui's untextured shapes), where the sample is
// exactly 1: the colour alone, without the sampler's per-pixel work.
@fragment
fn fs_solid_gamma(in: VsOut) -> @location(0) vec4<f32> {
    return in.color;
}

@fragment
fn fs_solid_linear(in: VsOut) -> @location(0) vec4<f32> {
    let c = in.color;
    let low = c.rgb / 12.92;
    let high = pow((c.rgb + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return vec4<f32>(select(high, low, c.rgb < vec3<f32>(0.04045)), c.a);
}
