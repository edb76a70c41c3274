//! The region cache's plan for a frame ([`super`]): which offered regions this frame's egui
//! meshes alone decide, the bands of them to draw again into the cache texture (as
//! [`MeshDraw`]s), the primitives each copy stands for, the triangles drawn directly around the
//! regions copied over the frame's primitives, and the later triangles drawn over a panel
//! copied after the pass. The egui pass ([`crate::render::egui_pass`]) uploads the meshes and
//! records what is planned here; nothing here touches a GPU buffer but the cache texture's
//! size.

use std::ops::Range;

use super::{
    BandHash, CacheTexture, PxRect, RegionMesh, band_hashes, contains, cover_key, covers,
    dirty_spans, intersect, subtract_all, triangle_boxes, trim, union,
};

/// Per primitive of the frame: its scissor (pixels; `None` when empty) and its mesh's index in
/// the upload (`None` for a callback).
pub type Slot = (Option<PxRect>, Option<usize>);

/// Where the frame's meshes lie in the egui pass's upload.
pub struct MeshSlots<'a> {
    /// Per primitive: its [`Slot`].
    pub slots: &'a [Slot],
    /// Per mesh of the upload: its first vertex in the vertex buffer.
    pub vertex_bases: &'a [i32],
    /// The first vertex of the clear-colour quad (after the meshes' vertices).
    pub fill_base: i32,
}

/// The plan of one frame, kept for the next (its bands' hashes) and read by the egui pass.
#[derive(Default)]
pub struct Plan {
    /// Last frame's band hashes per region.
    bands: Vec<(PxRect, Vec<BandHash>)>,
    /// This frame's regions taken from the cache (rectangle and primitives replaced).
    pub cached: Vec<Cached>,
    /// The draws that bring the cache up to date, and their indices.
    pub cache_draws: Vec<MeshDraw>,
    /// Indices of [`Self::cache_draws`].
    pub cache_index_data: Vec<u32>,
    /// Per primitive: its triangles drawn directly when it reaches a region copied over the
    /// frame's primitives (ranges of `direct_draws`, indices in `direct_index_data`).
    pub direct: Vec<Option<Range<usize>>>,
    /// The direct draws.
    pub direct_draws: Vec<MeshDraw>,
    /// Indices of [`Self::direct_draws`].
    pub direct_index_data: Vec<u32>,
    /// The triangles of later meshes that reach a panel copied after the pass, drawn over
    /// the copy in a pass of their own (a panel's separator line, a menu over it).
    pub late_draws: Vec<MeshDraw>,
    /// Indices of [`Self::late_draws`].
    pub late_index_data: Vec<u32>,
    /// The copies are transfers after the frame's pass (every cached region's).
    pub transfer: bool,
    /// Rows of the cached regions drawn again.
    rows_drawn: u32,
    /// Every triangle's pixels this frame (see [`triangle_boxes`]), and each primitive's
    /// range of them.
    boxes: Vec<Option<PxRect>>,
    box_ranges: Vec<Range<usize>>,
    /// [`covers`]' recent answers by [`cover_key`] (the window's look, its rectangle).
    cover_memo: std::cell::RefCell<Vec<(u64, bool)>>,
}

/// A region taken from the cache this frame: its rectangle, the primitives whose pixels in it
/// the copy stands for, and whether those primitives cover it (a window: the copy comes after
/// the frame's last primitive) or it lies on the clear colour (a panel: the copy replaces the
/// primitives).
pub struct Cached {
    /// The region, pixels.
    pub rect: PxRect,
    /// The primitives the copy stands for.
    pub range: Range<usize>,
    /// A window's inside (copied after the last primitive), not a panel (copied in place
    /// of its meshes).
    pub cover: bool,
}

/// A draw of egui's triangles (into the cache texture, around the copied regions, over a
/// copied panel): the triangles `indices` (of its list's index buffer) of mesh `mesh` (its
/// index in the upload; `None`: the clear-colour quad), clipped to `scissor`, by the
/// pipeline `paint`.
pub struct MeshDraw {
    /// The mesh's index in the upload (`None`: the clear-colour quad).
    pub mesh: Option<usize>,
    /// Its texture.
    pub texture: egui::TextureId,
    /// Its first vertex in the vertex buffer.
    pub base_vertex: i32,
    /// The clip, pixels.
    pub scissor: PxRect,
    /// The pipeline.
    pub paint: Paint,
    /// Its range in the draw list's index buffer.
    pub indices: Range<u32>,
}

