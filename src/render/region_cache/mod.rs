//! Cached egui regions: the pixels of screen rectangles whose content egui alone decides —
//! the side panel and the status bar (egui over the clear colour) and the insides of windows
//! (egui over the window's own opaque fill) — kept from frame to frame, and only the bands
//! whose triangles changed drawn again.
//!
//! On the software rasterizer every egui triangle costs vertex shading, set-up and binning
//! each frame; the side panel alone is ~5 000 of them (≈ 20 M instructions of the
//! everything-on frame's 124 M, `examples/frame_stats`) and the linearization window's text
//! ~2 000, while a running walker changes only a few of their lines (the scrubber's time, a
//! number). A region is split into bands of [`BAND_PX`] rows; each band's hash covers, in
//! drawing order, every triangle that may touch it (its vertices, texture, clip rectangle and
//! pipeline) and what lies under it (the clear colour, the scale). A band whose hash is
//! unchanged keeps its pixels; the others are drawn again (a panel's first filled with the
//! clear colour), with the triangles that touch them, clipped to them. The frame then takes
//! the region from the cache texture texel for texel (`shaders/region_cache.wgsl`).
//!
//! The pixels are the ones a direct draw makes, not an approximation. A panel region is used
//! in a frame only when nothing but its own meshes paints into it — no scene viewport meets
//! it, no triangle of an earlier mesh reaches it (a separator line along its edge is trimmed
//! off), and its meshes (consecutive in egui's order) are all clipped inside it; the copy
//! takes their place. A window region is used only when one mesh's opaque untextured
//! triangles cover every pixel centre of it ([`covers`]: by a margin on the cover's outline,
//! the rasterizer's own fill rule on the edges its triangles share), so that nothing drawn
//! before shows through; that mesh and every later one go into the cache, their triangles
//! that reach outside the region are also drawn directly, and the copy comes last. The cache
//! texture has the target's size and format, so every triangle is drawn at the same
//! coordinates with the same pipeline as in the frame. A new font glyph (a partial atlas
//! update) changes no texel a drawn triangle sampled (egui keeps a texel of padding between
//! glyphs); a replaced or freed texture redraws everything. Tests: in `tests/it/render.rs`,
//! `cached_regions_paint_what_a_direct_draw_paints` (48 frames of a walking session with
//! layers, themes and windows switched, byte for byte against the same frames drawn in full,
//! with the copies as transfers and as draws) and
//! `the_two_profiles_paint_the_same_frame_under_one_look` (a fresh cache against egui-wgpu's
//! own renderer, the standard profile's, under one look).
//!
//! Where the target is a copy destination (the offscreen target; the window's surface where
//! the driver allows), every copy is a transfer after the frame's pass (row copies: the
//! fragment shader's copy cost lavapipe ~30 instructions a pixel, ~13 M of the frame for the
//! ~600 000 pixels of the panels and the two windows). Then nothing drawn in the pass inside
//! a copied region survives, so the scene's backgrounds, shapes and planes and the egui
//! meshes outside the cache skip those rectangles (the renderer draws them piece by piece
//! around them; a window's shadow and the views' labels under it included), and the later
//! triangles that reach a panel (its separator line, a menu over it) are drawn over its copy
//! in a small pass of their own. Without a copy destination the copies are draws in the pass,
//! a panel's in place of its meshes and a window's after the last primitive.
//!
//! The cache is the software render profile's ([`crate::render::RenderProfile::Software`]);
//! the standard profile draws every frame in full with egui-wgpu. [`plan`] decides, frame by
//! frame, what the cache gives; this module holds its geometry, hashes and texture.
//!
//! **What the cache relies on, and what guards each** (a broken one shows as a pixel that
//! differs from a direct draw; the byte-for-byte tests run on two drivers, Vulkan lavapipe
//! and GL llvmpipe, `scripts/test.sh`):
//!
//! | invariant | guarded by |
//! |---|---|
//! | egui's font atlas keeps a texel of padding around every glyph: a partial atlas update changes no texel a drawn triangle sampled | `tests/it/render.rs` `cached_regions_paint_what_a_direct_draw_paints` (new glyphs appear as the tour's caption and the windows open); a replaced or freed texture redraws every band |
//! | a panel's meshes are consecutive in egui's order and clipped inside it | checked each frame ([`plan::Plan`]'s region range: otherwise the panel is not cached) |
//! | a window's inside is its rectangle less its corner radius, stroke and 2 px (`app::frame`'s window insides), covered by its opaque fill | checked each frame ([`covers`]: every pixel centre inside opaque triangles, else not cached); unit test `a_cover_needs_every_pixel_centre_inside_opaque_triangles` |
//! | the rasterizer fills shared edges by the top-left rule and snaps vertices to 1/16 px | [`triangle_boxes`]' margin and [`covers`]' (unit test `a_triangle_box_holds_the_pixel_centres_it_may_cover`); the byte-for-byte tests on both drivers |
//! | the egui pass's texture bind-group layout equals egui-wgpu's (it draws with egui-wgpu's bind groups) | wgpu's validation, an error in every render test's error scope; `the_two_profiles_paint_the_same_frame_under_one_look` |
//! | the target is not sRGB (a copy would decode and encode every texel) | checked each frame: an sRGB target is not cached |
//! | the flat look (no shadows, square windows) | the software profile's look (`app::ui`); with rounded windows the ring around a cached inside would be a fan of slivers, not wrong but slow |

