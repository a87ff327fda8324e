//! The bodies of billow-core's fuzz targets, one function per target taking the fuzzer's bytes.
//!
//! libFuzzer calls them from `fuzz_targets/` (`cargo +nightly fuzz run TARGET`); the stable
//! runner (`tests/short_budget.rs`) calls them over a fixed number of seeded pseudo-random
//! inputs. Each asserts what must hold for any input: no panic, errors that name a field and
//! whose text starts with it, and for every frame an animation shows: no NaN or infinity in
//! positions, normals or offsets, and every offset within [`offset_bound`].
//!
//! Structured inputs are drawn from the bytes with `arbitrary`'s [`Unstructured`]: parameters
//! field by field over the whole of `FIELD_LIMITS` (each end, or anywhere between), meshes with
//! any float bits and indices in and out of range.

#![forbid(unsafe_code)]

use arbitrary::{Result, Unstructured};
use billow_core::cost::SceneCost;
use billow_core::crest_edit::CrestEdit;
use billow_core::internals::QUANTUM;
use billow_core::keys::{Ease, Key, Track, KEYABLE_FIELDS};
use billow_core::params::{EmitterParams, FieldLimit, ProfileKind, MAX_EMITTERS};
use billow_core::template::NoAvatar;
use billow_core::{
    check_params, Animation, CapeMesh, CapeSettings, CapeSize, Params, ParamsError, Template,
    FIELD_LIMITS,
};
use std::sync::OnceLock;

/// The most operations (in the cost budget's unit) a seek of a fuzzed scene may cost before the
/// target animates it: a millisecond or so, so that a run reaches millions of inputs. Costlier
/// scenes are still checked (`check_params`, the cost estimate); the budget itself, which
/// refuses them for users, is tested in `core-rs/tests/cost_budget.rs`.
pub const FUZZ_SEEK_COST: u64 = 300_000;

/// The default cape at a few small sizes, built once per process.
fn small_cape(which: u8) -> &'static Template {
    static CAPES: OnceLock<[Template; 3]> = OnceLock::new();
    let capes = CAPES.get_or_init(|| [100, 300, 900].map(Template::default_cape));
    &capes[which as usize % capes.len()]
}

/// The largest offset (metres, either sign) a frame may show under `params`, from the model:
/// a peak's height is drawn within its emitter's `height` range or a range its keys give (at most
/// `h` in size), its life is at most 1 and its flutter multiplies it by at most 1 + `flutter` (or
/// the largest flutter keyed), and the crest edits of its emitter add at most the sum of theirs; the free-edge rule
/// multiplies a peak's height by at most 1 + `freeEdgeStrength`, and a valley made from such
/// peaks by that once more (docs/model.md §6); both profiles give each point a value between the
/// heights of the peaks and valleys around it, smoothing in time averages with positive weights
/// after rounding to the filter's quantum, and deformability times response is at most 1. The
/// smooth profile then reads its grid's nodes by Catmull-Rom bicubics, whose weights' absolute
/// values sum to at most 1.25 along each axis (at t = ½: 1/16 + 9/16 + 9/16 + 1/16), so a vertex
/// may overshoot its nodes by up to 1.25² (found by `animation_ops`).
pub fn offset_bound(params: &Params) -> f32 {
    // The largest size of a number the keys of `field` give it.
    let keyed = |field: &str| {
        params
            .tracks
            .iter()
            .filter(|t| t.field == field)
            .flat_map(|t| t.keys.iter().flat_map(|k| k.value.iter()))
            .fold(0.0f32, |m, v| m.max(v.abs()))
    };
    let h = params
        .emitters
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let height = e.height[0]
                .abs()
                .max(e.height[1].abs())
                .max(keyed(&format!("emitters[{i}].height")));
            // A crest edit adds its height (times the peak's life, at most 1).
            let edited = params
                .crest_edits
                .iter()
                .filter(|c| c.emitter as usize == i)
                .map(|c| c.height.abs())
                .sum::<f32>();
            (height, edited)
        })
        .fold((0.0f32, 0.0f32), |(a, b), (h, d)| (a.max(h), b.max(d)));
    let flutter = keyed("flutter").max(params.flutter);
    let gain = 1.0 + params.free_edge_strength;
    let reading = match params.profile {
        ProfileKind::Paper => 1.0,
        ProfileKind::Smooth => 1.25 * 1.25,
    };
    // A relative 10⁻⁵ for the f32 products on the way.
    (h.0 * (1.0 + flutter) + h.1) * gain * gain * reading * (1.0 + 1e-5) + 2.0 * QUANTUM as f32
}

