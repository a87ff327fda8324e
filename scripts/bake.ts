// The headless bake: `npm run bake -- <link-or-params.json> --format glb|compact|pc2 --frames N
// --fps F -o FILE [--resolution N]`. A thin layer over web/src/export (the same code the app's export
// worker runs): parse arguments, load the core, read the recipe, export, write the files atomically.
import { rmSync } from 'node:fs';
import { readFile, rename, rm, stat, writeFile } from 'node:fs/promises';
import { basename, dirname, extname, join } from 'node:path';
import { parseArgs } from 'node:util';
import { Billow, BillowError, defaultParams, loadCore } from '../web/src/core/billow.js';
import type { Params } from '../web/src/core/billow.js';
import { EXPORT_FORMATS, exportAnimation } from '../web/src/export/export-animation.js';
import { readRecipe, RecipeError } from '../web/src/export/read-recipe.js';
import { ExportInputError } from '../web/src/export/types.js';
import type { ExportFormat, ExportResult } from '../web/src/export/types.js';

const USAGE = `usage: npm run bake -- <link-or-params.json> --format glb|compact|pc2 --frames N -o FILE
       [--fps F] [--start S] [--resolution N] [--error PERCENT] [--loop | --no-loop] [--avatar] [--no-quantize]

  <link-or-params.json>  an app link (http://localhost:5173/ = the default scene, …/#v=1&… as copied from the app)
                         or a params JSON file
  --format     glb (one morph target per frame), compact (SVD basis), pc2 (point cache + .obj beside it)
  --frames     number of frames to export (>= 1)
  --fps        playback rate (default: the recipe's frameRate)
  --start      first frame (default 0)
  --resolution target vertex count of the cape mesh (overrides the recipe)
  --error      compact: RMS error bound in percent of the largest offset (default 0.5)
  --loop       close the loop (last frame = first) and mark it; default: the recipe's setting
  --avatar     glb/compact: include the avatar's body capsules
  --no-quantize glb/compact: store morph targets as floats (for importers without KHR_mesh_quantization)
  -o, --output file to write`;

/** A problem with the command line or its input: printed without a stack trace. */
class UsageError extends Error {}

function number(name: string, value: string | undefined): number | undefined {
  if (value === undefined) return undefined;
  const x = Number(value);
  if (value.trim() === '' || !Number.isFinite(x)) throw new UsageError(`--${name} must be a number (got "${value}")`);
  return x;
}