pub mod plan;

use std::ops::Range;

/// WGSL source.
pub const WGSL: &str = include_str!("../../../shaders/region_cache.wgsl");

/// Rows per band. Smaller bands redraw fewer pixels per change but hash tall triangles into
/// more bands; a text line is ~14–18 px.
pub const BAND_PX: u32 = 16;

/// A pixel rectangle `[x, y, width, height]`.
pub type PxRect = [u32; 4];

/// The intersection of two rectangles, if not empty.
pub fn intersect(a: PxRect, b: PxRect) -> Option<PxRect> {
    let x0 = a[0].max(b[0]);
    let y0 = a[1].max(b[1]);
    let x1 = (a[0] + a[2]).min(b[0] + b[2]);
    let y1 = (a[1] + a[3]).min(b[1] + b[3]);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
}

/// The smallest rectangle holding `a` and `b`.
pub fn union(a: PxRect, b: PxRect) -> PxRect {
    let x0 = a[0].min(b[0]);
    let y0 = a[1].min(b[1]);
    let x1 = (a[0] + a[2]).max(b[0] + b[2]);
    let y1 = (a[1] + a[3]).max(b[1] + b[3]);
    [x0, y0, x1 - x0, y1 - y0]
}

/// Whether `inner` lies inside `outer`.
pub fn contains(outer: PxRect, inner: PxRect) -> bool {
    inner[0] >= outer[0]
        && inner[1] >= outer[1]
        && inner[0] + inner[2] <= outer[0] + outer[2]
        && inner[1] + inner[3] <= outer[1] + outer[3]
}

/// `a` less `b`: up to four disjoint rectangles (above, below, left of and right of `b`).
pub fn subtract(a: PxRect, b: PxRect) -> Vec<PxRect> {
    let Some(i) = intersect(a, b) else {
        return vec![a];
    };
    let (ax1, ay1, ix1, iy1) = (a[0] + a[2], a[1] + a[3], i[0] + i[2], i[1] + i[3]);
    [
        [a[0], a[1], a[2], i[1] - a[1]],
        [a[0], iy1, a[2], ay1 - iy1],
        [a[0], i[1], i[0] - a[0], i[3]],
        [ix1, i[1], ax1 - ix1, i[3]],
    ]
    .into_iter()
    .filter(|r| r[2] > 0 && r[3] > 0)
    .collect()
}

/// `a` less every rectangle of `b`: disjoint rectangles (see [`subtract`]).
pub fn subtract_all(a: PxRect, b: &[PxRect]) -> Vec<PxRect> {
    b.iter().fold(vec![a], |pieces, r| {
        pieces.into_iter().flat_map(|p| subtract(p, *r)).collect()
    })
}