/// What the region cache did in a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Regions copied from the cache.
    pub regions: usize,
    /// Those of them covered by a window's fill.
    pub covered: usize,
    /// Their rows.
    pub rows: u32,
    /// The rows drawn again.
    pub rows_drawn: u32,
    /// Triangles drawn into the cache.
    pub triangles_drawn: usize,
    /// Draw calls into the cache.
    pub cache_draws: usize,
    /// Draw calls around the regions copied over the frame's primitives.
    pub direct_draws: usize,
    /// Regions copied by a transfer after the frame's pass.
    pub transfers: usize,
    /// Draw calls over those copies (later triangles reaching a panel).
    pub late_draws: usize,
}

/// What a frame's cached regions need: the rectangles offered (pixels), the scene's viewport
/// rectangles (no region may meet one), the clear colour under them and whether egui's
/// textures changed this frame.
pub struct CacheInput<'a> {
    /// Rectangles offered that egui alone paints over the clear colour (panels), pixels.
    pub regions: &'a [PxRect],
    /// Rectangles offered that a mesh paints over opaquely (the inside of windows), pixels.
    pub covered: &'a [PxRect],
    /// Where the scene draws, pixels.
    pub scene: &'a [PxRect],
    /// The target's clear colour.
    pub clear: [f32; 4],
    /// egui replaced or freed a texture this frame (every band is drawn again).
    pub textures_changed: bool,
    /// The font atlas (whose white texel the clear-colour quad uses) is uploaded.
    pub atlas_ready: bool,
    /// The target is a copy destination: the copies are transfers after the frame's pass
    /// (row copies, instead of a fragment shader's pass over every pixel).
    pub transfer: bool,
}