/// What every error must be: a field to blame (only JSON that is no parameters object blames
/// none) and a message that starts with it.
fn check_params_error(e: &ParamsError) {
    let head = format!("{}: ", e.field().unwrap_or("parameters"));
    assert!(e.to_string().starts_with(&head), "{e:?} → {e}");
    if !matches!(e, ParamsError::Json { .. }) {
        assert!(e.field().is_some_and(|f| !f.is_empty()), "{e:?}");
    }
}

/// The frame an animation shows: finite everywhere, offsets within the bound.
fn check_frame(animation: &Animation) {
    let bound = offset_bound(animation.params());
    for (name, values) in [
        ("positions", animation.positions()),
        ("normals", animation.normals()),
    ] {
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            panic!("{name}[{i}] = {} at frame {}", values[i], animation.frame());
        }
    }
    for (v, &o) in animation.offsets().iter().enumerate() {
        assert!(
            o.is_finite() && o.abs() <= bound,
            "offset of vertex {v} is {o} at frame {}, bound {bound}: {:?}",
            animation.frame(),
            animation.params()
        );
    }
    if let Some(p) = animation.peaks().iter().find(|p| !p.is_finite()) {
        panic!(
            "peak {p:?} (live {:?}) at frame {} on a pattern {:?}: {:?}",
            animation.live_peaks(),
            animation.frame(),
            animation.template().bounds(),
            animation.params()
        );
    }
}

/// An animation of `template` under `params`, when they pass the core's checks (which must then
/// be all `Animation::new` asks, with the clip checked against the body's rig: the mannequin's
/// where the template hangs on it, none otherwise) and are cheap enough to fuzz.
fn animate(template: &Template, params: Params) -> Option<Animation> {
    let cape = CapeSize::Fixed(template.vertex_count());
    if let Err(e) = check_params(&params, template.bounds(), cape) {
        check_params_error(&e);
        return None;
    }
    let clip_known = if template.hangs_on_avatar() {
        billow_core::motion::check_mannequin_clip(&params).is_ok()
    } else {
        params.clip.is_empty()
    };
    if !clip_known {
        let refused = Animation::new(template.clone(), params)
            .expect_err("Animation::new accepted a clip its body's rig does not have");
        let billow_core::AnimationError::Params(e) = refused;
        assert_eq!(e.field(), Some("clip"), "{e}");
        return None;
    }
    if SceneCost::of(&params, template.bounds(), cape).seek > FUZZ_SEEK_COST {
        return None;
    }
    let animation = Animation::new(template.clone(), params)
        .unwrap_or_else(|e| panic!("check_params accepted what Animation::new refused: {e}"));
    check_frame(&animation);
    Some(animation)
}

/// Target `params_json`: any text read as parameters; what is read writes back to the same
/// parameters, is checked on the default cape (never built at the resolution asked) and, when
/// accepted and cheap, animated for a frame on a small one.
pub fn params_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let params = match Params::from_json(text) {
        Ok(params) => params,
        Err(e) => return check_params_error(&e),
    };
    let again = Params::from_json(&params.to_json()).expect("written parameters read back");
    assert_eq!(again, params, "the JSON round trip changed the parameters");
    let template = small_cape(data.len() as u8);
    if let Err(e) = check_params(&params, template.bounds(), CapeSize::Default) {
        check_params_error(&e);
    }
    if let Some(mut animation) = animate(template, params) {
        animation.step();
        check_frame(&animation);
    }
}

/// One value of `limit`'s field: either end, or anywhere between (whole for whole fields).
fn value_in(u: &mut Unstructured, limit: &FieldLimit) -> Result<f64> {
    let value = match u.int_in_range(0u8..=5)? {
        0 => limit.min,
        1 => limit.max,
        _ => {
            let t = u.int_in_range(0u32..=u32::MAX)? as f64 / u32::MAX as f64;
            limit.min + (limit.max - limit.min) * t
        }
    };
    Ok(if limit.integer { value.round() } else { value })
}

fn limit(path: &str) -> &'static FieldLimit {
    FIELD_LIMITS
        .iter()
        .find(|l| l.path == path)
        .expect("a field of FIELD_LIMITS")
}

fn real(u: &mut Unstructured, path: &str) -> Result<f32> {
    Ok(value_in(u, limit(path))? as f32)
}

fn pair(u: &mut Unstructured, path: &str) -> Result<[f32; 2]> {
    let (a, b) = (real(u, path)?, real(u, path)?);
    Ok([a.min(b), a.max(b)])
}