/// `rect` less the strip along one of its edges that holds `px` (a part of `rect`), the
/// narrowest such strip; `None` when that strip is more than an eighth of `rect` across.
pub fn trim(rect: PxRect, px: PxRect) -> Option<PxRect> {
    let [x, y, w, h] = rect;
    let (x1, y1) = (px[0] + px[2], px[1] + px[3]);
    // The strips' widths: from the top, the bottom, the left, the right edge.
    let cuts = [
        (y1 - y, h),
        (y + h - px[1], h),
        (x1 - x, w),
        (x + w - px[0], w),
    ];
    let (k, &(cut, across)) = cuts.iter().enumerate().min_by_key(|(_, (c, _))| *c)?;
    if 8 * cut > across {
        return None;
    }
    Some(match k {
        0 => [x, y1, w, h - cut],
        1 => [x, y, w, h - cut],
        2 => [x1, y, w - cut, h],
        _ => [x, y, w - cut, h],
    })
}

/// `⌊v⌋` (no libm call: without SSE4.1 `f32::floor` is one), for |v| < 2³¹.
#[inline]
fn floor_i(v: f32) -> i64 {
    let t = v as i64;
    t - i64::from((t as f32) > v)
}

/// How far beyond a triangle's bounding box a pixel centre may still be covered, px: the
/// snapping of vertices to the rasterizer's sub-pixel grid (Vulkan asks at least 4 bits,
/// 1/16 px; lavapipe has 8) and the vertex shader's rounding.
pub const SNAP_MARGIN_PX: f32 = 1.0 / 16.0;

/// Appends to `out`, for each triangle of `mesh` in order, the pixels it may cover: those
/// whose centre lies in its bounding box widened by [`SNAP_MARGIN_PX`] (a pixel is drawn when
/// the triangle covers its centre), within `clip` (`None`: none of them). A shape on whole
/// pixels has exactly its own pixels.
pub fn triangle_boxes(mesh: &egui::Mesh, ppp: f32, clip: PxRect, out: &mut Vec<Option<PxRect>>) {
    // Plain comparisons (f32::min and max also order NaNs): a NaN or infinite vertex makes
    // the sum of the coordinates non-finite, tested once.
    let mn = |p: f32, q: f32| if p < q { p } else { q };
    let mx = |p: f32, q: f32| if p > q { p } else { q };
    // Centres i + 0.5 within [v0 − margin, v1 + margin]: i from ⌈v0 − margin − ½⌉ to
    // ⌊v1 + margin − ½⌋ (an end past the last).
    let lo = |v: f32| (-floor_i(-(v - SNAP_MARGIN_PX - 0.5))).max(0) as u32;
    let hi = |v: f32| (floor_i(v + SNAP_MARGIN_PX - 0.5) + 1).max(0) as u32;
    out.reserve(mesh.indices.len() / 3);
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.vertices[i as usize].pos);
        let finite = (a.x + a.y + b.x + b.y + c.x + c.y).abs() < 1e9;
        out.push(if finite {
            let (x0, y0) = (
                lo(mn(mn(a.x, b.x), c.x) * ppp),
                lo(mn(mn(a.y, b.y), c.y) * ppp),
            );
            let x1 = hi(mx(mx(a.x, b.x), c.x) * ppp).max(x0);
            let y1 = hi(mx(mx(a.y, b.y), c.y) * ppp).max(y0);
            intersect([x0, y0, x1 - x0, y1 - y0], clip)
        } else {
            // A degenerate vertex: anywhere in its clip rectangle.
            Some(clip)
        });
    }
}

/// How far inside a triangle's every edge a pixel centre must lie to count as covered, px:
/// well above the rasterizer's snapping of vertices to its sub-pixel grid (1/256 px).
pub const COVER_MARGIN_PX: f32 = 1.0 / 32.0;

