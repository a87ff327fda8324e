// Parameters the core rejects, repaired field by field: the field its error names goes back to its
// default and the core is asked again. The field comes from the error's `field`, never its text.
import type { CoreError, Params } from '../core/billow';
import { reasonOf } from '../core/billow';
import { isPlainObject } from '../core/plain-object';
import { defaultEmitter } from './link-defaults';
import { trackNoticeField } from './link-tracks';
import { crestEditNoticeField } from './link-crest-edits';
import { crestEditsOf, removeCrestEdit } from '../editor/crest-edits';
import type { LinkNotice } from './link-notice';

/**
 * Asks `check` (the core's validation, or building the animation) about `params` and resets each
 * field it blames to its default, until it accepts them; a notice per reset. When an error blames
 * no field, or a field that already holds its default, the result is the default scene, with a
 * notice saying so.
 */
export function repairParams(
  params: Params,
  check: (params: Params) => CoreError | undefined,
  defaults: Params,
  notices: LinkNotice[],
): Params {
  let current = params;
  // Each round resets one field, so a bound of "every field once" always ends.
  const rounds = 2 + countLeaves(current);
  for (let round = 0; round < rounds; round++) {
    const error = check(current);
    if (error === undefined) return current;
    const repaired = resetFieldOf(current, error, defaults);
    notices.push(repaired.notice);
    if (!repaired.params) break;
    current = repaired.params;
  }
  if (check(current) === undefined) return current;
  notices.push({ field: 'link', message: 'could not be repaired field by field; opened the default scene' });
  return structuredClone(defaults);
}

/**
 * For one error from the core, the parameters with the field it blames reset to its default, and
 * the notice to show. `params` is undefined when the error blames no field or the field already
 * holds its default (nothing left to reset).
 */
export function resetFieldOf(params: Params, error: CoreError, defaults: Params): { params: Params | undefined; notice: LinkNotice } {
  const reason = reasonOf(error);
  if (error.field === null) return { params: undefined, notice: { field: 'parameters', message: reason } };
  // A track the core refuses (a key past the loop's end, a value its field refuses) goes as a whole.
  const track = Number(/^tracks\[(\d+)\]/.exec(error.field)?.[1]);
  const refused = Number.isInteger(track) ? params.tracks[track] : undefined;
  if (refused) {
    const next = structuredClone(params);
    next.tracks.splice(track, 1);
    return { params: next, notice: { field: trackNoticeField(refused.field), message: `${reason}; dropped this track` } };
  }
  // So does a crest edit the core refuses.
  const edit = Number(/^crestEdits\[(\d+)\]/.exec(error.field)?.[1]);
  if (Number.isInteger(edit) && edit < crestEditsOf(params).length) {
    return {
      params: removeCrestEdit(params, edit),
      notice: { field: crestEditNoticeField(edit), message: `${reason}; dropped this edit` },
    };
  }
  const next = structuredClone(params);
  const changed = resetField(next, error.field, defaults);
  return { params: changed ? next : undefined, notice: { field: wholeField(error.field), message: `${reason}; used the default` } };
}

/** `emitters[0].height[1]` → `emitters[0].height`: a pair is reset as a whole. */
function wholeField(path: string): string {
  return path.replace(/(\.[A-Za-z_]\w*)\[\d+\]$/, '$1');
}

/** Sets the field at `path` (`seed`, `emitters[1].height[0]`) back to its default; false if it held it. */
function resetField(params: Params, path: string, defaults: Params): boolean {
  const segments: (string | number)[] = [];
  for (const m of path.matchAll(/([A-Za-z_]\w*)|\[(\d+)\]/g)) segments.push(m[1] ?? Number(m[2]));
  let holder = params as unknown as Record<string | number, unknown>;
  let defHolder = defaults as unknown as Record<string | number, unknown>;
  for (let k = 0; k < segments.length; k++) {
    const key = segments[k];
    const value = holder[key];
    const def = holder === (params.emitters as unknown) && typeof key === 'number' ? defaultEmitter(defaults, key) : defHolder?.[key];
    const isPair = Array.isArray(value) && value.every((x) => typeof x === 'number');
    if (k === segments.length - 1 || isPair || !value || typeof value !== 'object' || def === undefined || typeof def !== 'object') {
      if (def === undefined) {
        if (!Object.hasOwn(holder, key)) return false;
        // A field the defaults do not have (cannot come from the decoder): drop it.
        delete holder[key];
        return true;
      }
      if (JSON.stringify(value) === JSON.stringify(def)) return false;
      holder[key] = structuredClone(def);
      return true;
    }
    holder = value as Record<string | number, unknown>;
    defHolder = def as Record<string | number, unknown>;
  }
  return false;
}

function countLeaves(value: unknown): number {
  if (Array.isArray(value)) return value.reduce((n: number, x) => n + countLeaves(x), 0) || 1;
  if (isPlainObject(value)) return Object.values(value).reduce((n: number, x) => n + countLeaves(x), 0);
  return 1;
}
