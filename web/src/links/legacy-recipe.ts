// The legacy recipe link, `#p=<base64url of the params JSON>`: the export's first recipe format,
// still read by the app's links and the bake CLI. This is its one reader and its one writer.
import { isPlainObject } from '../core/plain-object';
import { readLinkJson } from './read-link-json';

export type LegacyRecipe = { ok: true; recipe: Record<string, unknown> } | { ok: false; problem: string };

/** The parameters object a `p=` value holds, or what is wrong with that value (for people, e.g. "is not valid base64url"). */
export function readLegacyRecipe(raw: string): LegacyRecipe {
  if (!/^[A-Za-z0-9_-]*={0,2}$/.test(raw)) return { ok: false, problem: 'holds characters that are not base64url' };
  const b64 = raw.replace(/=+$/, '').replace(/-/g, '+').replace(/_/g, '/');
  let binary: string;
  try {
    binary = atob(b64 + '='.repeat((4 - (b64.length % 4)) % 4));
  } catch {
    return { ok: false, problem: 'is not valid base64url (was it cut short?)' };
  }
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(Uint8Array.from(binary, (c) => c.charCodeAt(0)));
  } catch {
    return { ok: false, problem: 'does not decode to text' };
  }
  const json = readLinkJson(text);
  if (!json.ok) return json;
  if (!isPlainObject(json.value)) return { ok: false, problem: 'must hold a JSON object of parameters' };
  return { ok: true, recipe: json.value };
}

/** A link to `base` (any URL; its hash is replaced) that opens these parameters in the legacy form. */
export function recipeLink(base: string, params: unknown): string {
  const bytes = new TextEncoder().encode(JSON.stringify(params));
  let binary = '';
  for (const b of bytes) binary += String.fromCharCode(b);
  const p = btoa(binary).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
  return `${base.replace(/#.*$/, '')}#p=${p}`;
}
