// What a field that a link does not hold takes: its default, or for fields added after the link
// formats were first written, the value that keeps an older link's meaning.
import type { EmitterParams, Params } from '../core/billow';
import type { LinkNotice } from './link-notice';

/**
 * Fields added after links of version 1 (and the `#p=` recipes) were first written, with the
 * value that gives the animation those links described. Links and recipes hold every field, so
 * one without these was written before they existed and keeps its meaning with this value.
 */
const ADDED_LATER: Record<string, unknown> = {
  timeSmoothing: 0,
};

/** Sets the fields added later that a link did not hold (`present`) to their earlier behaviour. */
export function keepOlderMeaning(params: Params, defaults: Params, present: Set<string>): void {
  const fields = params as unknown as Record<string, unknown>;
  for (const [name, before] of Object.entries(ADDED_LATER)) {
    if (Object.hasOwn(defaults, name) && !present.has(name)) fields[name] = before;
  }
}

/** The default for emitter `index`: the default scene's emitter there, or its last one. */
export function defaultEmitter(defaults: Params, index: number): EmitterParams {
  const list = defaults.emitters;
  return list[Math.min(index, list.length - 1)];
}

/**
 * The emitters a link may keep: the first as many as the core allows (all of them when the limits
 * are not given), with a notice when some are dropped.
 */
export function keptEmitters<T>(emitters: T[], limits: { maxEmitters: number } | undefined, notices: LinkNotice[]): T[] {
  const most = limits?.maxEmitters ?? Infinity;
  if (emitters.length <= most) return emitters;
  notices.push({ field: 'emitters', message: `${emitters.length} in the link, at most ${most} are allowed; kept the first ${most}` });
  return emitters.slice(0, most);
}

/** Emitter fields that older links and recipes wrote under another name: `step` is now `speed`. */
const RENAMED_EMITTER_FIELDS: Record<string, string> = {
  step: 'speed',
};

/** An emitter field's current name, for a name an older link or recipe may hold. */
export function currentEmitterField(name: string): string {
  return Object.hasOwn(RENAMED_EMITTER_FIELDS, name) ? RENAMED_EMITTER_FIELDS[name] : name;
}
