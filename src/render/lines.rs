//! Thick line segments (`shaders/lines.wgsl`): curves, axes, arrows. One instance per segment,
//! expanded in the vertex shader to a quad of a constant pixel width.
//!
//! On the software rasterizer a segment costs mostly per triangle (vertex shading, set-up,
//! binning: ~6 000 instructions a segment in the everything-on frame), not per pixel, and a
//! smooth curve sampled finely has many segments a few pixels long. The upload therefore
//! joins consecutive segments of a chain (one's end the next one's start, the same width and
//! colour) while every point it drops lies within [`JOIN_TOLERANCE_PX`] of the joined
//! segment on the target (projected with the viewport's final transform, so a zoom or a
//! camera change is taken into account), see [`join_chains`]. Runs of opaque segments are
//! drawn without blending (the same pixels; lavapipe then does not read the target: the
//! everything-on frame's rasterizers 30.3 M → 29.0 M instructions).

use glam::{Vec2, Vec3};

use super::draw::{DrawList, LineInstance, ViewportDraw, project_to_px};
use super::region_cache::PxRect;
use super::{BLEND, GrowBuffer, ViewUniforms, draw_in_view, pipeline};

/// WGSL source.
pub const WGSL: &str = include_str!("../../shaders/lines.wgsl");

/// How far from a joined segment a dropped point may lie on the target, px (a fifth of a
/// pixel: the quads' edges move by less than that, a rare pixel centre changes sides).
pub const JOIN_TOLERANCE_PX: f32 = 0.2;

/// Points a joined segment may stand for at most (bounds the work per joined segment).
pub const JOIN_MAX_POINTS: usize = 64;

/// The pass.
pub struct LinePass {
    /// Blended, and for opaque segments not blended (the same pixels: an opaque colour
    /// blended is the colour itself; lavapipe then does not read the target).
    pipeline: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    instances: GrowBuffer,
    /// The segments uploaded (chains joined), all viewports'.
    joined: Vec<LineInstance>,
    /// Consecutive uploaded segments alike in opacity, in order: their instances and whether
    /// opaque; and each viewport's range of them.
    runs: Vec<(std::ops::Range<u32>, bool)>,
    view_runs: Vec<std::ops::Range<usize>>,
    /// Scratch: a chain's points on the target.
    px: Vec<Option<Vec2>>,
}

impl LinePass {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        uniforms: &wgpu::BindGroupLayout,
    ) -> Self {
        let attrs = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x4
        ];
        let mut attrs = attrs;
        // Skip the padding float between `b` and `color`.
        attrs[3].offset = 32;
        let layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &attrs,
        };
        Self {
            pipeline: pipeline(
                device,
                "lines",
                WGSL,
                uniforms,
                layout.clone(),
                format,
                BLEND,
            ),
            opaque: pipeline(device, "opaque lines", WGSL, uniforms, layout, format, None),
            runs: Vec::new(),
            view_runs: Vec::new(),
            instances: GrowBuffer::new(device, "line instances"),
            joined: Vec::new(),
            px: Vec::new(),
        }
    }

    pub(crate) fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, list: &DrawList) {
        self.joined.clear();
        self.runs.clear();
        self.view_runs.clear();
        for v in &list.viewports {
            let start = self.joined.len();
            join_chains(v, &mut self.px, &mut self.joined);
            let first_run = self.runs.len();
            for (k, l) in self.joined.iter().enumerate().skip(start) {
                let (k, opaque) = (k as u32, l.color[3] >= 1.0);
                let own = self.runs.len() > first_run;
                match self.runs.last_mut() {
                    Some((r, o)) if own && *o == opaque => r.end = k + 1,
                    _ => self.runs.push((k..k + 1, opaque)),
                }
            }
            self.view_runs.push(first_run..self.runs.len());
        }
        let data: &[u8] = bytemuck::cast_slice(&self.joined);
        self.instances.upload(device, queue, std::iter::once(data));
    }

    /// Segments uploaded in the last frame (after joining).
    pub fn uploaded(&self) -> usize {
        self.joined.len()
    }

    pub(crate) fn record(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        size: [u32; 2],
        hidden: &[PxRect],
        list: &DrawList,
        uniforms: &wgpu::BindGroup,
    ) {
        pass.set_vertex_buffer(0, self.instances.buffer.slice(..));
        for (i, v) in list.viewports.iter().enumerate() {
            let Some(runs) = self.view_runs.get(i).and_then(|r| self.runs.get(r.clone())) else {
                continue;
            };
            if runs.is_empty() {
                continue;
            }
            pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(i, false)]);
            draw_in_view(pass, &v.rect, size, hidden, |pass| {
                for (r, opaque) in runs {
                    pass.set_pipeline(if *opaque {
                        &self.opaque
                    } else {
                        &self.pipeline
                    });
                    pass.draw(0..6, r.clone());
                }
            });
        }
    }
}

