// What the link readers say about the parts of a link they could not use. Links are untrusted
// input: a notice quotes them as text, shortened, without control characters.

/** A field of a link that could not be used; `field` is its Params path, e.g. `emitters[1].speed`. */
export interface LinkNotice {
  field: string;
  message: string;
}

/** A notice as one line of text for the user. */
export function formatNotice(notice: LinkNotice): string {
  return `${notice.field}: ${notice.message}`;
}

/** A short, quoted excerpt of untrusted text for a notice (always shown as text, never as HTML). */
export function quote(text: string): string {
  // Control characters would garble the notice; the rest is shown as is.
  // eslint-disable-next-line no-control-regex
  const clean = text.replace(/[\u0000-\u001f\u007f]/g, '?');
  return `“${clean.length > 40 ? `${clean.slice(0, 39)}…` : clean}”`;
}

/** Any value from a link, quoted for a notice. */
export function describe(value: unknown): string {
  if (typeof value === 'string') return quote(value);
  let json: string | undefined;
  try {
    json = JSON.stringify(value);
  } catch {
    json = undefined;
  }
  return quote(json ?? String(value));
}

/** `decodeURIComponent`, or undefined for text that is not valid percent-encoding. */
export function percentDecode(text: string): string | undefined {
  try {
    return decodeURIComponent(text);
  } catch {
    return undefined;
  }
}
