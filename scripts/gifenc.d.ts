// The part of gifenc (https://github.com/mattdesl/gifenc) the screenshot script uses; the package
// ships no types.
declare module 'gifenc' {
  export type Palette = number[][];
  export interface Encoder {
    writeFrame(index: Uint8Array, width: number, height: number, options?: { palette?: Palette; delay?: number; repeat?: number }): void;
    finish(): void;
    bytes(): Uint8Array;
  }
  /** Its CommonJS build, whose named exports Node's ESM loader cannot see: import the module object. */
  const gifenc: {
    GIFEncoder: () => Encoder;
    quantize: (rgba: Uint8Array | Uint8ClampedArray, maxColors: number, options?: { format?: 'rgb565' | 'rgb444' | 'rgba4444' }) => Palette;
    applyPalette: (rgba: Uint8Array | Uint8ClampedArray, palette: Palette, format?: 'rgb565' | 'rgb444' | 'rgba4444') => Uint8Array;
  };
  export default gifenc;
}