/// Appends `view`'s segments to `out`, each chain's consecutive segments joined while the
/// points dropped lie within [`JOIN_TOLERANCE_PX`] of the joined segment on the target (and
/// at most [`JOIN_MAX_POINTS`] per joined segment); `px` is scratch. A point behind the camera
/// is never dropped.
pub fn join_chains(view: &ViewportDraw, px: &mut Vec<Option<Vec2>>, out: &mut Vec<LineInstance>) {
    let lines = &view.lines;
    let project = |p: [f32; 3]| project_to_px(view, Vec3::from(p)).map(|(x, y)| Vec2::new(x, y));
    let mut i = 0;
    while i < lines.len() {
        // The chain lines[i..j]: each segment starts where the last ended, alike.
        let first = lines[i];
        let mut j = i + 1;
        while j < lines.len()
            && lines[j].a == lines[j - 1].b
            && lines[j].width_px == first.width_px
            && lines[j].color == first.color
        {
            j += 1;
        }
        if j - i == 1 {
            out.push(first);
            i = j;
            continue;
        }
        // Its points: the start of each segment, then the last end.
        px.clear();
        px.extend(lines[i..j].iter().map(|l| project(l.a)));
        px.push(project(lines[j - 1].b));
        let point = |k: usize| {
            if k < j - i {
                lines[i + k].a
            } else {
                lines[j - 1].b
            }
        };
        let n = j - i;
        let mut anchor = 0;
        let mut end = 1;
        while end < n {
            // Try to reach end + 1 from the anchor, dropping anchor+1..=end.
            let next = end + 1;
            let ok = next - anchor <= JOIN_MAX_POINTS
                && match (px[anchor], px[next]) {
                    (Some(a), Some(b)) => px[anchor + 1..next].iter().all(|p| {
                        p.is_some_and(|p| distance_to_segment(p, a, b) <= JOIN_TOLERANCE_PX)
                    }),
                    _ => false,
                };
            if !ok {
                out.push(LineInstance {
                    a: point(anchor),
                    b: point(end),
                    ..first
                });
                anchor = end;
            }
            end = next;
        }
        out.push(LineInstance {
            a: point(anchor),
            b: point(n),
            ..first
        });
        i = j;
    }
}

/// Distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::draw::RectPx;
    use glam::Mat4;

    /// A 400 x 400 px viewport showing [-1, 1]² (1 world unit = 200 px).
    fn view() -> ViewportDraw {
        ViewportDraw::new(RectPx::new(0.0, 0.0, 400.0, 400.0), Mat4::IDENTITY, None)
    }

    fn joined(v: &ViewportDraw) -> Vec<LineInstance> {
        let mut out = Vec::new();
        join_chains(v, &mut Vec::new(), &mut out);
        out
    }

    #[test]
    fn a_straight_chain_becomes_one_segment_and_unlike_segments_stay() {
        let mut v = view();
        v.polyline(
            (0..=20).map(|k| Vec3::new(-0.5 + 0.05 * k as f32, 0.1, 0.0)),
            2.0,
            [1.0; 4],
        );
        assert_eq!(v.lines.len(), 20);
        let out = joined(&v);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].a, [-0.5, 0.1, 0.0]);
        assert!((Vec3::from(out[0].b) - Vec3::new(0.5, 0.1, 0.0)).length() < 1e-6);
        // Another colour or width, or a gap, ends a chain.
        let mut v = view();
        v.line(Vec3::ZERO, Vec3::X * 0.1, 2.0, [1.0; 4]);
        v.line(Vec3::X * 0.1, Vec3::X * 0.2, 2.0, [0.5; 4]);
        v.line(Vec3::X * 0.2, Vec3::X * 0.3, 1.0, [0.5; 4]);
        v.line(Vec3::X * 0.35, Vec3::X * 0.4, 1.0, [0.5; 4]);
        assert_eq!(joined(&v), v.lines);
    }

    #[test]
    fn a_joined_curve_stays_within_the_tolerance_of_every_sampled_point() {
        // A circle of radius 150 px in 720 segments (1.3 px each) and a sine wave.
        let mut v = view();
        let n = 720;
        v.polyline(
            (0..=n).map(|k| {
                let a = k as f32 / n as f32 * std::f32::consts::TAU;
                Vec3::new(0.75 * a.cos(), 0.75 * a.sin(), 0.0)
            }),
            1.5,
            [0.0, 0.0, 1.0, 1.0],
        );
        v.polyline(
            (0..=400).map(|k| {
                let x = -1.0 + k as f32 / 200.0;
                Vec3::new(x, 0.3 * (6.0 * x).sin(), 0.0)
            }),
            1.0,
            [1.0, 0.0, 0.0, 1.0],
        );
        let out = joined(&v);
        assert!(
            out.len() * 4 < v.lines.len(),
            "{} of {}",
            out.len(),
            v.lines.len()
        );
        // Every original point lies within the tolerance of the joined segments of its curve
        // (checked on the target, px), and the joined chains run end to start.
        let px = |p: [f32; 3]| {
            let (x, y) = project_to_px(&v, Vec3::from(p)).expect("in front");
            Vec2::new(x, y)
        };
        for w in out.windows(2) {
            if w[0].color == w[1].color {
                assert_eq!(w[0].b, w[1].a);
            }
        }
        for l in &v.lines {
            for p in [l.a, l.b] {
                let d = out
                    .iter()
                    .filter(|s| s.color == l.color)
                    .map(|s| distance_to_segment(px(p), px(s.a), px(s.b)))
                    .fold(f32::INFINITY, f32::min);
                assert!(d <= JOIN_TOLERANCE_PX + 1e-3, "a point {d} px off");
            }
        }
    }
}
