import type { Params } from '../core/billow.js';
import { isPlainObject } from '../core/plain-object.js';
import { decodeLink } from '../links/decode-link.js';
import { readLegacyRecipe } from '../links/legacy-recipe.js';
import { formatNotice } from '../links/link-notice.js';

export { recipeLink } from '../links/legacy-recipe.js';

/** Options of {@link readRecipe}. */
export interface ReadRecipeOptions {
  /** The default scene's parameters (e.g. the core's `defaultParams()`); fields the recipe omits come from here. */
  defaults: Record<string, unknown>;
}

/** A recipe that cannot be read; the message says what was wrong, for users. */
export class RecipeError extends Error {
  override name = 'RecipeError';
}

/**
 * Reads a recipe, the parameters that determine an animation (docs/model.md §7), from either
 * - an app link: without a hash (`http://localhost:5173/`) it means the default scene; with the
 *   share-link hash `#v=1&…` (web/src/links, docs/links.md) or the older
 *   `#p=<base64url of the params JSON>` those parameters; or
 * - the text of a params JSON file.
 *
 * Fields missing from the recipe take their default values; the core validates the result. This is
 * the one place the export reads links; the share-link codec itself lives in web/src/links.
 */
export function readRecipe(input: string, options: ReadRecipeOptions): Record<string, unknown> {
  const text = input.trim();
  if (/^[a-z][a-z0-9+.-]*:\/\//i.test(text)) return withDefaults(fromLink(text, options.defaults), options.defaults);
  if (text.startsWith('{')) return withDefaults(parseJson(text, 'the params file'), options.defaults);
  throw new RecipeError('expected an app link (http://…) or a params JSON object');
}

function fromLink(link: string, defaults: Record<string, unknown>): Record<string, unknown> {
  let url: URL;
  try {
    url = new URL(link);
  } catch {
    throw new RecipeError(`not a valid link: ${link}`);
  }
  const hash = url.hash.replace(/^#/, '');
  if (hash === '') return {};
  const fields = new URLSearchParams(hash);
  if (fields.has('v')) {
    // A share link. The app falls back per field with a notice; a bake must reproduce the link
    // exactly or not at all, so any such fallback is an error here.
    const decoded = decodeLink(hash, { defaults: defaults as Params });
    if (decoded.notices.length > 0) {
      throw new RecipeError(`the link is broken: ${decoded.notices.map(formatNotice).join('; ')}`);
    }
    return decoded.params;
  }
  const p = fields.get('p');
  if (p === null || p === '') {
    throw new RecipeError(`the link's #${hash.slice(0, 40)} is not a Billow recipe (expected #v=1&… or #p=<base64url params JSON>)`);
  }
  const legacy = readLegacyRecipe(p);
  if (!legacy.ok) throw new RecipeError(`the link is broken: #p= ${legacy.problem}`);
  return legacy.recipe;
}

function parseJson(text: string, where: string): Record<string, unknown> {
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (error) {
    throw new RecipeError(`${where} does not hold valid JSON (${(error as Error).message}); was it cut short?`);
  }
  if (!isPlainObject(value)) throw new RecipeError(`${where} must hold a JSON object of parameters`);
  return value;
}

function withDefaults(recipe: Record<string, unknown>, defaults: Record<string, unknown>): Record<string, unknown> {
  return { ...structuredClone(defaults), ...recipe };
}
