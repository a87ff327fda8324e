// An emitter drawn as an arrow from its origin along its direction, and the handles that make it
// draggable: the base (and the shaft) to move it, the tip to aim it and set its speed.
import type { EmitterParams } from '../core/billow';
import { EDITOR_COLOURS } from './editor-colours';
import type { HitLayer, HitTarget } from './hit-layer';
import type { ViewTransform } from './view-transform';

/** An emitter arrow is as long as the distance its peaks travel in this many seconds. */
export const EMITTER_ARROW_SECONDS = 1;
/** Shortest arrow drawn (px), so a calm emitter stays visible and grabbable. */
export const MIN_ARROW_PX = 18;

/** Where an arrow's handles were drawn, in CSS pixels from the canvas's top left. */
export interface ArrowHandles {
  origin: [number, number];
  tip: [number, number];
}

/** Draws emitter `index` and registers its handles in `hits`. */
export function drawEmitterArrow(
  ctx: CanvasRenderingContext2D,
  t: ViewTransform,
  hits: HitLayer,
  emitter: EmitterParams,
  index: number,
  frameRate: number,
  hovered: HitTarget | undefined,
  selected: boolean,
): ArrowHandles {
  const [dx, dy] = emitter.direction;
  const norm = Math.hypot(dx, dy) || 1;
  const length = Math.max(MIN_ARROW_PX, t.toScreenLength(emitter.speed * frameRate * EMITTER_ARROW_SECONDS));
  const { x: x0, y: y0 } = t.toScreen(emitter.origin[0], emitter.origin[1]);
  // On screen (y down, the view maybe turned), per pixel of length.
  const direction = t.toScreenDirection(dx / norm, dy / norm);
  const ux = direction.x / t.scale;
  const uy = direction.y / t.scale;
  const x1 = x0 + ux * length;
  const y1 = y0 + uy * length;
  const head = 11;
  const hoveredHere = hovered?.index === index && hovered.kind.startsWith('emitter');
  const hoveredPart = hoveredHere ? hovered?.kind : undefined;
  const colour = selected ? EDITOR_COLOURS.emitterSelected : EDITOR_COLOURS.emitter;

  if (selected) {
    // A soft halo along the selected arrow, under it.
    ctx.strokeStyle = 'rgba(61,220,132,0.28)';
    ctx.lineWidth = 10;
    ctx.lineCap = 'round';
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1, y1);
    ctx.stroke();
  }
  ctx.strokeStyle = colour;
  ctx.fillStyle = hoveredPart === 'emitter-tip' ? EDITOR_COLOURS.hover : colour;
  ctx.lineWidth = hoveredHere ? 3.5 : 2.5;
  ctx.lineCap = 'round';
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1 - ux * head * 0.6, y1 - uy * head * 0.6);
  ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - ux * head - uy * head * 0.5, y1 - uy * head + ux * head * 0.5);
  ctx.lineTo(x1 - ux * head + uy * head * 0.5, y1 - uy * head - ux * head * 0.5);
  ctx.closePath();
  ctx.fill();
  ctx.beginPath();
  ctx.arc(x0, y0, hoveredPart === 'emitter-origin' ? 6.5 : 5, 0, Math.PI * 2);
  ctx.fillStyle = hoveredPart === 'emitter-origin' ? EDITOR_COLOURS.hover : EDITOR_COLOURS.background;
  ctx.fill();
  ctx.stroke();

  ctx.fillStyle = colour;
  ctx.font = selected ? '700 12px system-ui, sans-serif' : '600 11px system-ui, sans-serif';
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  ctx.fillText(`E${index + 1}`, x0 + 9, y0 - 10);

  // Handles; above peaks so they win when both are under the pointer. The shaft moves the arrow
  // like its base does, so a long arrow can be grabbed anywhere.
  hits.addCircle(x0, y0, 10, { kind: 'emitter-origin', index }, 10);
  hits.addCircle(x1, y1, 11, { kind: 'emitter-tip', index }, 11);
  for (let along = 18; along < length - 18; along += 12) {
    hits.addCircle(x0 + ux * along, y0 + uy * along, 6, { kind: 'emitter-origin', index }, 9);
  }
  return { origin: [x0, y0], tip: [x1, y1] };
}
