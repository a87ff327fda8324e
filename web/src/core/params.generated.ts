// Generated from billow-core's Rust types (ts-rs) by `npm run ts-types`; do not edit.
// `cargo test -p billow-wasm` fails when this file is out of date.

export type ProfileKind = "smooth" | "paper";

export type EmitterParams = {
/**
 * Where peaks are born, in material space (metres).
 */
origin: [number, number],
/**
 * Which way the peaks travel; any non-zero vector; only its direction counts.
 */
direction: [number, number],
/**
 * Metres the peaks travel per frame (σ). Read from `step` too, the name older links and
 * recipes use.
 */
speed: number,
/**
 * Distance between consecutive peaks (th, the wavelength).
 */
spacing: number,
/**
 * Range the peaks' heights are drawn from, `[min, max]` in metres (R_h).
 */
height: [number, number],
/**
 * Range the peaks' weights (crest radius) are drawn from, `[min, max]` in metres (R_w).
 */
weight: [number, number],
/**
 * Peaks are born up to this far to either side of the origin, across the direction (metres).
 * It keeps one emitter's stream from being exactly collinear.
 */
jitter: number,
/**
 * How far the crests stretch across the direction, as the ratio of their extent across to
 * their extent along it: 1 draws round crests (the paper's), up to 4 folds running across
 * the cloth (docs/model.md §9.8; the smooth profile only).
 */
ridge: number, };

export type Ease = "constant" | "linear" | "smooth";

export type Key = {
/**
 * The timeline frame (0 is the first frame shown).
 */
frame: number,
/**
 * The value: one number, or two for a pair or a point (`[min, max]`, `[x, y]`).
 */
value: Array<number>,
/**
 * How the curve runs from this key to the next.
 */
ease: Ease, };

export type Track = {
/**
 * The keyed field with its emitter's index, e.g. `"fill"` or `"emitters[1].speed"`.
 */
field: string,
/**
 * The keys, in increasing frame order, at least one.
 */
keys: Array<Key>, };

export type CrestEdit = {
/**
 * The emitter whose peak it is.
 */
emitter: number,
/**
 * The peak's key in its stream ([`crate::LivePeak::key`]). A number in JSON and TypeScript:
 * keys stay far below 2⁵³.
 */
peak: number,
/**
 * The timeline frame at which the edit holds in full.
 */
frame: number,
/**
 * Frames over which it eases in before `frame` and out after it, 1 to [`MAX_BLEND`].
 */
blend: number,
/**
 * How far it moves the peak in material space (metres).
 */
offset: [number, number],
/**
 * What it adds to the peak's height (metres; times the peak's life).
 */
height: number,
/**
 * What it adds to the peak's weight (metres; the weight stays at least 0).
 */
weight: number, };

export type Params = {
/**
 * Seed of every random draw; the same seed gives the same frames, bit for bit.
 */
seed: number,
/**
 * The emitters, 1 to [`MAX_EMITTERS`].
 */
emitters: Array<EmitterParams>,
/**
 * Geodesic distance from the pinned vertices over which deformability rises from 0 to 1
 * (docs/model.md §5).
 */
pinRadius: number,
/**
 * How near the free edges a peak or valley must be for the free-edge rule to act
 * (docs/model.md §6).
 */
freeEdgeDistance: number,
/**
 * How much the free-edge rule raises height and weight at the edge: 0 turns it off
 * (docs/model.md §6).
 */
freeEdgeStrength: number,
/**
 * Frames per second of playback and export.
 */
frameRate: number,
/**
 * Frames simulated before frame 0, so that frame 0 is already in motion.
 */
prerollFrames: number,
/**
 * The displacement profile.
 */
profile: ProfileKind,
/**
 * Target vertex count of the default cape mesh.
 */
resolution: number,
/**
 * Gusts: how much the wind's speed varies, as a fraction of each emitter's speed (0 = steady).
 */
gustStrength: number,
/**
 * Gusts: the typical time between gusts, in frames.
 */
gustPeriod: number,
/**
 * Each peak travels in its emitter's direction turned by up to this many degrees either way.
 */
wander: number,
/**
 * Living peaks: frames over which a newborn peak grows from nothing (0 = born full).
 */
growIn: number,
/**
 * Living peaks: frames over which a peak fades before it leaves (0 = leaves full).
 */
decay: number,
/**
 * Living peaks: how much heights (and half as much weights) flutter over a peak's life.
 */
flutter: number,
/**
 * Living peaks: frames of one flutter cycle (at the emitter's speed).
 */
flutterPeriod: number,
/**
 * A seamless loop of this many frames (frame T is frame 0, bit for bit); 0 for none. Speeds
 * are adjusted so that a whole number of spacings fits the loop.
 */
loopFrames: number,
/**
 * Keep the cloth outside the avatar's body proxy (default cape only).
 */
collision: boolean,
/**
 * Smoothing in time, as a fraction of the fastest emitter's wave period (spacing / speed
 * frames): each vertex's field is averaged over the frames around it with a bell-shaped
 * kernel about this wide (σ), see the `temporal` module. 0 turns it off (the profile as is).
 */
timeSmoothing: number,
/**
 * Fill: how far the wind swings the cape's free part away from the body, smoothly from the
 * pins (docs/model.md §17): 0 hangs it as it is, 1 swings its lower half out by 60°, gusts
 * swing it further and back, never past 80°.
 */
fill: number,
/**
 * The avatar's clip the character plays (docs/model.md §21): the cape rides its skeleton and
 * the movement adds apparent wind. Empty (the default): the character
 * stands still. The mannequin's clips are built in (`Walk`); an avatar's are its file's.
 */
clip: string,
/**
 * Motion response: how much of the character's speed (the chest's, with the clip's travel)
 * becomes extra speed along every emitter, and how much it lifts the cape's free part away
 * from the body against the motion (docs/model.md §21). 0 rides the skeleton without wind.
 */
motionResponse: number,
/**
 * Keyframes: the fields that change over the shot, a track each (docs/model.md §18). A keyed
 * field's own value above is what it shows where no key reaches.
 */
tracks: Array<Track>,
/**
 * Crest edits: peaks moved, raised or widened at a frame (docs/model.md §19). Left out of
 * the JSON when there are none.
 */
crestEdits?: Array<CrestEdit>, };

export type FieldLimit = {
/**
 * The field's path, e.g. `"pinRadius"` or `"emitters[].spacing"` (`[]`: any emitter; a pair
 * such as `"emitters[].height"` is limited at both ends).
 */
path: string,
/**
 * Smallest accepted value.
 */
min: number,
/**
 * Largest accepted value.
 */
max: number,
/**
 * A sensible slider increment.
 */
increment: number,
/**
 * The field holds whole numbers only.
 */
integer: boolean,
/**
 * What a user interface calls it.
 */
label: string,
/**
 * Unit, `""` for none.
 */
unit: string,
/**
 * The group a user interface shows it in, e.g. `"Cape"`.
 */
group: string, };

export type ChoiceValue = ProfileKind | boolean;

export type FieldChoice = {
/**
 * The field's path, e.g. `"profile"`.
 */
path: string,
/**
 * Every value the field accepts, the default first.
 */
options: Array<ChoiceValue>,
/**
 * What a user interface calls it.
 */
label: string,
/**
 * The group a user interface shows it in.
 */
group: string, };
