// Links naming imported files: the default cape's links are untouched, a link's imports come back as
// written, damaged import keys give a notice and the default, and the resolution of a link's
// imports against the browser's store loads what it has and asks for what it lacks.
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { defaultParams, paramLimits, presets, validateParams } from '../src/core/billow';
import type { Params } from '../src/core/billow';
import type { StoredImport } from '../src/import/import-store';
import { missingNotice, recordForSupplied, resolveImports, supplyFile } from '../src/import/resolve-imports';
import { decodeLink } from '../src/links/decode-link';
import type { DecodeLinkOptions } from '../src/links/decode-link';
import type { LinkImports } from '../src/links/link-imports';
import { encodeLink } from '../src/links/link-v1';
import { loadTestCore } from './load-core';

const SEED = 20_261_216;
const CAPE = '0123456789abcdef'.repeat(4);
const AVATAR = 'fedcba9876543210'.repeat(4);

let defaults: Params;
let options: DecodeLinkOptions;

beforeAll(() => {
  loadTestCore();
  defaults = defaultParams();
  options = { defaults, limits: paramLimits(), validate: validateParams };
});

describe('links naming imports', () => {
  it('leaves every link without imports exactly as before', () => {
    for (const { params } of presets()) {
      expect(encodeLink(params, {})).toBe(encodeLink(params));
      expect(encodeLink(params, undefined)).toBe(encodeLink(params));
      expect(encodeLink(params)).not.toMatch(/cape|avatar/);
      expect(decodeLink(encodeLink(params), options)).not.toHaveProperty('imports');
    }
  });

  it('reads back the imports it writes, after the parameters, with the parameters unchanged', () => {
    const imports: LinkImports = {
      cape: { sha256: CAPE, mesh: 2, name: 'my cape & hood.glb' },
      avatar: { sha256: AVATAR, mesh: 0 },
    };
    const hash = encodeLink(defaults, imports);
    expect(hash.startsWith(encodeLink(defaults))).toBe(true);
    expect(hash.slice(encodeLink(defaults).length)).toBe(
      `&cape=${CAPE}&capeMesh=2&capeName=my%20cape%20%26%20hood.glb&avatar=${AVATAR}&avatarMesh=0`,
    );
    const decoded = decodeLink(hash, options);
    expect(decoded.notices).toEqual([]);
    expect(decoded.imports).toEqual(imports);
    expect(decoded.params).toEqual(decodeLink(encodeLink(defaults), options).params);
  });

  it('takes an upper-case hash and a missing mesh as the first mesh', () => {
    const decoded = decodeLink(`v=1&cape=${CAPE.toUpperCase()}`, options);
    expect(decoded.notices).toEqual([]);
    expect(decoded.imports).toEqual({ cape: { sha256: CAPE, mesh: 0 } });
  });

  it('drops an import whose hash is not a SHA-256, with a notice, keeping the rest', () => {
    const decoded = decodeLink(`v=1&seed=7&cape=${CAPE.slice(1)}&capeMesh=1&avatar=${AVATAR}`, options);
    expect(decoded.imports).toEqual({ avatar: { sha256: AVATAR, mesh: 0 } });
    expect(decoded.params.seed).toBe(7);
    expect(decoded.notices).toHaveLength(1);
    expect(decoded.notices[0].field).toBe('cape');
    expect(decoded.notices[0].message).toMatch(/is not a file's SHA-256.*showing the default cape/);
  });

  it('uses the first mesh for a bad mesh number and the hash for a bad name, each with a notice', () => {
    const decoded = decodeLink(`v=1&cape=${CAPE}&capeMesh=-1&capeName=%ZZ&avatar=${AVATAR}&avatarMesh=99999999`, options);
    expect(decoded.imports).toEqual({ cape: { sha256: CAPE, mesh: 0 }, avatar: { sha256: AVATAR, mesh: 0 } });
    expect(decoded.notices.map((n) => n.field)).toEqual(['capeMesh', 'capeName', 'avatarMesh']);
  });

  it('ignores a mesh or name without a hash, and uses the first of a repeated key', () => {
    const decoded = decodeLink(`v=1&capeMesh=1&avatar=${AVATAR}&avatar=${CAPE}`, options);
    expect(decoded.imports).toEqual({ avatar: { sha256: AVATAR, mesh: 0 } });
    expect(decoded.notices.map((n) => `${n.field}: ${n.message}`)).toEqual([
      'capeMesh: the link names no cape file (no cape=); ignored',
      'avatar: appears twice in the link; used the first',
    ]);
  });

  it('strips control characters from a file name and keeps it short', () => {
    const decoded = decodeLink(`v=1&cape=${CAPE}&capeName=${encodeURIComponent(`a\u0007b${'x'.repeat(300)}`)}`, options);
    expect(decoded.imports?.cape?.name).toBe(`ab${'x'.repeat(253)}`); // 255 characters, a file system's limit
  });

  it('never throws on any text in the import keys', () => {
    fc.assert(
      fc.property(fc.string(), fc.string(), fc.string(), (hash, mesh, name) => {
        const decoded = decodeLink(`v=1&cape=${hash}&capeMesh=${mesh}&capeName=${name}`, options);
        // Either no cape (with a notice saying why) or one whose hash is a SHA-256.
        expect(decoded.imports?.cape?.sha256 ?? CAPE).toMatch(/^[0-9a-f]{64}$/);
        expect(decoded.imports?.cape !== undefined || decoded.notices.some((n) => n.field === 'cape')).toBe(true);
      }),
      { seed: SEED, numRuns: 500 },
    );
  });
});

function stored(sha256: string, capeMesh: number | null): StoredImport {
  return {
    sha256,
    fileName: `${sha256.slice(0, 4)}.glb`,
    bytes: new Uint8Array([1]),
    cape:
      capeMesh === null
        ? null
        : {
            mesh: { index: capeMesh, name: 'Cape' },
            uvScale: 0.5,
            rotation: 90,
            paint: { pins: new Uint8Array(1), response: new Float32Array(1) },
          },
    avatar: null,
  };
}

describe('resolveImports', () => {
  it('loads a stored cape with its choices and paint when the link uses the mesh they were made on', () => {
    const record = stored(CAPE, 1);
    const resolved = resolveImports({ cape: { sha256: CAPE, mesh: 1 } }, new Map([[CAPE, record]]));
    expect(resolved.missing).toEqual([]);
    expect(resolved.load).toEqual([{ kind: 'cape', record, mesh: 1, cape: record.cape }]);
  });

  it('does not apply choices and paint made on another mesh of the file', () => {
    const record = stored(CAPE, 1);
    const resolved = resolveImports({ cape: { sha256: CAPE, mesh: 0 } }, new Map([[CAPE, record]]));
    expect(resolved.load).toEqual([{ kind: 'cape', record, mesh: 0, cape: null }]);
  });

  it('asks for files it lacks by the link’s name, else by hash', () => {
    const resolved = resolveImports({ cape: { sha256: CAPE, mesh: 0, name: 'cape.glb' }, avatar: { sha256: AVATAR, mesh: 3 } }, new Map());
    expect(resolved.load).toEqual([]);
    expect(resolved.missing).toEqual([
      { kind: 'cape', sha256: CAPE, mesh: 0, label: '“cape.glb”' },
      { kind: 'avatar', sha256: AVATAR, mesh: 3, label: `file ${AVATAR.slice(0, 12)}…` },
    ]);
    expect(missingNotice(resolved.missing)).toBe(
      `This link uses the cape “cape.glb” and the avatar file ${AVATAR.slice(0, 12)}…, which this browser does not have. Drop the files here or choose them; the default cape and the mannequin show meanwhile.`,
    );
  });

  it('takes a supplied file only when its hash is one the link names, for every use of it', () => {
    const { missing } = resolveImports({ cape: { sha256: CAPE, mesh: 0 }, avatar: { sha256: CAPE, mesh: 1 } }, new Map());
    const wrong = supplyFile(missing, stored(AVATAR, null));
    expect(wrong.matched).toBe(false);
    expect(wrong.missing).toEqual(missing);
    const right = supplyFile(missing, stored(CAPE, null));
    expect(right.matched).toBe(true);
    expect(right.load.map((l) => [l.kind, l.mesh])).toEqual([
      ['cape', 0],
      ['avatar', 1],
    ]);
    expect(right.missing).toEqual([]);
  });

  it('makes a record of a supplied file for each use the link names, with the link’s meshes', () => {
    const { missing } = resolveImports({ cape: { sha256: CAPE, mesh: 2 }, avatar: { sha256: AVATAR, mesh: 1 } }, new Map());
    const bytes = new Uint8Array([7]);
    expect(recordForSupplied(missing, CAPE, 'c.glb', bytes)).toEqual({
      sha256: CAPE,
      fileName: 'c.glb',
      bytes,
      cape: { mesh: { index: 2, name: '' }, uvScale: null, rotation: 0, paint: null },
      avatar: null,
    });
    expect(recordForSupplied(missing, AVATAR, 'a.obj', bytes)?.avatar).toEqual({ mesh: { index: 1, name: '' } });
    expect(recordForSupplied(missing, 'c'.repeat(64), 'x.glb', bytes)).toBeUndefined();
  });
});
