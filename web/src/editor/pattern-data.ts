// What the editor keeps of the core between calls. These are copies: a view into the wasm memory
// would not survive the next call into the core.
import type { EmitterParams } from '../core/billow';
import type { FrameReadout, TemplateReadout } from '../core/core-readout';
import type { Bounds } from './view-transform';
import { uniqueEdges } from './wireframe';

/** The template's pattern: the mesh in material space, its outline and its deformability. */
export interface PatternTemplate {
  uvs: Float32Array;
  edges: Uint32Array;
  boundary: Float32Array[];
  bounds: Bounds;
  deformability: Float32Array;
  indices: Uint32Array;
}

/** The frame shown: its peaks, power diagram and valleys, and the emitters that made them. */
export interface PatternFrame {
  peaks: Float32Array;
  /** Per peak of `peaks`: its key in its stream and its life (FrameReadout.peakKeys). */
  peakKeys: Float64Array;
  cellEdges: Float32Array;
  valleys: Float32Array;
  emitters: EmitterParams[];
  frameRate: number;
}

export function readPatternTemplate(billow: TemplateReadout): PatternTemplate {
  const indices = billow.indices();
  return {
    uvs: billow.uvs(),
    indices,
    edges: uniqueEdges(indices, billow.vertexCount),
    boundary: billow.boundary(),
    bounds: billow.patternBounds(),
    deformability: billow.deformability(),
  };
}

export function readPatternFrame(billow: FrameReadout, emitters: EmitterParams[], frameRate: number): PatternFrame {
  return {
    peaks: billow.peaks(),
    peakKeys: billow.peakKeys(),
    cellEdges: billow.cellEdges(),
    valleys: billow.valleys(),
    emitters,
    frameRate,
  };
}
