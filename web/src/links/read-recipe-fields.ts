// The legacy `#p=` recipe read as a link: its JSON object taken field by field with the same checks
// as a version-1 link, so a bad field falls back to its default with a notice instead of losing
// the whole recipe.
import type { EmitterParams, ParamLimits, Params } from '../core/billow';
import { isPlainObject } from '../core/plain-object';
import { checkValue } from './field-value';
import { currentEmitterField, defaultEmitter, keepOlderMeaning, keptEmitters } from './link-defaults';
import type { LinkNotice } from './link-notice';

/** The parameters a recipe object describes: its usable fields, defaults for the rest. */
export function readRecipeFields(
  recipe: Record<string, unknown>,
  defaults: Params,
  limits: ParamLimits | undefined,
  notices: LinkNotice[],
): Params {
  const params = structuredClone(defaults);
  const fields = params as unknown as Record<string, unknown>;
  const defaultFields = defaults as unknown as Record<string, unknown>;
  for (const [name, v] of Object.entries(recipe)) {
    // Own properties only: `constructor` or `__proto__` is in every object, and assigning
    // `__proto__` would replace the parameters' prototype.
    if (!Object.hasOwn(defaults, name)) {
      notices.push({ field: name, message: 'is not a parameter of this version of Billow; ignored' });
      continue;
    }
    if (name === 'emitters') {
      if (!Array.isArray(v) || v.length === 0) {
        notices.push({ field: 'emitters', message: 'is not a list of emitters; used the default' });
        continue;
      }
      params.emitters = keptEmitters(v as unknown[], limits, notices).map((item, i) =>
        readEmitterFields(item, i, defaults, limits, notices),
      );
      continue;
    }
    const checked = checkValue(v, defaultFields[name], name, limits);
    if (checked.ok) fields[name] = checked.value;
    else notices.push({ field: name, message: `${checked.error}; used the default` });
  }
  keepOlderMeaning(params, defaults, new Set(Object.keys(recipe)));
  return params;
}

function readEmitterFields(
  item: unknown,
  i: number,
  defaults: Params,
  limits: ParamLimits | undefined,
  notices: LinkNotice[],
): EmitterParams {
  const base = defaultEmitter(defaults, i) as unknown as Record<string, unknown>;
  const emitter = structuredClone(base);
  if (!isPlainObject(item)) {
    notices.push({ field: `emitters[${i}]`, message: 'is not an emitter; used the default' });
    return emitter as unknown as EmitterParams;
  }
  for (const [key, x] of Object.entries(item)) {
    const k = currentEmitterField(key);
    const field = `emitters[${i}].${k}`;
    if (!Object.hasOwn(base, k)) {
      notices.push({ field, message: 'is not a part of an emitter; ignored' });
      continue;
    }
    const checked = checkValue(x, base[k], `emitters[].${k}`, limits);
    if (checked.ok) emitter[k] = checked.value;
    else notices.push({ field, message: `${checked.error}; used the default` });
  }
  return emitter as unknown as EmitterParams;
}
