// The editor's palette, shared by its static and live layers.
export const EDITOR_COLOURS = {
  background: '#14161b',
  grid: 'rgba(255,255,255,0.045)',
  patternFill: 'rgba(255,255,255,0.035)',
  pinned: 'rgba(110,150,255,0.38)',
  wire: 'rgba(255,148,56,0.34)',
  outline: '#ff9438',
  cellEdge: '#3ddc84',
  peak: '#4ea1ff',
  peakFill: 'rgba(78,161,255,0.09)',
  valley: '#8cc4ff',
  emitter: '#3ddc84',
  emitterSelected: '#b6ffd6',
  keyedTrail: 'rgba(61,220,132,0.35)',
  /** A peak's edit: solid at the edited frame, dashed within its blend. */
  crestEdit: '#ffc857',
  /** The selected peak's outline and its weight handle. */
  crestSelected: '#ffe9b3',
  hover: '#ffffff',
  text: '#c9ced8',
};
