import { EDITOR_COLOURS } from './editor-colours';
import type { ViewTransform } from './view-transform';

/** Draws a bar of a round length (1 cm … 5 m) at least 60 px long, labelled, at the top right. */
export function drawScaleBar(ctx: CanvasRenderingContext2D, t: ViewTransform): void {
  const candidates = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5];
  const metres = candidates.find((m) => t.toScreenLength(m) >= 60) ?? 5;
  const px = t.toScreenLength(metres);
  // Top right: the legend takes the bottom left, and narrow panes have no room beside it.
  const x1 = t.width - 14;
  const x0 = x1 - px;
  const y = 30;
  ctx.strokeStyle = EDITOR_COLOURS.text;
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(x0, y - 4);
  ctx.lineTo(x0, y);
  ctx.lineTo(x1, y);
  ctx.lineTo(x1, y - 4);
  ctx.stroke();
  ctx.fillStyle = EDITOR_COLOURS.text;
  ctx.font = '11px system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'bottom';
  ctx.fillText(metres < 1 ? `${Math.round(metres * 100)} cm` : `${metres} m`, (x0 + x1) / 2, y - 5);
}
