// The headless bake: `npm run bake -- <link-or-params.json|scene.billow.zip> [--cape FILE] [--avatar
// FILE] --format glb|compact|pc2|usd|vat --frames N -o FILE`. A thin layer over web/src/export and
// web/src/import (the same code the app and its export worker run): parse arguments, load the core,
// read the recipe and the imports, set the scene up (applyScene), export, write the files atomically.
// Interruptible: the bake yields to the event loop after every frame, so SIGINT or SIGTERM stops it
// at once and removes any temporary file; nothing is written until every file is complete.
import { randomUUID } from 'node:crypto';
import { existsSync, rmSync } from 'node:fs';
import { readFile, rename, rm, stat, writeFile } from 'node:fs/promises';
import { basename, dirname, extname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { BillowError, defaultParams, loadCore } from '../web/src/core/billow.js';
import type { Params } from '../web/src/core/billow.js';
import { EXPORT_FORMATS, exportAnimation } from '../web/src/export/export-animation.js';
import {
  MAX_EXPORT_FPS,
  MAX_EXPORT_FRAME_INDEX,
  MAX_EXPORT_FRAMES,
  MAX_EXPORT_VERTEX_FRAMES,
  MIN_EXPORT_FPS,
} from '../web/src/export/export-limits.js';
import { readRecipe, RecipeError } from '../web/src/export/read-recipe.js';
import { ExportInputError } from '../web/src/export/types.js';
import type { CapeSource, ExportFile, ExportFormat, ExportResult } from '../web/src/export/types.js';
import { capeSource, openScene } from '../web/src/import/apply-scene.js';
import type { SceneImports } from '../web/src/import/apply-scene.js';
import { ImportError } from '../web/src/import/imported-mesh.js';
import type { ImportedMesh } from '../web/src/import/imported-mesh.js';
import { readMeshFile } from '../web/src/import/read-mesh-file.js';
import type { SourceFile } from '../web/src/import/read-mesh-file.js';
import { readScene } from '../web/src/import/scene-file.js';
import { sha256Hex } from '../web/src/import/sha256.js';
import { decodeLink } from '../web/src/links/decode-link.js';
import type { LinkImport, LinkImports } from '../web/src/links/link-imports.js';

const USAGE = `usage: npm run bake -- <link-or-params.json> --format glb|compact|pc2|usd|vat --frames N -o FILE
       [--cape FILE [--cape-mesh N|NAME] [--uv-scale S]] [--avatar FILE [--avatar-mesh N|NAME]] [--clip NAME]
       [--fps F] [--start S] [--resolution N] [--error PERCENT] [--loop | --no-loop] [--with-mannequin] [--no-quantize]
       npm run bake -- scene.billow.zip --format glb|compact|pc2|usd|vat --frames N -o FILE [options above but the imports]

  <link-or-params.json>  an app link (http://localhost:5173/ = the default scene, …/#v=1&… as copied from the app)
                         or a params JSON file
  scene.billow.zip       a scene saved by the app: its link, imported files and paints
  --cape       the cape: a .glb, .gltf (its .bin and textures beside it) or .obj with UVs; the export keeps
               its vertex count and order, UVs, node name, material and transform
  --cape-mesh  which mesh of the cape's file, by index (from 0) or name (default: the link's, or the only one)
  --uv-scale   metres per UV unit of the cape (default: the median ratio of 3D to UV edge lengths)
  --avatar     the avatar: a .glb, .gltf or .obj in its bind pose, replacing the mannequin; the cape stays
               outside it. Alone, the default cape is fitted to its shoulders. Pins are the app's defaults:
               where the cape lies on the avatar's shoulders, else the pattern's top band
  --avatar-mesh which mesh of the avatar's file, by index or name
  --clip       the clip the character plays (default: the recipe's): one of a skinned avatar's own clips
               (its file's animations, on its skeleton), or Walk for the mannequin; "" stands
  --format     glb (one morph target per frame), compact (SVD basis), pc2 (point cache + .obj beside it),
               usd (a .usda with time-sampled points),
               vat (vertex animation textures: FILE (.glb) and, named from its base beside it,
               -position.png/.exr, -normal.png/.exr, .json, -remap_info.json)
  --frames     number of frames to export, 1 to ${MAX_EXPORT_FRAMES}; at most ${MAX_EXPORT_VERTEX_FRAMES} vertices × frames
  --fps        playback rate, ${MIN_EXPORT_FPS} to ${MAX_EXPORT_FPS} (default: the recipe's frameRate)
  --start      first frame (default 0); start + frames at most ${MAX_EXPORT_FRAME_INDEX + 1}
  --resolution target vertex count of the cape mesh (overrides the recipe)
  --error      compact: RMS error bound in percent of the largest offset (default 0.5)
  --loop       close the loop (last frame = first) and mark it; default: the recipe's setting
  --with-mannequin glb/compact/usd: include the mannequin's body capsules (not with --avatar: the user's
               avatar is already in the user's scene, so it is not written again)
  --no-quantize glb/compact: store morph targets as floats (for importers without KHR_mesh_quantization)
  -o, --output file to write; a pc2 export also writes its .obj beside it (same name)
  --force      replace output files that exist (without it, an existing file is an error, checked before baking)

  Ctrl-C (SIGINT) or SIGTERM stops the bake within a frame and leaves no file.`;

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
        cape: { type: 'string' },
        'cape-mesh': { type: 'string' },
        'uv-scale': { type: 'string' },
        avatar: { type: 'string' },
        'avatar-mesh': { type: 'string' },
        clip: { type: 'string' },
        'with-mannequin': { type: 'boolean' },
        quantize: { type: 'boolean', default: true },
        output: { type: 'string', short: 'o' },
        force: { type: 'boolean' },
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
  const fps = number('fps', values.fps);
  const start = number('start', values.start) ?? 0;
  // The export's own bounds (export-limits.ts), checked before anything is read or baked.
  if (!Number.isInteger(frames) || frames < 1 || frames > MAX_EXPORT_FRAMES) {
    throw new UsageError(`--frames must be a whole number from 1 to ${MAX_EXPORT_FRAMES} (got ${values.frames})`);
  }
  if (!Number.isInteger(start) || start < 0) throw new UsageError(`--start must be a whole number of at least 0 (got ${values.start})`);
  if (start + frames - 1 > MAX_EXPORT_FRAME_INDEX) {
    throw new UsageError(`--start + --frames must be at most ${MAX_EXPORT_FRAME_INDEX + 1} (got ${values.start} + ${values.frames})`);
  }
  if (fps !== undefined && !(fps >= MIN_EXPORT_FPS && fps <= MAX_EXPORT_FPS)) {
    throw new UsageError(`--fps must be a number from ${MIN_EXPORT_FPS} to ${MAX_EXPORT_FPS} (got ${values.fps})`);
  }
  const output = values.output;
  if (!output) throw new UsageError('-o FILE is required');
  const paths = outputPaths(output, format as ExportFormat);
  const inputs = [positionals[0], values.cape, values.avatar].filter((p): p is string => p !== undefined).map((p) => resolve(p));
  for (const path of paths) {
    if (inputs.includes(resolve(path))) throw new UsageError(`the export would overwrite its input ${path}`);
  }
  if (!values.force) {
    const existing = paths.filter((p) => existsSync(p));
    if (existing.length > 0)
      throw new UsageError(
        `${existing.join(', ')} ${existing.length === 1 ? 'already exists' : 'already exist'}; give --force to replace ${existing.length === 1 ? 'it' : 'them'}`,
      );
  }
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
  const uvScale = number('uv-scale', values['uv-scale']);
  if (uvScale !== undefined && !(uvScale > 0)) throw new UsageError(`--uv-scale must be above 0 (got ${values['uv-scale']})`);
  if (values['with-mannequin'] && values.avatar !== undefined) {
    throw new UsageError('--with-mannequin adds the mannequin, which --avatar replaces; give one of them');
  }
  const source = positionals[0];
  const { params, scene } = await readInput(source, {
    cape: values.cape,
    capeMesh: values['cape-mesh'],
    uvScale,
    avatar: values.avatar,
    avatarMesh: values['avatar-mesh'],
  });
  const resolution = number('resolution', values.resolution);
  if (resolution !== undefined) params.resolution = resolution;
  if (values.clip !== undefined) params.clip = values.clip;

  const { billow, applied } = openBakeScene(params, scene, values.clip !== undefined);
  let result: ExportResult;
  try {
    if (applied.rig && 'problem' in applied.rig) console.error(`bake: ${applied.rig.problem}`);
    const capeSourceOfScene: CapeSource | undefined = scene.cape ? capeSource(scene.cape.mesh, applied.cape ?? undefined) : undefined;
    for (const notice of applied.cape?.notices ?? []) console.error(`bake: ${notice}`);
    // A terminal sees the percentage; a log (or a process manager) one line once the bake is under way.
    let started = false;
    const progress = (p: { phase: string; done: number; total: number }) => {
      if (process.stderr.isTTY) process.stderr.write(`\r${p.phase} ${Math.round((100 * p.done) / p.total)}%   `);
      else if (!started) console.error(`bake: baking ${frames} frames of ${billow.vertexCount} vertices`);
      started = true;
    };
    result = await exportAnimation(billow, {
      format: format as ExportFormat,
      frameCount: frames,
      fps,
      startFrame: start,
      loop: values.loop,
      avatar: values['with-mannequin'] ?? false,
      quantize: values.quantize,
      relativeError: errorPercent === undefined ? undefined : errorPercent / 100,
      baseName: basename(output, extname(output)),
      params: billow.params,
      source: capeSourceOfScene,
      onProgress: progress,
      signal: interrupt.signal,
      // A yield after every frame: a signal is handled within one frame's time.
      chunkFrames: 1,
    });
    if (process.stderr.isTTY) process.stderr.write('\r\x1b[K');
  } finally {
    billow.dispose();
  }

  await writeAtomically(paths, result.files, values.force ?? false);

  const error =
    result.format === 'pc2' || result.format === 'usd'
      ? "exact (the core's float32 positions)"
      : `RMS ${mm(result.error.rms)}, max ${mm(result.error.max)}${result.error.bound !== undefined ? ` (bound ${mm(result.error.bound)})` : ''}` +
        (result.format === 'vat' ? ' (the 16-bit PNG; the EXR is float32)' : '');
  const targets =
    result.morphTargets !== undefined ? `, ${result.morphTargets} morph targets${result.quantized ? ' (quantised)' : ''}` : '';
  for (let i = 0; i < paths.length; i++) console.log(`wrote ${paths[i]} (${result.files[i].bytes.length} bytes)`);
  console.log(
    `${result.format}: ${result.vertexCount} vertices, ${result.frameCount} frames at ${result.fps} fps${result.loop ? ', looping' : ''}` +
      `${targets}, ${result.byteLength} bytes, error ${error}` +
      (result.normalError ? `, normals RMS ${result.normalError.rms.toFixed(2)}°, max ${result.normalError.max.toFixed(1)}°` : ''),
  );
}

