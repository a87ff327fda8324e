//! # billow-core
//!
//! Billow's cape-wind model, after Nishitani and Fujishiro's "a system that supports making
//! wind-deformation animations of capes" (the model as this project states it is
//! `docs/model.md`). A template cape mesh is deformed every frame by moving each vertex along its
//! normal:
//!
//! Y_v(t) = X_v + k_v · m(p_v, t) · n_v
//!
//! where m is a signed field over the cape's material (pattern) space built from **peaks** that
//! **emitters** send across the cloth, the **valleys** between neighbouring peaks in their
//! **power diagram**, and a raised-cosine **profile**; k_v is the vertex's **deformability**, 0 at
//! the pinned shoulders. By default m is also smoothed in time: each vertex's field is averaged
//! over the frames around t (the smooth profile averages the nodes of its sampling grid, which
//! the field is linear in), so nothing turns faster than the wave.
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
//! The public API is what a user of the model needs: [`Animation`] (with [`check_params`] and its cost budget, [`cost`]),
//! [`Params`] and its limits ([`FIELD_LIMITS`]), [`Template`] (and [`template::pattern`], the
//! default cape's pattern; [`Template::import`] with [`CapeMesh`], [`CapeSettings`] and
//! [`ImportReport`] for a user's own cape, docs/model.md §15), [`body`] (what the cape is kept out of: the mannequin, or an avatar's mesh as [`MeshBody`]),
//! [`skeleton`] (an avatar's joints, clips and skin, and the cape's automatic binding, §20), [`presets`], the types an animation
//! hands out ([`Peak`], [`LivePeak`], [`PowerDiagram`], [`ValleyMark`], [`Rect`]), and the
//! brute-force oracle [`paper_displacement`]. [`internals`] holds a few pieces tests check
//! directly.
//!
//! Modules, from the bottom up (private unless linked): `rng` (the seeded generator), `geometry`
//! (rectangles and polygons), `curves` (the raised cosine, smoothstep), [`params`], `emitter`
//! (emitters and their streams of peaks), `free_edge` (the free-edge rule), `peak_grid` (peaks
//! binned by position), `power_diagram` (cells, bisectors, where valleys lie), `profile` (the
//! field: the paper profile with its cell bins and fan search; the smooth profile with its field
//! model and sampling grid), `temporal` (smoothing in time), `deformability` (pinning), [`body`]
//! (the mannequin's capsules, an avatar's signed distance field, the default cape's fit),
//! [`skeleton`] (an avatar's joints, clips, skin and the cape's automatic binding), [`template`]
//! (the cape mesh), [`animation`] (the per-frame pipeline), [`presets`] (named winds).

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod animation;
pub mod body;
pub mod cost;
pub mod crest_edit;
mod curves;
mod deformability;
mod emitter;
mod fill;
mod free_edge;
mod geometry;
pub mod keys;
pub mod motion;
pub mod params;
mod peak_grid;
mod power_diagram;
pub mod presets;
mod profile;
mod rng;
pub mod skeleton;
pub mod template;
mod temporal;

pub use animation::{check_params, Animation, AnimationError};
pub use body::{Body, BodyError, CapeFit, MeshBody};
pub use cost::{CapeSize, SceneCost};
pub use emitter::LivePeak;
pub use geometry::Rect;
pub use params::{
    EmitterParams, FieldLimit, Params, ParamsError, ProfileKind, FIELD_CHOICES, FIELD_LIMITS,
};
pub use power_diagram::PowerDiagram;
pub use profile::{paper_displacement, Ridge, ValleyMark};
pub use template::{
    CapeMesh, CapeSettings, FreeEdges, ImportReport, ImportedCape, PinSource, Template,
    TemplateError,
};

/// Pieces of the model that tests check directly; nothing here is needed to animate a cape.
pub mod internals {
    pub use crate::power_diagram::power;
    pub use crate::temporal::{kernel, QUANTUM};
}

use glam::Vec2;

/// A peak: a point of material space where the outward offset is largest (docs/model.md §2).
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