/// What [`covers`] decides from, as one digest (`rect`, the scale and the opaque untextured
/// triangles of `mesh`: indices and positions), or `None` when those triangles' bounding box
/// does not hold `rect` (no cover, without the scanline test).
pub fn cover_key(mesh: &egui::Mesh, rect: PxRect, ppp: f32) -> Option<u64> {
    if mesh.texture_id != egui::TextureId::default() {
        return None;
    }
    let mut h = BandHash(0x6a09_e667_f3bc_c908);
    h.mix((u64::from(rect[0]) << 32) | u64::from(rect[1]));
    h.mix((u64::from(rect[2]) << 32) | u64::from(rect[3]));
    h.mix(u64::from(ppp.to_bits()));
    let (mut x0, mut y0, mut x1, mut y1) = (f32::INFINITY, f32::INFINITY, 0.0f32, 0.0f32);
    for t in mesh.indices.chunks_exact(3) {
        let v = [t[0], t[1], t[2]].map(|i| &mesh.vertices[i as usize]);
        if v.iter()
            .any(|v| v.uv != egui::epaint::WHITE_UV || v.color.a() != 255)
        {
            continue;
        }
        for (&i, v) in t.iter().zip(v) {
            h.mix((u64::from(i) << 32) ^ u64::from(v.pos.x.to_bits()));
            h.mix(u64::from(v.pos.y.to_bits()));
            (x0, y0) = (x0.min(v.pos.x * ppp), y0.min(v.pos.y * ppp));
            (x1, y1) = (x1.max(v.pos.x * ppp), y1.max(v.pos.y * ppp));
        }
    }
    let holds = x0 <= rect[0] as f32
        && y0 <= rect[1] as f32
        && x1 >= (rect[0] + rect[2]) as f32
        && y1 >= (rect[1] + rect[3]) as f32;
    holds.then_some(h.0)
}

/// Whether the opaque untextured triangles of `mesh` (every vertex on the font atlas's white
/// texel with alpha 255: painted over anything, they leave their colour) cover every pixel
/// centre of `rect`, each by more than [`COVER_MARGIN_PX`] inside one triangle (the renderer
/// asks [`cover_key`] first: its bounding-box test answers most meshes without the scanline).
pub fn covers(mesh: &egui::Mesh, rect: PxRect, ppp: f32) -> bool {
    if mesh.texture_id != egui::TextureId::default() || rect[2] == 0 || rect[3] == 0 {
        return false;
    }
    let opaque = |t: &[u32]| {
        t.iter().all(|&i| {
            let v = &mesh.vertices[i as usize];
            v.uv == egui::epaint::WHITE_UV && v.color.a() == 255
        })
    };
    // The edges two opaque triangles share (a fan's inner edges): the rasterizer gives a pixel
    // centre on one to exactly one of the two (its fill rule), so only the others, the cover's
    // outline, need the margin.
    let mut edges_seen: Vec<(u32, u32)> = mesh
        .indices
        .chunks_exact(3)
        .filter(|t| opaque(t))
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(i, j)| (i.min(j), i.max(j)))
        .collect();
    edges_seen.sort_unstable();
    let shared = |i: u32, j: u32| {
        let e = (i.min(j), i.max(j));
        let at = edges_seen.partition_point(|x| *x < e);
        edges_seen.get(at + 1) == Some(&e)
    };
    // Per row of `rect`, the covered runs of pixel columns (first, last), as (row, first, last).
    let mut runs: Vec<(u32, u32, u32)> = Vec::new();
    let (rx0, rx1) = (rect[0] as f32, (rect[0] + rect[2]) as f32);
    for t in mesh.indices.chunks_exact(3) {
        if !opaque(t) {
            continue;
        }
        let v = [t[0], t[1], t[2]].map(|i| &mesh.vertices[i as usize]);
        let p = v.map(|v| (v.pos.x * ppp, v.pos.y * ppp));
        // Counter-clockwise or not, each edge as a half-plane a·x + b·y + c ≥ margin·|edge|
        // with the third vertex inside.
        let mut edges = [(0.0f32, 0.0f32, 0.0f32); 3];
        let mut flat = false;
        for (e, (i, j, k)) in [(0, 1, 2), (1, 2, 0), (2, 0, 1)].into_iter().enumerate() {
            let (a, b) = (p[i].1 - p[j].1, p[j].0 - p[i].0);
            let c = -(a * p[i].0 + b * p[i].1);
            let len = (a * a + b * b).sqrt();
            let side = a * p[k].0 + b * p[k].1 + c;
            if len == 0.0 || side == 0.0 {
                flat = true;
                break;
            }
            let s = side.signum();
            let margin = if shared(t[i], t[j]) {
                -COVER_MARGIN_PX
            } else {
                COVER_MARGIN_PX
            };
            edges[e] = (s * a, s * b, s * c - margin * len);
        }
        if flat {
            continue;
        }
        let y_lo = p.iter().map(|q| q.1).fold(f32::INFINITY, f32::min);
        let y_hi = p.iter().map(|q| q.1).fold(f32::NEG_INFINITY, f32::max);
        let r0 = (y_lo - 0.5 - rect[1] as f32).ceil().max(0.0) as u32;
        let r1 = ((y_hi - 0.5 - rect[1] as f32).floor()).min(rect[3] as f32 - 1.0);
        if r1 < 0.0 {
            continue;
        }
        for row in r0..=r1 as u32 {
            let yc = (rect[1] + row) as f32 + 0.5;
            let (mut lo, mut hi) = (rx0 + 0.5, rx1 - 0.5);
            for &(a, b, c) in &edges {
                // a·x ≥ −(b·y + c)
                let rhs = -(b * yc + c);
                if a > 0.0 {
                    lo = lo.max(rhs / a);
                } else if a < 0.0 {
                    hi = hi.min(rhs / a);
                } else if rhs > 0.0 {
                    hi = f32::NEG_INFINITY;
                }
            }
            // Pixel centres x + 0.5 in [lo, hi].
            let first = (lo - 0.5).ceil();
            let last = (hi - 0.5).floor();
            if last >= first {
                runs.push((row, first as u32, last as u32));
            }
        }
    }
    runs.sort_unstable();
    let mut runs = runs.into_iter().peekable();
    for row in 0..rect[3] {
        let mut next = rect[0];
        while let Some(&(r, first, last)) = runs.peek() {
            if r != row {
                break;
            }
            if first <= next {
                next = next.max(last + 1);
            }
            runs.next();
        }
        if next < rect[0] + rect[2] {
            return false;
        }
    }
    true
}