/** The core for the scene (openScene); a clip the body lacks is a usage error naming the clips it has. */
function openBakeScene(params: Params, scene: SceneImports, clipFromCommandLine: boolean): ReturnType<typeof openScene> {
  try {
    return openScene(params, scene);
  } catch (error) {
    if (error instanceof BillowError && error.field === 'clip') {
      throw new UsageError(clipFromCommandLine ? `--clip ${params.clip}: ${error.message}` : `the recipe's clip: ${error.message}`);
    }
    throw error;
  }
}

/** The command line's imports: a file and which of its meshes, for the cape and the avatar. */
interface ImportArguments {
  cape?: string;
  capeMesh?: string;
  uvScale?: number;
  avatar?: string;
  avatarMesh?: string;
}

/**
 * The recipe and the imports: from a scene file (its link, files and paints), or from a link or
 * params file with the imports named on the command line. Every file is read, and every mesh
 * checked, before the core is set up: a bad file fails the bake before anything is baked.
 */
async function readInput(source: string, args: ImportArguments): Promise<{ params: Params; scene: SceneImports }> {
  const isLink = /^[a-z][a-z0-9+.-]*:\/\//i.test(source);
  const bytes = isLink
    ? null
    : await readFile(source).catch((error: NodeJS.ErrnoException) => {
        throw new UsageError(`cannot read params file ${source}: ${error.code === 'ENOENT' ? 'no such file' : error.message}`);
      });
  if (bytes !== null && isZip(bytes)) {
    if (args.cape !== undefined || args.avatar !== undefined || args.capeMesh !== undefined || args.avatarMesh !== undefined) {
      throw new UsageError('a scene file brings its own cape and avatar; --cape, --avatar and their meshes go with a link');
    }
    return readSceneInput(source, bytes, args.uvScale);
  }
  const text = bytes === null ? source : new TextDecoder().decode(bytes);
  const params = readRecipe(text, { defaults: defaultParams() }) as Params;
  const named = isLink ? linkImports(source) : {};
  const scene: SceneImports = {};
  if (args.cape !== undefined) {
    const mesh = await readMesh(args.cape, 'cape', args.capeMesh, named.cape);
    scene.cape = { mesh, uvScale: args.uvScale ?? null, paint: null };
  } else if (named.cape) {
    throw new UsageError(`the link names a cape (${describe(named.cape)}); give its file with --cape FILE`);
  } else if (args.capeMesh !== undefined || args.uvScale !== undefined) {
    throw new UsageError('--cape-mesh and --uv-scale go with --cape FILE');
  }
  if (args.avatar !== undefined) scene.avatar = await readMesh(args.avatar, 'avatar', args.avatarMesh, named.avatar);
  else if (named.avatar) throw new UsageError(`the link names an avatar (${describe(named.avatar)}); give its file with --avatar FILE`);
  else if (args.avatarMesh !== undefined) throw new UsageError('--avatar-mesh goes with --avatar FILE');
  return { params, scene };
}