/// Parameters drawn field by field over the whole of `FIELD_LIMITS` (they may still be refused:
/// a zero direction, a one-frame loop, too many peaks, too costly).
pub fn arbitrary_params(u: &mut Unstructured) -> Result<Params> {
    let count = u.int_in_range(1..=MAX_EMITTERS)?;
    let mut emitters = Vec::with_capacity(count);
    for _ in 0..count {
        emitters.push(EmitterParams {
            origin: [real(u, "emitters[].origin")?, real(u, "emitters[].origin")?],
            direction: [
                real(u, "emitters[].direction")?,
                real(u, "emitters[].direction")?,
            ],
            speed: real(u, "emitters[].speed")?,
            spacing: real(u, "emitters[].spacing")?,
            height: pair(u, "emitters[].height")?,
            weight: pair(u, "emitters[].weight")?,
            jitter: real(u, "emitters[].jitter")?,
            ridge: real(u, "emitters[].ridge")?,
        });
    }
    let whole =
        |u: &mut Unstructured, path: &str| -> Result<u32> { Ok(value_in(u, limit(path))? as u32) };
    Ok(Params {
        seed: whole(u, "seed")?,
        emitters,
        pin_radius: real(u, "pinRadius")?,
        free_edge_distance: real(u, "freeEdgeDistance")?,
        free_edge_strength: real(u, "freeEdgeStrength")?,
        frame_rate: real(u, "frameRate")?,
        preroll_frames: whole(u, "prerollFrames")?,
        profile: if u.arbitrary()? {
            ProfileKind::Paper
        } else {
            ProfileKind::Smooth
        },
        resolution: whole(u, "resolution")?,
        gust_strength: real(u, "gustStrength")?,
        gust_period: real(u, "gustPeriod")?,
        wander: real(u, "wander")?,
        grow_in: real(u, "growIn")?,
        decay: real(u, "decay")?,
        flutter: real(u, "flutter")?,
        flutter_period: real(u, "flutterPeriod")?,
        loop_frames: whole(u, "loopFrames")?,
        collision: u.arbitrary()?,
        time_smoothing: real(u, "timeSmoothing")?,
        fill: real(u, "fill")?,
        tracks: arbitrary_tracks(u, count)?,
        crest_edits: arbitrary_crest_edits(u, count)?,
        // Drawn last, so the fields above read the bytes they read before these existed. The
        // mannequin's walk, no clip, or one it does not have (refused naming the field).
        clip: match u.int_in_range(0u8..=3)? {
            0 | 1 => String::new(),
            2 => "Walk".into(),
            _ => "Run".into(),
        },
        motion_response: real(u, "motionResponse")?,
    })
}

/// Up to two crest edits, of peaks that may or may not exist, with moves and changes a little
/// past their limits at times.
fn arbitrary_crest_edits(u: &mut Unstructured, emitters: usize) -> Result<Vec<CrestEdit>> {
    let mut edits = Vec::new();
    for _ in 0..u.int_in_range(0u8..=2)? {
        let within = |u: &mut Unstructured, limit: f32| -> Result<f32> {
            Ok(match u.int_in_range(0u8..=9)? {
                0 => f32::from_bits(u.arbitrary()?),
                _ => (u.int_in_range(-1100i32..=1100)? as f32 / 1000.0) * limit,
            })
        };
        edits.push(CrestEdit {
            emitter: u.int_in_range(0..=emitters as u32)?,
            peak: u.int_in_range(-20i64..=400)?,
            frame: u.int_in_range(0u32..=600)?,
            blend: u.int_in_range(0u32..=60)?,
            offset: [within(u, 2.0)?, within(u, 2.0)?],
            height: within(u, 0.5)?,
            weight: within(u, 3.0)?,
        });
    }
    Ok(edits)
}