/// A 64-bit running hash (FxHash's step: rotate, xor, multiply).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct BandHash(pub u64);

impl BandHash {
    /// Mixes `word` in.
    #[inline]
    pub fn mix(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

/// One mesh of a region, as the hashing sees it.
pub struct RegionMesh<'a> {
    /// Its triangles.
    pub mesh: &'a egui::Mesh,
    /// Its clip rectangle in pixels.
    pub clip: PxRect,
    /// Its triangles' pixels ([`triangle_boxes`]).
    pub boxes: &'a [Option<PxRect>],
}

/// The bands of `rect` with the hash of what paints each: `seed` (what lies under the
/// region), then every triangle of `meshes` that may touch the band, in order (its vertices,
/// texture and clip rectangle, as one digest).
pub fn band_hashes<'a>(
    rect: PxRect,
    meshes: impl IntoIterator<Item = &'a RegionMesh<'a>>,
    seed: u64,
) -> Vec<BandHash> {
    let n = rect[3].div_ceil(BAND_PX) as usize;
    let mut bands = vec![BandHash(seed); n];
    for m in meshes {
        let texture = match m.mesh.texture_id {
            egui::TextureId::Managed(k) => k << 1,
            egui::TextureId::User(k) => (k << 1) | 1,
        };
        let mut head = BandHash(texture);
        head.mix((u64::from(m.clip[0]) << 32) | u64::from(m.clip[1]));
        head.mix((u64::from(m.clip[2]) << 32) | u64::from(m.clip[3]));
        for (t, px) in m.mesh.indices.chunks_exact(3).zip(m.boxes) {
            let Some(px) = px.and_then(|px| intersect(px, rect)) else {
                continue;
            };
            let mut digest = head;
            for &i in t {
                let v = &m.mesh.vertices[i as usize];
                digest.mix((u64::from(v.pos.x.to_bits()) << 32) | u64::from(v.pos.y.to_bits()));
                digest.mix((u64::from(v.uv.x.to_bits()) << 32) | u64::from(v.uv.y.to_bits()));
                digest.mix(u64::from(u32::from_le_bytes(v.color.to_array())));
            }
            let b0 = ((px[1] - rect[1]) / BAND_PX) as usize;
            let b1 = ((px[1] + px[3] - 1 - rect[1]) / BAND_PX) as usize;
            for band in &mut bands[b0..=b1.min(n - 1)] {
                band.mix(digest.0);
            }
        }
    }
    bands
}

