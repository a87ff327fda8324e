// The editor's static layer: background, grid, the pattern with its pinned cloth, its wireframe and
// its outline. It changes only with pan, zoom, resize, the template or the pinning, so the editor
// caches it in an offscreen canvas rather than stroke every mesh edge each frame.
import { EDITOR_COLOURS } from './editor-colours';
import type { EditorLayers } from './editor-layers';
import type { PatternTemplate } from './pattern-data';
import type { ViewTransform } from './view-transform';

/** Redraws the whole of `canvas` (device pixels, `dpr` per CSS pixel). */
export function drawStaticLayer(
  canvas: HTMLCanvasElement,
  t: ViewTransform,
  dpr: number,
  template: PatternTemplate | undefined,
  layers: EditorLayers,
): void {
  const ctx = canvas.getContext('2d');
  if (!ctx) return;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = EDITOR_COLOURS.background;
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  drawGrid(ctx, t);
  if (!template) return;

  // Work in metres for the mesh: one path, one stroke, whatever the vertex count.
  const [a, b, c, d, e, f] = t.canvasMatrix(dpr);
  ctx.setTransform(a, b, c, d, e, f);
  const px = 1 / (t.scale * dpr);

  const outline = new Path2D();
  for (const loop of template.boundary) {
    for (let i = 0; i + 1 < loop.length; i += 2) {
      if (i === 0) outline.moveTo(loop[i], loop[i + 1]);
      else outline.lineTo(loop[i], loop[i + 1]);
    }
    outline.closePath();
  }
  ctx.fillStyle = EDITOR_COLOURS.patternFill;
  ctx.fill(outline, 'evenodd');

  // Pinned cloth (k < 1) is tinted: the cape cannot move there (docs/model.md §5).
  const { uvs, indices, deformability: k } = template;
  ctx.fillStyle = EDITOR_COLOURS.pinned;
  for (let i = 0; layers.pinning && i + 2 < indices.length; i += 3) {
    const i0 = indices[i];
    const i1 = indices[i + 1];
    const i2 = indices[i + 2];
    const stiffness = 1 - (k[i0] + k[i1] + k[i2]) / 3;
    if (stiffness <= 0.02) continue;
    ctx.globalAlpha = Math.min(1, stiffness);
    ctx.beginPath();
    ctx.moveTo(uvs[2 * i0], uvs[2 * i0 + 1]);
    ctx.lineTo(uvs[2 * i1], uvs[2 * i1 + 1]);
    ctx.lineTo(uvs[2 * i2], uvs[2 * i2 + 1]);
    ctx.fill();
  }
  ctx.globalAlpha = 1;

  const wire = new Path2D();
  const { edges } = template;
  for (let i = 0; i + 1 < edges.length; i += 2) {
    const p = edges[i];
    const q = edges[i + 1];
    wire.moveTo(uvs[2 * p], uvs[2 * p + 1]);
    wire.lineTo(uvs[2 * q], uvs[2 * q + 1]);
  }
  ctx.strokeStyle = EDITOR_COLOURS.wire;
  ctx.lineWidth = 0.75 * px;
  if (layers.mesh) ctx.stroke(wire);

  ctx.strokeStyle = EDITOR_COLOURS.outline;
  ctx.lineWidth = 1.6 * px;
  ctx.stroke(outline);
}

function drawGrid(ctx: CanvasRenderingContext2D, t: ViewTransform): void {
  // 10 cm grid, or 1 m when zoomed far out, so lines never crowd closer than ~12 px.
  const spacing = t.scale * 0.1 >= 12 ? 0.1 : 1;
  // In the view frame: the grid stays square to the canvas when the pattern is turned.
  const topLeft = t.toViewAt(0, 0);
  const bottomRight = t.toViewAt(t.width, t.height);
  ctx.strokeStyle = EDITOR_COLOURS.grid;
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let u = Math.ceil(topLeft.p / spacing) * spacing; u <= bottomRight.p; u += spacing) {
    const x = Math.round(t.toScreenX(u)) + 0.5;
    ctx.moveTo(x, 0);
    ctx.lineTo(x, t.height);
  }
  for (let v = Math.ceil(bottomRight.q / spacing) * spacing; v <= topLeft.q; v += spacing) {
    const y = Math.round(t.toScreenY(v)) + 0.5;
    ctx.moveTo(0, y);
    ctx.lineTo(t.width, y);
  }
  ctx.stroke();
}