function isZip(bytes: Uint8Array): boolean {
  return bytes.length >= 4 && bytes[0] === 0x50 && bytes[1] === 0x4b && bytes[2] === 0x03 && bytes[3] === 0x04;
}

function describe(use: LinkImport): string {
  return `${use.name ?? 'a file'}, SHA-256 ${use.sha256.slice(0, 12)}…`;
}

/** The imports a link names (its cape= and avatar= keys), if any. */
function linkImports(link: string): LinkImports {
  const hash = new URL(link).hash.replace(/^#/, '');
  if (!new URLSearchParams(hash).has('v')) return {};
  return decodeLink(hash, { defaults: defaultParams() }).imports ?? {};
}

/** A scene file's link, and its cape and avatar with the choices and paints saved for them. */
async function readSceneInput(
  path: string,
  bytes: Uint8Array,
  uvScale: number | undefined,
): Promise<{ params: Params; scene: SceneImports }> {
  const read = await readScene(bytes);
  if (!read.ok) throw new UsageError(read.message);
  const { link, imports, records } = read.scene;
  const params = readRecipe(`http://localhost/#${link}`, { defaults: defaultParams() }) as Params;
  const record = (use: LinkImport) => {
    const found = records.find((r) => r.sha256 === use.sha256);
    if (!found) throw new UsageError(`${path} names ${describe(use)} but does not hold it`);
    return found;
  };
  const scene: SceneImports = {};
  if (imports.cape) {
    const r = record(imports.cape);
    const mesh = pickMesh((await readMeshFile([{ name: r.fileName, bytes: r.bytes }])).meshes, r.fileName, String(imports.cape.mesh));
    scene.cape = { mesh, uvScale: uvScale ?? r.cape?.uvScale ?? null, paint: r.cape?.paint ?? null };
  }
  if (imports.avatar) {
    const r = record(imports.avatar);
    scene.avatar = pickMesh((await readMeshFile([{ name: r.fileName, bytes: r.bytes }])).meshes, r.fileName, String(imports.avatar.mesh));
  }
  return { params, scene };
}

/**
 * Reads a mesh file named on the command line (a .gltf with the files its buffers and images name,
 * from its folder) and picks one mesh: by `choice`, else the link's, else the only one.
 */
async function readMesh(
  path: string,
  kind: 'cape' | 'avatar',
  choice: string | undefined,
  named: LinkImport | undefined,
): Promise<ImportedMesh> {
  const bytes = await readFile(path).catch((error: NodeJS.ErrnoException) => {
    throw new UsageError(`cannot read the ${kind} ${path}: ${error.code === 'ENOENT' ? 'no such file' : error.message}`);
  });
  if (named) {
    const hash = await sha256Hex(bytes);
    if (hash !== named.sha256) {
      throw new UsageError(`${path} is not the ${kind} the link names (${describe(named)}): its SHA-256 is ${hash.slice(0, 12)}…`);
    }
  }
  const files: SourceFile[] = [{ name: basename(path), bytes }, ...(await gltfResources(path, bytes))];
  const read = await readMeshFile(files);
  return pickMesh(read.meshes, read.fileName, choice ?? (named ? String(named.mesh) : undefined));
}

/** The external files (buffers, images) a .gltf names by relative URI, read from beside it when present. */
async function gltfResources(path: string, bytes: Uint8Array): Promise<SourceFile[]> {
  if (!/\.gltf$/i.test(path)) return [];
  let json: { buffers?: { uri?: unknown }[]; images?: { uri?: unknown }[] };
  try {
    json = JSON.parse(new TextDecoder().decode(bytes)) as typeof json;
  } catch {
    return []; // the reader names the problem
  }
  const uris = [...(json.buffers ?? []), ...(json.images ?? [])]
    .map((entry) => entry?.uri)
    .filter((uri): uri is string => typeof uri === 'string' && !uri.startsWith('data:') && !/^[a-z][a-z0-9+.-]*:/i.test(uri));
  const files: SourceFile[] = [];
  for (const uri of new Set(uris)) {
    const name = decodeURIComponent(uri);
    // A missing file is left to the reader, whose message names it.
    const data = await readFile(join(dirname(path), name)).catch(() => null);
    if (data !== null) files.push({ name, bytes: data });
  }
  return files;
}

/** One mesh of a file, by index or name; the only mesh when no choice is given. */
function pickMesh(meshes: ImportedMesh[], fileName: string, choice: string | undefined): ImportedMesh {
  const list = () => meshes.map((m, i) => `${i}: ${m.name} (${m.positions.length / 3} vertices)`).join(', ');
  if (choice === undefined) {
    if (meshes.length === 1) return meshes[0];
    throw new UsageError(`${fileName} has ${meshes.length} meshes; pick one by index or name (${list()})`);
  }
  const index = /^\d+$/.test(choice) ? Number(choice) : meshes.findIndex((m) => m.name === choice);
  const mesh = meshes[index];
  if (mesh === undefined) throw new UsageError(`${fileName} has no mesh "${choice}" (it has ${list()})`);
  return mesh;
}

function mm(metres: number): string {
  return `${(metres * 1000).toPrecision(3)} mm`;
}

/**
 * Files a format writes beyond the first (which goes to -o FILE), by extension: each goes beside
 * FILE under the same name. A format writing more than one file lists them here, so their names
 * are checked before baking.
 */
const COMPANION_FILES: Partial<Record<ExportFormat, string[]>> = {
  pc2: ['.obj'],
  vat: ['-position.png', '-position.exr', '-normal.png', '-normal.exr', '.json', '-remap_info.json'],
};

/**
 * The paths an export writes: -o FILE first, then its companions. Refused when two of them are
 * one file (`--format pc2 -o cape.obj`: the cache's OBJ would replace the cache itself), compared
 * without case, as a case-insensitive file system would.
 */
function outputPaths(output: string, format: ExportFormat): string[] {
  const stem = join(dirname(output), basename(output, extname(output)));
  const paths = [output, ...(COMPANION_FILES[format] ?? []).map((ext) => `${stem}${ext}`)];
  const seen = new Map<string, string>();
  for (const path of paths) {
    const key = resolve(path).toLowerCase();
    const other = seen.get(key);
    if (other !== undefined) {
      throw new UsageError(
        `a ${format} export writes ${paths.map((p) => basename(p)).join(' and ')}; ${basename(other)} and ${basename(path)} are the same file: give -o a name ending in another extension, e.g. ${basename(stem)}.${format}`,
      );
    }
    seen.set(key, path);
  }
  return paths;
}

/** Aborted by SIGINT or SIGTERM: the bake stops at its next frame. */
const interrupt = new AbortController();
/** Temporary files being written, removed if the bake is interrupted meanwhile. */
const pending = new Set<string>();
for (const signal of ['SIGINT', 'SIGTERM'] as const) {
  process.on(signal, () => {
    interrupt.abort();
    for (const temp of pending) rmSync(temp, { force: true });
    console.error(`bake: interrupted (${signal}); nothing written`);
    // 128 + the signal's number, as a shell reports a process a signal stopped.
    process.exit(signal === 'SIGINT' ? 130 : 143);
  });
}

/**
 * Writes each file to a fresh temporary name beside its target (created exclusively, `wx`, with a
 * random name, so no other file is ever written through), then renames them all once every one
 * is complete: the outputs appear whole or not at all. Without `force` an output that appeared
 * meanwhile is not replaced.
 */
async function writeAtomically(paths: string[], files: ExportFile[], force: boolean): Promise<void> {
  if (files.length !== paths.length || files.some((file, i) => i > 0 && extname(file.name) !== extname(paths[i]))) {
    throw new Error(`the export wrote ${files.map((f) => f.name).join(', ')}, not the files its format lists (COMPANION_FILES)`);
  }
  const temps = paths.map((p) => join(dirname(p), `.${basename(p)}.${randomUUID()}.tmp`));
  try {
    for (let i = 0; i < paths.length; i++) {
      pending.add(temps[i]);
      await writeFile(temps[i], files[i].bytes, { flag: 'wx', mode: 0o644 });
    }
    if (!force) {
      const existing = paths.filter((p) => existsSync(p));
      if (existing.length > 0) throw new Error(`${existing.join(', ')} appeared while baking; give --force to replace it`);
    }
    for (let i = 0; i < paths.length; i++) {
      await rename(temps[i], paths[i]);
      pending.delete(temps[i]);
    }
  } catch (error) {
    await Promise.all(temps.map((t) => rm(t, { force: true })));
    throw new UsageError(`cannot write ${paths.join(', ')}: ${(error as Error).message}`);
  } finally {
    for (const temp of temps) pending.delete(temp);
  }
}

main(process.argv.slice(2)).catch((error: unknown) => {
  const known =
    error instanceof UsageError ||
    error instanceof RecipeError ||
    error instanceof BillowError ||
    error instanceof ExportInputError ||
    error instanceof ImportError;
  const e = error instanceof Error ? error : new Error(String(error));
  console.error(`bake: ${known ? e.message : (e.stack ?? e.message)}`);
  if (error instanceof UsageError && /required|expected exactly|unknown|Unknown option/.test(error.message)) console.error(`\n${USAGE}`);
  process.exitCode = 1;
});