/// The rows of `rect` to draw again, as rectangles of consecutive bands: those whose hash
/// differs from `previous` (all of them when `previous` is `None` or of another length).
pub fn dirty_spans(rect: PxRect, now: &[BandHash], previous: Option<&[BandHash]>) -> Vec<PxRect> {
    let dirty = |k: usize| previous.is_none_or(|p| p.len() != now.len() || p[k] != now[k]);
    let mut spans: Vec<PxRect> = Vec::new();
    let mut open: Option<Range<usize>> = None;
    let close = |r: Range<usize>, spans: &mut Vec<PxRect>| {
        let y0 = rect[1] + r.start as u32 * BAND_PX;
        let y1 = (rect[1] + r.end as u32 * BAND_PX).min(rect[1] + rect[3]);
        spans.push([rect[0], y0, rect[2], y1 - y0]);
    };
    for k in 0..now.len() {
        match (&mut open, dirty(k)) {
            (Some(r), true) => r.end = k + 1,
            (None, true) => open = Some(k..k + 1),
            (Some(_), false) => close(open.take().unwrap_or_default(), &mut spans),
            (None, false) => {}
        }
    }
    if let Some(r) = open {
        close(r, &mut spans);
    }
    spans
}

/// The cache texture and the copy pipeline.
pub struct CacheTexture {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
    /// The texture (the target's size and format), its view and the copy's bind group.
    texture: Option<(wgpu::Texture, wgpu::TextureView, wgpu::BindGroup, [u32; 2])>,
}

impl CacheTexture {
    /// The copy pipeline for `format` targets.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("region cache"),
            source: wgpu::ShaderSource::Wgsl(WGSL.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("region cache"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    multisampled: false,
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("region cache"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("region cache copy"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_full"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_copy"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            layout,
            pipeline,
            texture: None,
        }
    }

    /// Makes the texture for `size_px` targets of `format` unless it has that size; true
    /// when made (its content undefined: every region must be drawn in full).
    pub fn ensure(
        &mut self,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size_px: [u32; 2],
    ) -> bool {
        if self.texture.as_ref().is_some_and(|t| t.3 == size_px) {
            return false;
        }
        let texture = super::target_texture(
            device,
            "region cache",
            size_px,
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("region cache"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            }],
        });
        self.texture = Some((texture, view, bind_group, size_px));
        true
    }

    /// The texture's view, once made.
    pub fn view(&self) -> Option<&wgpu::TextureView> {
        self.texture.as_ref().map(|t| &t.1)
    }