/// Up to three keyframe tracks, usually of fields that exist, with up to five keys at frames that
/// mostly increase and values over their fields' limits (sometimes a key the rules refuse: a
/// field of an emitter that does not exist, frames out of order, past a loop's end).
fn arbitrary_tracks(u: &mut Unstructured, emitters: usize) -> Result<Vec<Track>> {
    let mut tracks = Vec::new();
    for _ in 0..u.int_in_range(0u8..=3)? {
        let field = *u.choose(KEYABLE_FIELDS)?;
        let (name, path) = match field.strip_prefix("emitters[].") {
            Some(name) => {
                let e = u.int_in_range(0..=emitters)?;
                (format!("emitters[{e}].{name}"), field)
            }
            None => (field.to_string(), field),
        };
        let mut keys = Vec::new();
        let mut frame = u.int_in_range(0u32..=300)?;
        for _ in 0..u.int_in_range(1u8..=5)? {
            let value = match path {
                "emitters[].height" | "emitters[].weight" => pair(u, path)?.to_vec(),
                "emitters[].origin" | "emitters[].direction" => {
                    vec![real(u, path)?, real(u, path)?]
                }
                _ => vec![real(u, path)?],
            };
            let ease = *u.choose(&[Ease::Constant, Ease::Linear, Ease::Smooth])?;
            keys.push(Key { frame, value, ease });
            frame = match u.int_in_range(0u8..=9)? {
                0 => u.arbitrary()?,
                1 => frame,
                _ => frame.saturating_add(u.int_in_range(1u32..=200)?),
            };
        }
        tracks.push(Track { field: name, keys });
    }
    Ok(tracks)
}

/// A frame number to seek to: the ends of the range, near a loop's end, or any.
fn frame_number(u: &mut Unstructured, params: &Params) -> Result<u32> {
    Ok(match u.int_in_range(0u8..=4)? {
        0 => 0,
        1 => u32::MAX - u.int_in_range(0u32..=2)?,
        2 => params
            .loop_frames
            .saturating_mul(u.int_in_range(1u32..=3)?)
            .saturating_sub(1),
        _ => u.arbitrary()?,
    })
}

/// Target `animation_ops`: parameters over the whole of `FIELD_LIMITS` on a small default cape,
/// then any sequence of steps, seeks (to any frame) and parameter changes. A refused change
/// leaves the frame shown exactly as it was.
pub fn animation_ops(data: &[u8]) {
    let _ = run_animation_ops(&mut Unstructured::new(data));
}

fn run_animation_ops(u: &mut Unstructured) -> Result<()> {
    let template = small_cape(u.arbitrary()?);
    let params = arbitrary_params(u)?;
    let Some(mut animation) = animate(template, params) else {
        return Ok(());
    };
    for _ in 0..u.int_in_range(0u8..=8)? {
        match u.int_in_range(0u8..=2)? {
            0 => {
                for _ in 0..u.int_in_range(1u8..=4)? {
                    animation.step();
                    check_frame(&animation);
                }
            }
            1 => {
                let frame = frame_number(u, animation.params())?;
                animation.seek(frame);
                assert_eq!(animation.frame(), frame);
                check_frame(&animation);
            }
            _ => {
                let next = arbitrary_params(u)?;
                let cape = CapeSize::Fixed(template.vertex_count());
                let cost = SceneCost::of(&next, template.bounds(), cape).seek;
                if cost > FUZZ_SEEK_COST && check_params(&next, template.bounds(), cape).is_ok() {
                    continue;
                }
                let before = (animation.positions().to_vec(), animation.params().clone());
                match animation.set_params(next) {
                    Ok(()) => check_frame(&animation),
                    Err(e) => {
                        assert!(e.to_string().contains(": "), "{e}");
                        assert_eq!(animation.positions(), &before.0[..]);
                        assert_eq!(animation.params(), &before.1);
                    }
                }
            }
        }
    }
    Ok(())
}

/// A coordinate: any float bits (NaN, infinities, subnormals) now and then, else a small
/// multiple of 1/16 so that meshes are often well formed.
fn coordinate(u: &mut Unstructured) -> Result<f32> {
    Ok(match u.int_in_range(0u8..=7)? {
        0 => f32::from_bits(u.arbitrary()?),
        _ => u.arbitrary::<i8>()? as f32 / 16.0,
    })
}

fn floats(u: &mut Unstructured, count: usize) -> Result<Vec<f32>> {
    (0..count).map(|_| coordinate(u)).collect()
}

/// A length: usually `exact`, sometimes another.
fn length(u: &mut Unstructured, exact: usize) -> Result<usize> {
    Ok(if u.int_in_range(0u8..=7)? == 0 {
        u.int_in_range(0..=exact + 3)?
    } else {
        exact
    })
}

/// A mesh of up to 40 vertices: positions, normals and uvs (any bits now and then), triangles
/// whose indices are mostly in range.
struct Mesh {
    positions: Vec<f32>,
    normals: Vec<f32>,
    uvs: Vec<f32>,
    indices: Vec<u32>,
}

