// Reading a link: which format the hash holds, its fields read one by one, then the core's own
// checks. Decoding never throws and never trusts the text: anything unreadable, out of range or
// unknown becomes a notice naming the field, and that field (only) takes its default. Pure
// functions: no DOM, no wasm of their own, so they run in Node tests and the bake CLI.
import type { CoreError, ParamLimits, Params } from '../core/billow';
import { readLegacyRecipe } from './legacy-recipe';
import { quote } from './link-notice';
import type { LinkNotice } from './link-notice';
import { isImportKey, readImports } from './link-imports';
import type { LinkImports } from './link-imports';
import { LINK_VERSION, readVersion1, splitEntries } from './link-v1';
import { readRecipeFields } from './read-recipe-fields';
import { repairParams } from './repair-params';

/**
 * Longer hashes are not links this app wrote: refuse them outright rather than parse megabytes. The
 * longest scene the core accepts is keys: every keyable field of eight emitters and the scene (52
 * tracks) at 256 keys of two numbers each, about 20 characters a key, 270,000 characters.
 */
export const MAX_HASH_LENGTH = 512 * 1024;

export interface DecodedLink {
  /** Complete parameters: the link's readable values, defaults for everything else. */
  params: Params;
  /** One per field that was rejected (or a whole link that was not one). */
  notices: LinkNotice[];
  /** What the hash held: nothing, a version-1 link, or the legacy `p=` JSON recipe. */
  format: 'empty' | 'v1' | 'json' | 'unknown';
  /**
   * The imported files the link names by hash; absent when it names none (the default cape on the
   * mannequin), so a decoded default link is what it always was.
   */
  imports?: LinkImports;
  /**
   * The clip the link names when it also names an imported avatar and `validate` is given: kept
   * aside (params.clip is '') because the validation knows the mannequin's clips only, and the
   * clip may be one of the avatar's rig, which the app applies once that rig is set.
   */
  avatarClip?: string;
}

export interface DecodeLinkOptions {
  /** The core's defaults (`defaultParams()`): the fields that exist and their fallback values. */
  defaults: Params;
  /** The core's limits (`paramLimits()`); without them only the syntax is checked. */
  limits?: ParamLimits;
  /**
   * The core's validation (`validateParams`), for the rules no single field shows (min ≤ max, the
   * peak budget…): each field it blames is reset in turn (see repair-params.ts).
   */
  validate?: (params: Params) => CoreError | undefined;
}

/** Reads a hash (with or without `#`). Never throws; see {@link DecodedLink}. */
export function decodeLink(hash: string, options: DecodeLinkOptions): DecodedLink {
  try {
    return readHash(hash, options);
  } catch (error) {
    // The readers below are meant to be total (the fuzz tests hold them to it); this keeps the
    // contract should one still meet text it cannot handle, e.g. the core's validation failing.
    const reason = error instanceof Error ? error.message : String(error);
    return {
      params: structuredClone(options.defaults),
      notices: [{ field: 'link', message: `could not be read (${reason}); opened the default scene` }],
      format: 'unknown',
    };
  }
}

function readHash(hash: string, options: DecodeLinkOptions): DecodedLink {
  const text = hash.replace(/^#/, '');
  const notices: LinkNotice[] = [];
  const { defaults, limits, validate } = options;
  if (text === '') return { params: structuredClone(defaults), notices, format: 'empty' };
  if (text.length > MAX_HASH_LENGTH) {
    notices.push({ field: 'link', message: `is ${text.length} characters long, more than any Billow link; opened the default scene` });
    return { params: structuredClone(defaults), notices, format: 'unknown' };
  }

  const entries = splitEntries(text);
  const has = (key: string): boolean => entries.some((e) => e.key === key);
  let params: Params;
  let format: DecodedLink['format'];
  let imports: LinkImports | undefined;
  if (has('v')) {
    format = 'v1';
    params = readVersion1(
      entries.filter((e) => !isImportKey(e.key)),
      defaults,
      limits,
      notices,
    );
    const named = readImports(entries, notices);
    if (named.cape || named.avatar) imports = named;
  } else if (has('p')) {
    format = 'json';
    const legacy = readLegacyRecipe(entries.find((e) => e.key === 'p')?.raw ?? '');
    if (legacy.ok) {
      params = readRecipeFields(legacy.recipe, defaults, limits, notices);
    } else {
      notices.push({ field: 'p', message: `${legacy.problem}; opened the default scene` });
      params = structuredClone(defaults);
    }
  } else {
    notices.push({
      field: 'link',
      message: `${quote(text)} is not a Billow link (expected #v=${LINK_VERSION}&…); opened the default scene`,
    });
    return { params: structuredClone(defaults), notices, format: 'unknown' };
  }
  const avatarClip = validate && imports?.avatar && params.clip !== '' ? params.clip : undefined;
  if (avatarClip !== undefined) params = { ...params, clip: '' };
  const repaired = validate ? repairParams(params, validate, defaults, notices) : params;
  return {
    params: repaired,
    notices,
    format,
    ...(imports ? { imports } : {}),
    ...(avatarClip !== undefined ? { avatarClip } : {}),
  };
}