impl Plan {
    /// Plans this frame's cached regions: for each region `input` offers whose pixels depend
    /// on its meshes alone (see `region_range` and `cover_range`), the bands
    /// to draw again into the cache (the clear colour where needed, then the triangles that
    /// touch them, into `cache_draws`), the primitives the frame replaces by the copy, and the
    /// triangles drawn directly around a covered region.
    #[allow(clippy::too_many_arguments)]
    pub fn plan(
        &mut self,
        cache: &mut CacheTexture,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size_px: [u32; 2],
        ppp: f32,
        primitives: &[egui::ClippedPrimitive],
        frame: &MeshSlots<'_>,
        input: &CacheInput<'_>,
    ) {
        let (slots, fill_base) = (frame.slots, frame.fill_base);
        self.cached.clear();
        self.cache_draws.clear();
        self.cache_index_data.clear();
        self.direct.clear();
        self.direct_draws.clear();
        self.direct_index_data.clear();
        self.late_draws.clear();
        self.late_index_data.clear();
        self.rows_drawn = 0;
        self.transfer = input.transfer;
        let offered = input.regions.len() + input.covered.len();
        if format.is_srgb() || offered == 0 || !input.atlas_ready {
            self.bands.clear();
            return;
        }
        let fresh = cache.ensure(device, format, size_px);
        let mut seed = BandHash(0x2545_f491_4f6c_dd1d);
        for c in input.clear {
            seed.mix(u64::from(c.to_bits()));
        }
        seed.mix(u64::from(ppp.to_bits()));
        seed.mix((u64::from(size_px[0]) << 32) | u64::from(size_px[1]));
        let mesh_of = |i: usize| match &primitives[i].primitive {
            egui::epaint::Primitive::Mesh(m) => Some(m),
            egui::epaint::Primitive::Callback(_) => None,
        };
        let vertex_base = |k: usize| frame.vertex_bases[k];
        // Every triangle's pixels, once.
        self.boxes.clear();
        self.box_ranges.clear();
        for (p, (clip, _)) in primitives.iter().zip(slots) {
            let start = self.boxes.len();
            if let (egui::epaint::Primitive::Mesh(mesh), Some(clip)) = (&p.primitive, clip) {
                triangle_boxes(mesh, ppp, *clip, &mut self.boxes);
            }
            self.box_ranges.push(start..self.boxes.len());
        }
        let offers = input
            .regions
            .iter()
            .map(|r| (*r, false))
            .chain(input.covered.iter().map(|r| (*r, true)));
        let mut bands = Vec::with_capacity(offered);
        for (rect, cover) in offers {
            let found = if cover {
                self.cover_range(rect, primitives, slots, ppp)
                    .map(|r| (rect, r))
            } else {
                self.region_range(rect, primitives, slots, input)
            };
            let Some((rect, range)) = found else {
                continue;
            };
            if self
                .cached
                .iter()
                .any(|c| intersect(c.rect, rect).is_some())
            {
                continue;
            }
            let meshes: Vec<(usize, RegionMesh<'_>)> = range
                .clone()
                .filter_map(|i| {
                    let (Some(clip), Some(k)) = slots[i] else {
                        return None;
                    };
                    Some((
                        k,
                        RegionMesh {
                            mesh: mesh_of(i)?,
                            clip,
                            boxes: &self.boxes[self.box_ranges[i].clone()],
                        },
                    ))
                })
                .collect();
            let now = band_hashes(
                rect,
                meshes.iter().map(|(_, m)| m),
                seed.0 ^ u64::from(cover),
            );
            let previous = if fresh || input.textures_changed {
                None
            } else {
                self.bands
                    .iter()
                    .find(|(r, _)| *r == rect)
                    .map(|(_, b)| b.as_slice())
            };
            for span in dirty_spans(rect, &now, previous) {
                self.rows_drawn += span[3];
                if !cover {
                    let at = self.cache_index_data.len() as u32;
                    self.cache_index_data.extend([0, 1, 2, 0, 2, 3]);
                    self.cache_draws.push(MeshDraw {
                        mesh: None,
                        texture: egui::TextureId::default(),
                        base_vertex: fill_base,
                        scissor: span,
                        paint: Paint::Opaque,
                        indices: at..at + 6,
                    });
                }
                for (k, m) in &meshes {
                    let Some(clip) = intersect(m.clip, span) else {
                        continue;
                    };
                    push_clipped(
                        &mut self.cache_draws,
                        &mut self.cache_index_data,
                        (*k, m.mesh, vertex_base(*k), clip),
                        m.boxes,
                    );
                }
            }
            bands.push((rect, now));
            if input.transfer && !cover {
                // Later meshes' triangles over the panel, in order, over the copy.
                for (j, slot) in slots.iter().enumerate().skip(range.end) {
                    let (Some(clip), Some(k), Some(mesh)) = (slot.0, slot.1, mesh_of(j)) else {
                        continue;
                    };
                    let Some(clip) = intersect(clip, rect) else {
                        continue;
                    };
                    push_clipped(
                        &mut self.late_draws,
                        &mut self.late_index_data,
                        (k, mesh, vertex_base(k), clip),
                        &self.boxes[self.box_ranges[j].clone()],
                    );
                }
            }
            self.cached.push(Cached { rect, range, cover });
        }
        self.bands = bands;
        // A mesh that reaches a region copied over the frame's primitives (a covered one,
        // whose copy comes after the last primitive, or one copied after the pass) is drawn
        // directly, clipped to the parts of its clip rectangle outside every such region (one
        // piece after another, so that each pixel still sees its triangles in order); inside,
        // the copies give the pixels. This holds for a covered region's own meshes (the
        // window's frame and content reaching outside its inside) and for the meshes before
        // them (the window's shadow, the views' labels under it). Like the cache's, these
        // draws take the general pipeline (the same pixels, see [`Paint`]): few pixels each,
        // and lavapipe's cost per draw call is what counts (the everything-on frame: 75 draws
        // here with a run per pipeline, 22 this way).
        self.direct.resize(primitives.len(), None);
        for (i, slot) in slots.iter().enumerate().take(primitives.len()) {
            let (Some(clip), Some(k)) = *slot else {
                continue;
            };
            let Some(mesh) = mesh_of(i) else {
                continue;
            };
            if self.cached.iter().any(|c| !c.cover && c.range.contains(&i)) {
                // A panel's mesh: the copy stands for it.
                continue;
            }
            let over: Vec<PxRect> = self
                .cached
                .iter()
                .filter(|c| (c.cover || self.transfer) && intersect(c.rect, clip).is_some())
                .map(|c| c.rect)
                .collect();
            if over.is_empty() {
                continue;
            }
            let first = self.direct_draws.len();
            let boxes = &self.boxes[self.box_ranges[i].clone()];
            // The pixels of these regions that the mesh's triangles reaching out of them would
            // draw in vain.
            let hidden_px: u64 = boxes
                .iter()
                .flatten()
                .filter(|b| !over.iter().any(|r| contains(*r, **b)))
                .flat_map(|b| over.iter().filter_map(|r| intersect(*b, *r)))
                .map(|r| u64::from(r[2]) * u64::from(r[3]))
                .sum();
            if hidden_px <= PIECES_MIN_PX {
                // One draw in the mesh's own clip rectangle, less the triangles inside a
                // region (the copy overwrites whatever the others draw there).
                push_outside(
                    &mut self.direct_draws,
                    &mut self.direct_index_data,
                    (k, mesh, vertex_base(k), clip),
                    boxes,
                    &over,
                );
            } else {
                // Pieces of the clip rectangle where the mesh's triangles lie (a window's
                // frame: the ring around its inside, not strips across the screen).
                let Some(area) = boxes.iter().flatten().copied().reduce(union) else {
                    continue;
                };
                let Some(near) = intersect(clip, area) else {
                    continue;
                };
                for piece in subtract_all(near, &over) {
                    push_clipped(
                        &mut self.direct_draws,
                        &mut self.direct_index_data,
                        (k, mesh, vertex_base(k), piece),
                        boxes,
                    );
                }
            }
            self.direct[i] = Some(first..self.direct_draws.len());
        }
    }

    /// The meshes that decide every pixel of `rect` (a window's inside): from the first mesh
    /// whose opaque untextured triangles cover `rect` to the frame's last (whatever lies under
    /// `rect` before that mesh is painted over; later meshes are part of what the region
    /// shows). `None` when no mesh covers it.
    fn cover_range(
        &self,
        rect: PxRect,
        primitives: &[egui::ClippedPrimitive],
        slots: &[Slot],
        ppp: f32,
    ) -> Option<Range<usize>> {
        let a = primitives.iter().zip(slots).position(|(p, (clip, _))| {
            let egui::epaint::Primitive::Mesh(mesh) = &p.primitive else {
                return false;
            };
            if !clip.is_some_and(|c| contains(c, rect)) {
                return false;
            }
            // The scanline test once per window and look: the answer is kept by digest.
            let Some(key) = cover_key(mesh, rect, ppp) else {
                return false;
            };
            let mut memo = self.cover_memo.borrow_mut();
            if let Some((_, yes)) = memo.iter().find(|(k, _)| *k == key) {
                return *yes;
            }
            let yes = covers(mesh, rect, ppp);
            if memo.len() >= 16 {
                memo.remove(0);
            }
            memo.push((key, yes));
            yes
        })?;
        Some(a..primitives.len())
    }

    /// The part of `rect` that only its own meshes paint, and those meshes: `rect` less the
    /// rows or columns at its edges that a triangle of an earlier mesh reaches (a panel's
    /// separator line; see [`trim`]), and the first run of consecutive meshes clipped inside
    /// that (the trimming stops at the first mesh clipped inside the rectangle trimmed so far,
    /// so every earlier mesh was checked against the final one). `None` when a scene viewport
    /// meets `rect`, when an earlier triangle reaches its middle, or when no mesh lies inside.
    fn region_range(
        &self,
        rect: PxRect,
        primitives: &[egui::ClippedPrimitive],
        slots: &[Slot],
        input: &CacheInput<'_>,
    ) -> Option<(PxRect, Range<usize>)> {
        if input.scene.iter().any(|v| intersect(*v, rect).is_some()) {
            return None;
        }
        let mut rect = rect;
        // Each earlier mesh's triangles, trimmed away edge by edge; one in the middle refuses.
        for ((p, (clip, _)), boxes) in primitives.iter().zip(slots).zip(&self.box_ranges) {
            let (egui::epaint::Primitive::Mesh(_), Some(clip)) = (&p.primitive, clip) else {
                continue;
            };
            if contains(rect, *clip) {
                // The region's own meshes start here.
                break;
            }
            if intersect(*clip, rect).is_none() {
                continue;
            }
            for px in &self.boxes[boxes.clone()] {
                let Some(px) = px.and_then(|px| intersect(px, rect)) else {
                    continue;
                };
                rect = trim(rect, px)?;
            }
        }
        let inside = |(clip, slot): &Slot| slot.is_some() && clip.is_none_or(|c| contains(rect, c));
        let a = slots
            .iter()
            .position(|s| s.1.is_some() && s.0.is_some_and(|c| contains(rect, c)))?;
        let b = a + slots[a..].iter().take_while(|s| inside(s)).count();
        Some((rect, a..b))
    }

    /// The rectangles whose pixels the cache's copies give after every primitive of the
    /// frame (the scene need not draw there).
    pub fn overwritten(&self) -> Vec<PxRect> {
        self.cached
            .iter()
            .filter(|c| c.cover || self.transfer)
            .map(|c| c.rect)
            .collect()
    }

    /// What the region cache did in the last plan.
    pub fn stats(&self) -> CacheStats {
        CacheStats {
            regions: self.cached.len(),
            covered: self.cached.iter().filter(|c| c.cover).count(),
            rows_drawn: self.rows_drawn,
            cache_draws: self.cache_draws.len(),
            direct_draws: self.direct_draws.len(),
            transfers: if self.transfer { self.cached.len() } else { 0 },
            late_draws: self.late_draws.len(),
            rows: self.cached.iter().map(|c| c.rect[3]).sum(),
            triangles_drawn: self
                .cache_draws
                .iter()
                .filter(|d| d.mesh.is_some())
                .map(|d| d.indices.len() / 3)
                .sum(),
        }
    }
}

/// Appends triangle `t` of `mesh` (upload index `k`, first vertex `base_vertex`, clipped to
/// `scissor`) painted by `paint` to `draws` and its indices to `data`, extending the last
/// draw when it is the same mesh, clip and pipeline.
pub fn push_triangle(
    draws: &mut Vec<MeshDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    t: usize,
    paint: Paint,
) {
    let at = data.len() as u32;
    data.extend_from_slice(&mesh.indices[3 * t..3 * t + 3]);
    match draws.last_mut() {
        Some(d)
            if d.mesh == Some(k)
                && d.scissor == scissor
                && d.paint == paint
                && d.indices.end == at =>
        {
            d.indices.end = at + 3;
        }
        _ => draws.push(MeshDraw {
            mesh: Some(k),
            texture: mesh.texture_id,
            base_vertex,
            scissor,
            paint,
            indices: at..at + 3,
        }),
    }
}

/// Appends every triangle of `mesh` (as in [`push_triangle`]) whose pixels `boxes` meet its
/// `scissor`, in order, painted by the general pipeline.
pub fn push_clipped(
    draws: &mut Vec<MeshDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    boxes: &[Option<PxRect>],
) {
    for (t, px) in boxes.iter().enumerate() {
        if px.is_some_and(|px| intersect(px, scissor).is_some()) {
            push_triangle(
                draws,
                data,
                (k, mesh, base_vertex, scissor),
                t,
                Paint::Textured,
            );
        }
    }
}

/// Appends to `draws` (one draw, unless [`push_triangle`] splits it) the triangles of `mesh`
/// that may touch `scissor` and lie in none of the rectangles `inside` (see [`push_clipped`]).
pub fn push_outside(
    draws: &mut Vec<MeshDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    boxes: &[Option<PxRect>],
    inside: &[PxRect],
) {
    for (t, px) in boxes.iter().enumerate() {
        let Some(px) = px.filter(|px| intersect(*px, scissor).is_some()) else {
            continue;
        };
        if inside.iter().any(|r| contains(*r, px)) {
            continue;
        }
        push_triangle(
            draws,
            data,
            (k, mesh, base_vertex, scissor),
            t,
            Paint::Textured,
        );
    }
}

/// How a run of egui's triangles is painted, from the most general: each pipeline paints the
/// triangles of the later kinds the same as its own, so a run may always be drawn as a more
/// general one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Paint {
    /// Colour × texture sample, blended (egui-wgpu's own arithmetic).
    Textured = 0,
    /// Every vertex on the font atlas's white texel, where the sample is exactly 1 (the
    /// atlas's top-left texel is white and the sampler clamps): the colour alone, blended.
    Solid = 1,
    /// Solid and every vertex opaque (alpha 255: blended over anything, the colour itself):
    /// the colour alone, not blended (lavapipe does not read the target).
    Opaque = 2,
}

/// The pixels a mesh drawn directly may draw in vain inside the regions copied over it and
/// still be drawn whole (one draw in its clip rectangle, less its triangles inside a region);
/// above it the mesh is drawn piece by piece around the regions. lavapipe's cost per draw
/// (each piece runs the vertex shader and the set-up again) is a few thousand pixels' worth: a
/// window's fill (~230 000 px under its cached inside) goes in pieces, the views' labels
/// around the cached legends (a few hundred px of triangles crossing a box's edge) whole.
const PIECES_MIN_PX: u64 = 16_384;
