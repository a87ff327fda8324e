// The tooltip over the pattern: what the hovered peak or emitter is, in numbers.
import type { HitTarget } from './hit-layer';
import type { PatternFrame } from './pattern-data';
import { PEAK_STRIDE } from '../core/core-readout';
import { ROUND_RATIO } from './draw-live-layer';

/**
 * Fills `tooltip` for the hovered target and places it beside the pointer, inside the canvas of
 * `width` × `height` CSS pixels; hides it when nothing that has one is hovered.
 */
export function showTooltip(
  tooltip: HTMLElement,
  frame: PatternFrame | undefined,
  hovered: HitTarget | undefined,
  pointer: { x: number; y: number } | undefined,
  width: number,
  height: number,
): void {
  const rows = frame && hovered ? tooltipRows(frame, hovered) : undefined;
  if (!rows || !pointer) {
    tooltip.hidden = true;
    return;
  }
  tooltip.replaceChildren(...rows);
  tooltip.hidden = false;
  const x = Math.min(pointer.x + 14, width - tooltip.offsetWidth - 6);
  const y = Math.min(pointer.y + 14, height - tooltip.offsetHeight - 6);
  tooltip.style.transform = `translate(${Math.round(x)}px, ${Math.round(y)}px)`;
}

function tooltipRows(frame: PatternFrame, target: HitTarget): HTMLElement[] | undefined {
  if (target.kind === 'peak') {
    const i = target.index * PEAK_STRIDE;
    if (i + PEAK_STRIDE > frame.peaks.length) return undefined;
    const ridge = Math.hypot(frame.peaks[i + 5], frame.peaks[i + 6]);
    return [
      row('Peak', `emitter ${Math.round(frame.peaks[i + 4]) + 1}`),
      row('Height', formatLength(frame.peaks[i + 2])),
      row('Weight', formatLength(frame.peaks[i + 3])),
      ...(ridge > ROUND_RATIO ? [row('Ridge', `× ${ridge.toFixed(2)}`)] : []),
    ];
  }
  if (target.kind.startsWith('emitter')) {
    const e = frame.emitters[target.index];
    if (!e) return undefined;
    return [
      row('Emitter', `${target.index + 1}`),
      row('Speed', `${formatLength(e.speed * frame.frameRate)}/s`),
      row('Spacing', formatLength(e.spacing)),
    ];
  }
  return undefined;
}

function row(label: string, value: string): HTMLElement {
  const div = document.createElement('div');
  const l = document.createElement('span');
  l.className = 'tooltip-label';
  l.textContent = label;
  const v = document.createElement('span');
  v.className = 'tooltip-value';
  v.textContent = value;
  div.append(l, v);
  return div;
}

/** Metres as centimetres with one decimal ("4.2 cm"): the scale of crests on a cape. */
function formatLength(metres: number): string {
  return `${(metres * 100).toFixed(1)} cm`;
}
