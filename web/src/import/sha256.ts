// The SHA-256 of a file's bytes, as 64 lowercase hex digits: the key imports are stored and linked by.
// crypto.subtle is in every browser on a secure origin (localhost counts) and in Node ≥ 20.

/** 64 lowercase hex digits. */
export const SHA256_PATTERN = /^[0-9a-f]{64}$/;

/** Whether `text` is a SHA-256 as this module writes it. */
export function isSha256(text: string): boolean {
  return SHA256_PATTERN.test(text);
}

/** The SHA-256 of `bytes` in hex. Rejects only where crypto.subtle is missing (an insecure origin). */
export async function sha256Hex(bytes: Uint8Array): Promise<string> {
  // digest() takes a BufferSource; a view over a SharedArrayBuffer is not one, so copy in that case.
  const source = bytes.buffer instanceof ArrayBuffer ? bytes : new Uint8Array(bytes);
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', source as Uint8Array<ArrayBuffer>));
  let hex = '';
  for (const byte of digest) hex += byte.toString(16).padStart(2, '0');
  return hex;
}