fn arbitrary_mesh(u: &mut Unstructured) -> Result<Mesh> {
    let n = u.int_in_range(0usize..=40)?;
    let len = length(u, 3 * n)?;
    let positions = floats(u, len)?;
    let len = length(u, 3 * n)?;
    let normals = floats(u, len)?;
    let len = length(u, 2 * n)?;
    let uvs = floats(u, len)?;
    let triangles = u.int_in_range(0usize..=60)?;
    let mut indices = Vec::with_capacity(3 * triangles);
    for _ in 0..length(u, 3 * triangles)? {
        indices.push(if u.int_in_range(0u8..=15)? == 0 {
            u.arbitrary()?
        } else {
            u.int_in_range(0..=n as u32)?
        });
    }
    Ok(Mesh {
        positions,
        normals,
        uvs,
        indices,
    })
}

/// A template the fuzzer made, animated for a few frames under the default parameters (or the
/// fuzzer's, within FIELD_LIMITS) when they fit its pattern.
fn animate_template(u: &mut Unstructured, template: &Template) -> Result<()> {
    let n = template.vertex_count();
    assert_eq!(template.positions().len(), n);
    assert_eq!(template.normals().len(), n);
    assert!(template.positions().iter().all(|p| p.is_finite()));
    assert!(template.normals().iter().all(|p| p.is_finite()));
    assert!(template.uvs().iter().all(|p| p.is_finite()));
    assert!(template.indices().iter().all(|&i| (i as usize) < n));
    let params = if u.arbitrary()? {
        arbitrary_params(u)?
    } else {
        Params::default()
    };
    if let Some(mut animation) = animate(template, params) {
        animation.step();
        check_frame(&animation);
        animation.seek(u.arbitrary()?);
        check_frame(&animation);
    }
    Ok(())
}

/// Target `template_mesh`: `Template::from_mesh` over any mesh (with pins of any length); a mesh
/// it accepts animates.
pub fn template_mesh(data: &[u8]) {
    let _ = run_template_mesh(&mut Unstructured::new(data));
}

fn run_template_mesh(u: &mut Unstructured) -> Result<()> {
    let mesh = arbitrary_mesh(u)?;
    let pinned: Vec<bool> = (0..length(u, mesh.positions.len() / 3)?)
        .map(|_| u.arbitrary())
        .collect::<Result<_>>()?;
    match Template::from_mesh(
        &mesh.positions,
        &mesh.normals,
        &mesh.uvs,
        &mesh.indices,
        &pinned,
    ) {
        Ok(template) => animate_template(u, &template),
        Err(e) => {
            assert!(!e.field().is_empty() && !e.to_string().is_empty(), "{e:?}");
            Ok(())
        }
    }
}

/// Target `cape_import`: `Template::import` over any `CapeMesh` and settings (UV scale, pins and
/// response of any value and length); a cape it accepts animates and its report is JSON.
pub fn cape_import(data: &[u8]) {
    let _ = run_cape_import(&mut Unstructured::new(data));
}

fn run_cape_import(u: &mut Unstructured) -> Result<()> {
    let mesh = arbitrary_mesh(u)?;
    let n = mesh.positions.len() / 3;
    let uv_scale = if u.arbitrary()? {
        Some(coordinate(u)?)
    } else {
        None
    };
    let pins = if u.arbitrary()? {
        Some(
            (0..length(u, n)?)
                .map(|_| u.arbitrary())
                .collect::<Result<Vec<bool>>>()?,
        )
    } else {
        None
    };
    let response = if u.arbitrary()? {
        let count = length(u, n)?;
        let mut values = Vec::with_capacity(count);
        for _ in 0..count {
            values.push(match u.int_in_range(0u8..=7)? {
                0 => f32::from_bits(u.arbitrary()?),
                _ => u.int_in_range(0u8..=16)? as f32 / 16.0,
            });
        }
        Some(values)
    } else {
        None
    };
    let cape = CapeMesh {
        positions: &mesh.positions,
        normals: (!mesh.normals.is_empty()).then_some(&mesh.normals[..]),
        uvs: &mesh.uvs,
        indices: &mesh.indices,
    };
    let settings = CapeSettings {
        uv_scale,
        pins,
        response,
    };
    match Template::import(&cape, &settings, &NoAvatar) {
        Ok(imported) => {
            let report = imported.report.to_json();
            assert!(report.starts_with('{'), "{report}");
            animate_template(u, &imported.template)
        }
        Err(e) => {
            assert!(!e.field().is_empty() && !e.to_string().is_empty(), "{e:?}");
            Ok(())
        }
    }
}