async function main(argv: string[]): Promise<void> {
  let parsed;
  try {
    parsed = parseArgs({
      args: argv,
      allowPositionals: true,
      allowNegative: true,
      options: {
        format: { type: 'string' },
        frames: { type: 'string' },
        fps: { type: 'string' },
        start: { type: 'string' },
        resolution: { type: 'string' },
        error: { type: 'string' },
        loop: { type: 'boolean' },
        avatar: { type: 'boolean' },
        quantize: { type: 'boolean', default: true },
        output: { type: 'string', short: 'o' },
        help: { type: 'boolean', short: 'h' },
      },
    });
  } catch (error) {
    throw new UsageError((error as Error).message);
  }
  const { values, positionals } = parsed;
  if (values.help) {
    console.log(USAGE);
    return;
  }
  if (positionals.length !== 1) throw new UsageError('expected exactly one link or params file');
  const format = values.format;
  if (!format) throw new UsageError('--format is required');
  if (!EXPORT_FORMATS.includes(format as ExportFormat)) {
    throw new UsageError(`unknown format "${format}" (expected one of: ${EXPORT_FORMATS.join(', ')})`);
  }
  const frames = number('frames', values.frames);
  if (frames === undefined) throw new UsageError('--frames is required');
  if (!Number.isInteger(frames) || frames < 1) throw new UsageError(`--frames must be a whole number of at least 1 (got ${values.frames})`);
  const output = values.output;
  if (!output) throw new UsageError('-o FILE is required');
  const errorPercent = number('error', values.error);
  if (errorPercent !== undefined && !(errorPercent > 0 && errorPercent <= 100)) {
    throw new UsageError(`--error must be a percentage above 0 and at most 100 (got ${values.error})`);
  }

  // Fail before a long bake, not after it.
  const folder = dirname(output);
  const folderOk = await stat(folder).then(
    (st) => st.isDirectory(),
    () => false,
  );
  if (!folderOk) throw new UsageError(`the output folder ${folder} does not exist`);

  await loadCore().catch((error: Error) => {
    throw new UsageError(`cannot load the core (${error.message}); build it with \`npm run build:wasm\``);
  });
  const source = positionals[0];
  let text = source;
  if (!/^[a-z][a-z0-9+.-]*:\/\//i.test(source)) {
    text = await readFile(source, 'utf8').catch((error: NodeJS.ErrnoException) => {
      throw new UsageError(`cannot read params file ${source}: ${error.code === 'ENOENT' ? 'no such file' : error.message}`);
    });
  }
  const params = readRecipe(text, { defaults: defaultParams() }) as Params;
  const resolution = number('resolution', values.resolution);
  if (resolution !== undefined) params.resolution = resolution;

  const billow = new Billow(params);
  let result: ExportResult;
  try {
    const progress = process.stderr.isTTY
      ? (p: { phase: string; done: number; total: number }) =>
          process.stderr.write(`\r${p.phase} ${Math.round((100 * p.done) / p.total)}%   `)
      : undefined;
    result = await exportAnimation(billow, {
      format: format as ExportFormat,
      frameCount: frames,
      fps: number('fps', values.fps),
      startFrame: number('start', values.start) ?? 0,
      loop: values.loop,
      avatar: values.avatar ?? false,
      quantize: values.quantize,
      relativeError: errorPercent === undefined ? undefined : errorPercent / 100,
      baseName: basename(output, extname(output)),
      params: billow.params,
      onProgress: progress,
    });
    if (progress) process.stderr.write('\r\x1b[K');
  } finally {
    billow.dispose();
  }

  // The first file goes to FILE; the rest (the OBJ of a PC2 export) beside it, same name.
  const paths = result.files.map((file, i) =>
    i === 0 ? output : join(dirname(output), `${basename(output, extname(output))}${extname(file.name)}`),
  );
  await writeAtomically(
    paths,
    result.files.map((f) => f.bytes),
  );

  const error =
    result.format === 'pc2'
      ? "exact (the core's float32 positions)"
      : `RMS ${mm(result.error.rms)}, max ${mm(result.error.max)}${result.error.bound !== undefined ? ` (bound ${mm(result.error.bound)})` : ''}`;
  const targets =
    result.morphTargets !== undefined ? `, ${result.morphTargets} morph targets${result.quantized ? ' (quantised)' : ''}` : '';
  for (let i = 0; i < paths.length; i++) console.log(`wrote ${paths[i]} (${result.files[i].bytes.length} bytes)`);
  console.log(
    `${result.format}: ${result.vertexCount} vertices, ${result.frameCount} frames at ${result.fps} fps${result.loop ? ', looping' : ''}` +
      `${targets}, ${result.byteLength} bytes, error ${error}`,
  );
}

function mm(metres: number): string {
  return `${(metres * 1000).toPrecision(3)} mm`;
}

/** Temporary files being written, removed if the bake is interrupted (Ctrl-C) meanwhile. */
const pending = new Set<string>();
for (const signal of ['SIGINT', 'SIGTERM'] as const) {
  process.on(signal, () => {
    for (const temp of pending) rmSync(temp, { force: true });
    console.error(`bake: interrupted (${signal}); nothing written`);
    process.exit(130);
  });
}

/** Writes every file to a temporary name first and renames only when all are written: no partial output. */
async function writeAtomically(paths: string[], contents: Uint8Array[]): Promise<void> {
  const temps = paths.map((p) => join(dirname(p), `.${basename(p)}.${process.pid}.tmp`));
  for (const temp of temps) pending.add(temp);
  try {
    for (let i = 0; i < paths.length; i++) await writeFile(temps[i], contents[i]);
    for (let i = 0; i < paths.length; i++) await rename(temps[i], paths[i]);
  } catch (error) {
    await Promise.all(temps.map((t) => rm(t, { force: true })));
    throw new UsageError(`cannot write ${paths.join(', ')}: ${(error as Error).message}`);
  } finally {
    for (const temp of temps) pending.delete(temp);
  }
}

main(process.argv.slice(2)).catch((error: unknown) => {
  const known =
    error instanceof UsageError || error instanceof RecipeError || error instanceof BillowError || error instanceof ExportInputError;
  const e = error instanceof Error ? error : new Error(String(error));
  console.error(`bake: ${known ? e.message : (e.stack ?? e.message)}`);
  if (error instanceof UsageError && /required|expected exactly|unknown|Unknown option/.test(error.message)) console.error(`\n${USAGE}`);
  process.exitCode = 1;
});
