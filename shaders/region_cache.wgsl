// The cached egui regions (src/render/region_cache.rs): a screen-sized texture holding the
// last pixels of regions drawn by egui alone over the clear colour (the side panel, the status
// bar), copied into the frame texel for texel.
//
// One triangle covers the whole target; the scissor rectangle is the region. textureLoad at
// the fragment's own pixel, written to a target of the same 8-bit format without blending,
// gives back the stored bytes exactly.

@group(0) @binding(0) var cache: texture_2d<f32>;

@vertex
fn vs_full(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // (-1, 1), (3, 1), (-1, -3): the target's rectangle lies inside.
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    return vec4<f32>(2.0 * x - 1.0, 1.0 - 2.0 * y, 0.0, 1.0);
}

@fragment
fn fs_copy(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(cache, vec2<i32>(p.xy), 0);
}
