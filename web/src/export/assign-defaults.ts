/**
 * `{ ...defaults, ...options }` except that options set to `undefined` keep their default (a caller
 * forwarding an optional argument must not erase the default).
 */
export function assignDefaults<D extends object, O extends object>(defaults: D, options: O): D & O {
  const out = { ...defaults } as Record<string, unknown>;
  for (const [key, value] of Object.entries(options)) if (value !== undefined) out[key] = value;
  return out as D & O;
}