    /// Copies `rect` of the cache into `target` (of the cache's size and format, a copy
    /// destination) with a transfer, outside any pass.
    pub fn copy_to(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        rect: PxRect,
    ) {
        let Some((texture, ..)) = &self.texture else {
            return;
        };
        let origin = wgpu::Origin3d {
            x: rect[0],
            y: rect[1],
            z: 0,
        };
        encoder.copy_texture_to_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyTextureInfo {
                texture: target,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: rect[2],
                height: rect[3],
                depth_or_array_layers: 1,
            },
        );
    }

    /// Copies `rect` of the cache into `pass` (whose target has the cache's size).
    pub fn copy(&self, pass: &mut wgpu::RenderPass<'_>, rect: PxRect) {
        let Some((_, _, bind_group, _)) = &self.texture else {
            return;
        };
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
        pass.draw(0..3, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_join_consecutive_dirty_bands_and_stop_at_the_rect() {
        let rect = [10, 100, 50, 70]; // 5 bands, the last 6 rows
        let now: Vec<BandHash> = (0..5).map(BandHash).collect();
        let mut old = now.clone();
        old[1] = BandHash(99);
        old[2] = BandHash(98);
        old[4] = BandHash(97);
        assert_eq!(
            dirty_spans(rect, &now, Some(&old)),
            vec![[10, 116, 50, 32], [10, 164, 50, 6]]
        );
        assert_eq!(dirty_spans(rect, &now, Some(&now)), Vec::<PxRect>::new());
        assert_eq!(dirty_spans(rect, &now, None), vec![rect]);
        assert_eq!(dirty_spans(rect, &now, Some(&now[..4])), vec![rect]);
    }

    #[test]
    fn a_triangle_box_holds_the_pixel_centres_it_may_cover() {
        let boxes = |m: &egui::Mesh| {
            let mut out = Vec::new();
            triangle_boxes(m, 1.0, [0, 0, 200, 200], &mut out);
            out
        };
        // On whole pixels: exactly the quad's 20 × 20 pixels (centres 10.5 … 29.5).
        assert_eq!(
            boxes(&quad(10.0, 20.0, 30.0, 40.0, 255)),
            vec![Some([10, 20, 20, 20]); 2]
        );
        // Between two columns' centres (10.5 and 11.5) by more than the snapping: none.
        assert_eq!(boxes(&quad(10.6, 20.0, 11.4, 40.0, 255)), vec![None; 2]);
        // A centre within the snapping margin of an edge counts.
        assert_eq!(
            boxes(&quad(10.45, 20.0, 11.4, 40.0, 255)),
            vec![Some([10, 20, 1, 20]); 2]
        );
        // Half a pixel is scaled: at 2 px per point the quad is 40 × 40 px.
        let mut out = Vec::new();
        triangle_boxes(
            &quad(5.0, 10.0, 25.0, 30.0, 255),
            2.0,
            [0, 0, 200, 200],
            &mut out,
        );
        assert_eq!(out, vec![Some([10, 20, 40, 40]); 2]);
    }

    /// A mesh of the quad (x0, y0)–(x1, y1) as two triangles on its diagonal, in `alpha`.
    fn quad(x0: f32, y0: f32, x1: f32, y1: f32, alpha: u8) -> egui::Mesh {
        let mut m = egui::Mesh::default();
        let c = egui::Color32::from_rgba_premultiplied(alpha, alpha, alpha, alpha);
        for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
            m.colored_vertex(egui::pos2(x, y), c);
        }
        m.add_triangle(0, 1, 2);
        m.add_triangle(0, 2, 3);
        m
    }

    #[test]
    fn a_cover_needs_every_pixel_centre_inside_opaque_triangles() {
        let cases = [
            // Pixel centres of [10, 10, 20, 20] run from 10.5 to 29.5; the diagonal's shared
            // edge passes through many of them and does not count as a gap.
            ((10.0, 10.0, 30.0, 30.0, 255), [10, 10, 20, 20], 1.0, true),
            ((10.0, 10.0, 30.0, 30.0, 255), [12, 12, 10, 10], 1.0, true),
            // One more column: its centres (30.5) lie outside.
            ((10.0, 10.0, 30.0, 30.0, 255), [10, 10, 21, 20], 1.0, false),
            // A centre on the outline (the quad ends at 29.5) is not trusted to the rasterizer.
            ((10.0, 10.0, 29.5, 30.0, 255), [10, 10, 20, 20], 1.0, false),
            // Translucent fills cover nothing.
            ((0.0, 0.0, 64.0, 64.0, 200), [10, 10, 20, 20], 1.0, false),
            // Points times the scale: a 15-point quad at 2 px per point is 30 px.
            ((5.0, 5.0, 15.0, 15.0, 255), [10, 10, 20, 20], 2.0, true),
        ];
        for ((x0, y0, x1, y1, alpha), rect, ppp, expected) in cases {
            let m = quad(x0, y0, x1, y1, alpha);
            assert_eq!(covers(&m, rect, ppp), expected, "{rect:?} at {ppp}");
            // The cheap test never refuses a cover.
            if expected {
                assert!(cover_key(&m, rect, ppp).is_some());
            }
        }
    }

    #[test]
    fn a_rectangle_less_another_is_the_pixels_outside_it() {
        let a = [0, 0, 10, 8];
        for b in [
            [2, 3, 4, 2],
            [0, 0, 4, 4],
            [5, 5, 20, 20],
            [20, 20, 2, 2],
            [0, 0, 10, 8],
        ] {
            let pieces = subtract(a, b);
            for y in 0..8 {
                for x in 0..10 {
                    let inside =
                        |r: &[u32; 4]| x >= r[0] && x < r[0] + r[2] && y >= r[1] && y < r[1] + r[3];
                    let n = pieces.iter().filter(|p| inside(p)).count();
                    assert_eq!(n, usize::from(!inside(&b)), "pixel ({x}, {y}) less {b:?}");
                }
            }
        }
    }

    #[test]
    fn rectangles_intersect_and_contain() {
        assert_eq!(
            intersect([0, 0, 10, 10], [5, 5, 10, 10]),
            Some([5, 5, 5, 5])
        );
        assert_eq!(intersect([0, 0, 10, 10], [10, 0, 5, 5]), None);
        assert!(contains([0, 0, 10, 10], [2, 2, 8, 8]));
        assert!(!contains([0, 0, 10, 10], [2, 2, 9, 8]));
    }
}
