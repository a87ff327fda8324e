// The bake command as a process manager or a careless command line meets it: a signal mid-bake
// stops it and leaves no file, output names that collide or exist are refused before baking,
// --force replaces, and the frame range's bounds are named.
import { execFile, spawn } from 'node:child_process';
import { mkdtemp, readdir, readFile, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { promisify } from 'node:util';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { MAX_EXPORT_VERTEX_FRAMES } from '../src/export/export-limits.js';

const run = promisify(execFile);
const root = resolve(import.meta.dirname, '../..');
const LINK = 'http://localhost:5173/';

interface Outcome {
  code: number | null;
  signal: NodeJS.Signals | null;
  stdout: string;
  stderr: string;
}

async function bake(...args: string[]): Promise<Outcome> {
  try {
    const { stdout, stderr } = await run(process.execPath, ['--import', 'tsx', 'scripts/bake.ts', ...args], { cwd: root });
    return { code: 0, signal: null, stdout, stderr };
  } catch (error) {
    const e = error as { code: number; stdout: string; stderr: string };
    return { code: e.code, signal: null, stdout: e.stdout, stderr: e.stderr };
  }
}

let dir: string;

beforeAll(async () => {
  dir = await mkdtemp(join(tmpdir(), 'billow-bake-safety-'));
});

afterAll(async () => {
  await rm(dir, { recursive: true, force: true });
});

describe.each([
  ['SIGINT', 130],
  ['SIGTERM', 143],
] as const)('%s mid-bake', (signal, exitCode) => {
  it('stops the bake and leaves no file, temporary or not', async () => {
    const folder = await mkdtemp(join(dir, 'signal-'));
    const output = join(folder, 'long.pc2');
    // 1,000 frames of a 19,000-vertex cape (just under the vertex-frame cap): a bake of many seconds,
    // then a point cache of hundreds of MB; only a bake that was stopped exits with 128 + the signal
    // and without "wrote". (PC2, as the exact glb refuses more frames than its morph-target limit.)
    const child = spawn(
      process.execPath,
      ['--import', 'tsx', 'scripts/bake.ts', LINK, '--format', 'pc2', '--frames', '1000', '--resolution', '19000', '-o', output],
      { cwd: root, stdio: ['ignore', 'pipe', 'pipe'] },
    );
    let stdout = '';
    let stderr = '';
    child.stdout.on('data', (d: Buffer) => (stdout += d.toString()));
    const started = new Promise<void>((ready) =>
      child.stderr.on('data', (d: Buffer) => {
        stderr += d.toString();
        if (stderr.includes('bake: baking 1000 frames')) ready();
      }),
    );
    const exited = new Promise<Outcome>((done) => child.on('exit', (code, sig) => done({ code, signal: sig, stdout, stderr })));
    // A bake that ends before it starts (refused) fails below on its exit code, not by a timeout.
    await Promise.race([started, exited]);
    child.kill(signal);
    const out = await exited;
    expect(out.code).toBe(exitCode);
    expect(out.stderr).toContain(`bake: interrupted (${signal}); nothing written`);
    expect(out.stdout).not.toContain('wrote');
    expect(await readdir(folder)).toEqual([]);
  }, 120_000);
});

describe('output names', { timeout: 120_000 }, () => {
  it('refuses a pc2 export whose OBJ would be the output itself, before baking', async () => {
    const output = join(dir, 'cape.obj');
    const out = await bake(LINK, '--format', 'pc2', '--frames', '2', '-o', output);
    expect(out.code).toBe(1);
    expect(out.stderr).toContain('a pc2 export writes cape.obj and cape.obj; cape.obj and cape.obj are the same file');
    expect(out.stderr).not.toContain('bake: baking');
    expect(await readdir(dir)).not.toContain('cape.obj');
  });

  it('refuses to replace an existing file without --force, and replaces it with --force', async () => {
    const folder = await mkdtemp(join(dir, 'force-'));
    const pc2 = join(folder, 'cape.pc2');
    await writeFile(join(folder, 'cape.obj'), 'the user’s own file');
    const refused = await bake(LINK, '--format', 'pc2', '--frames', '2', '-o', pc2);
    expect(refused.code).toBe(1);
    expect(refused.stderr).toContain(`${join(folder, 'cape.obj')} already exists; give --force to replace it`);
    expect(await readFile(join(folder, 'cape.obj'), 'utf8')).toBe('the user’s own file');
    expect((await readdir(folder)).sort()).toEqual(['cape.obj']);

    const forced = await bake(LINK, '--format', 'pc2', '--frames', '2', '-o', pc2, '--force');
    expect(forced.code).toBe(0);
    expect((await readdir(folder)).sort()).toEqual(['cape.obj', 'cape.pc2']); // no temporary left
    expect(await readFile(join(folder, 'cape.obj'), 'utf8')).toMatch(/^# Billow rest mesh/);
  }, 120_000);

  it('says --force in its help', async () => {
    const out = await bake('--help');
    expect(out.stdout).toMatch(/--force +replace output files that exist/);
    expect(out.stdout).toMatch(/Ctrl-C \(SIGINT\) or SIGTERM stops the bake/);
  });
});

describe('bounds', { timeout: 120_000 }, () => {
  it.each([
    ['fps 1e-300 (infinite key times)', ['--fps', '1e-300', '--frames', '3'], '--fps must be a number from 1 to 1000 (got 1e-300)'],
    ['fps 1001', ['--fps', '1001', '--frames', '3'], '--fps must be a number from 1 to 1000 (got 1001)'],
    [
      'a start that wraps the frame counter',
      ['--start', '4294967294', '--frames', '3'],
      '--start + --frames must be at most 2147483647 (got 4294967294 + 3)',
    ],
    ['a fractional start', ['--start', '1.5', '--frames', '3'], '--start must be a whole number of at least 0 (got 1.5)'],
    ['too many frames', ['--frames', '2000000'], '--frames must be a whole number from 1 to 1048576 (got 2000000)'],
  ])('%s: refused with the bound named, no file', async (_, args, message) => {
    const folder = await mkdtemp(join(dir, 'bounds-'));
    const out = await bake(LINK, '--format', 'glb', ...args, '-o', join(folder, 'x.glb'));
    expect(out.code).toBe(1);
    expect(out.stderr).toContain(message);
    expect(await readdir(folder)).toEqual([]);
  });

  it('refuses 1000 frames of 200k vertices before baking, with the export library’s message', async () => {
    const folder = await mkdtemp(join(dir, 'cap-'));
    const out = await bake(LINK, '--format', 'glb', '--frames', '1000', '--resolution', '200000', '-o', join(folder, 'x.glb'));
    expect(out.code).toBe(1);
    expect(out.stderr).toMatch(
      new RegExp(`1000 frames of \\d+ vertices is \\d+ vertex-frames, more than the ${MAX_EXPORT_VERTEX_FRAMES} one export may bake`),
    );
    expect(out.stderr).not.toMatch(/\n\s+at /); // a message, not a stack trace
    expect(out.stderr).not.toContain('bake: baking'); // printed once the first frame is baked
    expect(await readdir(folder)).toEqual([]);
  }, 180_000);
});
