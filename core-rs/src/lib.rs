//! # billow-core
//!
//! Billow's cape-wind model, after Nishitani and Fujishiro's "a system that supports making
//! wind-deformation animations of capes" (see `SPEC.md` in the project's shared folder). A template
//! cape mesh is deformed every frame by moving each vertex along its normal:
//!
//! Y_v(t) = X_v + k_v · m(p_v, t) · n_v
//!
//! where m is a signed field over the cape's material (pattern) space built from **peaks** that
//! **emitters** send across the cloth, the **valleys** between neighbouring peaks in their
//! **power diagram**, and a raised-cosine **profile**; k_v is the vertex's **deformability**, 0 at
//! the pinned shoulders. By default m is also smoothed in time: each vertex's field is averaged
//! over the frames around t ([`temporal`]; the smooth profile averages the nodes of its sampling
//! grid, which the field is linear in), so nothing turns faster than the wave.
//!
//! ```
//! use billow_core::{Animation, Params, Template};
//!
//! let template = Template::default_cape(2000);
//! let mut animation = Animation::new(template, Params::default()).unwrap();
//! animation.step();
//! let positions: &[f32] = animation.positions(); // x, y, z per vertex
//! assert_eq!(positions.len(), 3 * animation.template().vertex_count());
//! ```
//!
//! Modules, from the bottom up: [`rng`] (the seeded generator), [`params`], [`emitter`] (peaks
//! and their streams), [`peak_grid`] (peaks binned by position), [`power_diagram`] (cells and
//! valleys), [`profile`] (the displacement formula), [`smooth`] (the seam-free default profile),
//! [`evaluator`] (the accelerated per-vertex field), [`temporal`] (smoothing in time), [`free_edge`], [`deformability`] (pinning),
//! [`template`] (the cape mesh), [`animation`] (the per-frame pipeline).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod animation;
pub mod body;
pub mod deformability;
pub mod emitter;
pub mod evaluator;
pub mod free_edge;
pub mod params;
pub mod peak_grid;
pub mod power_diagram;
pub mod presets;
pub mod profile;
pub mod rng;
pub mod smooth;
pub mod template;
pub mod temporal;

pub use animation::{Animation, AnimationError};
pub use params::{EmitterParams, Params, ParamsError, ProfileKind, FIELD_CHOICES, FIELD_LIMITS};
pub use power_diagram::PowerDiagram;
pub use profile::Valley;
pub use template::{Template, TemplateError};

use glam::Vec2;

/// A peak: a point of material space where the outward offset is largest (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Peak {
    /// Position in material space (metres).
    pub pos: Vec2,
    /// Offset at the peak (metres, along the normal).
    pub height: f32,
    /// The crest's lateral radius and the peak's weight in the power diagram (metres).
    pub weight: f32,
}

impl Peak {
    /// True when every field is a finite number.
    pub fn is_finite(&self) -> bool {
        self.pos.is_finite() && self.height.is_finite() && self.weight.is_finite()
    }
}

/// The paper profile m(p) by its definition (SPEC §3–§4), by brute force over all peaks: the
/// oracle the accelerated evaluator is tested against.
///
/// No pinning, no free-edge rule, and the unclipped plane. Peaks with a non-finite field are
/// ignored; with no peaks the offset is 0. Ties go to the peak listed first.
///
/// ```
/// use billow_core::{paper_displacement, Peak};
/// use glam::Vec2;
///
/// let peaks = [
///     Peak { pos: Vec2::new(0.0, 0.0), height: 0.05, weight: 0.3 },
///     Peak { pos: Vec2::new(0.4, 0.0), height: 0.03, weight: 0.3 },
/// ];
/// // The peak's height at the peak; the valley's, −(h_i + h_j)/2, at the valley.
/// assert_eq!(paper_displacement(&peaks, Vec2::new(0.0, 0.0)), 0.05);
/// assert!((paper_displacement(&peaks, Vec2::new(0.2, 0.0)) + 0.04).abs() < 1e-6);
/// ```
pub fn paper_displacement(peaks: &[Peak], p: Vec2) -> f32 {
    let mut owner: Option<usize> = None;
    let mut best = f32::INFINITY;
    for (i, peak) in peaks.iter().enumerate() {
        if !peak.is_finite() {
            continue;
        }
        let pw = profile::power(peak, p);
        if owner.is_none() || pw < best {
            best = pw;
            owner = Some(i);
        }
    }
    let Some(i) = owner else { return 0.0 };
    let pi = &peaks[i];
    let d = p - pi.pos;
    if d == Vec2::ZERO {
        return pi.height;
    }
    match profile::exit_neighbour(peaks, i, d) {
        Some(j) => {
            let valley = profile::valley_between(pi, &peaks[j]);
            profile::paper_fan(pi, peaks[j].pos, &valley, d)
        }
        None => profile::paper_free_fan(pi, d),
    }
}
