// JSON from a link: parsed only once its nesting is known to be shallow. Every reader after the
// parse (the field checks, the notices that quote a value, structuredClone) walks a value
// recursively, so a value nested thousands of levels deep would overflow the stack there; counting
// the depth first is one linear pass with no recursion.

/** Deepest nesting of arrays and objects a link's JSON may have: Params nest three levels deep. */
export const MAX_LINK_JSON_DEPTH = 32;

export type LinkJson = { ok: true; value: unknown } | { ok: false; problem: string };

/** The value `text` holds, or what is wrong with it (for people). Never throws. */
export function readLinkJson(text: string): LinkJson {
  const depth = nestingDepth(text);
  if (depth > MAX_LINK_JSON_DEPTH) {
    return { ok: false, problem: `nests lists or objects ${depth} levels deep (at most ${MAX_LINK_JSON_DEPTH})` };
  }
  try {
    return { ok: true, value: JSON.parse(text) as unknown };
  } catch (error) {
    return { ok: false, problem: `does not hold valid JSON (${(error as Error).message}); was it cut short?` };
  }
}

/** The deepest nesting of `[` and `{` outside strings (malformed text is left to JSON.parse). */
export function nestingDepth(text: string): number {
  let depth = 0;
  let deepest = 0;
  let inString = false;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    if (inString) {
      if (c === 0x5c)
        i++; // a backslash escapes the next character
      else if (c === 0x22) inString = false;
    } else if (c === 0x22) inString = true;
    else if (c === 0x5b || c === 0x7b) deepest = Math.max(deepest, ++depth);
    else if (c === 0x5d || c === 0x7d) depth--;
  }
  return deepest;
}
