// The Import section of the panel: the Import… button (an <input type="file">) and dropping files
// on the page, what is imported now (cape with its UV scale, editable; avatar), and the way back to
// the default cape and the mannequin. It reads the files (read-mesh-file.ts), asks which mesh is
// what when that is not obvious (mesh-picker.ts) and hands the chosen meshes to the app. Every
// problem becomes a message; the app keeps what it had.
import { obviousKind } from './check-cape-mesh';
import { type ImportedMesh, ImportError } from './imported-mesh';
import { openMeshPicker, type MeshUse } from './mesh-picker';
import { readInWorker } from './read-in-worker';
import type { SourceFile } from './read-mesh-file';

/** Where an imported mesh came from. */
export interface ImportSource {
  fileName: string;
  bytes: Uint8Array;
  meshIndex: number;
}

/**
 * What the app does with a chosen mesh; each throws or rejects (any Error) with a message on
 * refusal. The app's core runs in a worker, so they may finish later (a promise).
 */
export interface ImportActions {
  cape(mesh: ImportedMesh, source: ImportSource): void | Promise<void>;
  avatar(mesh: ImportedMesh, source: ImportSource): void | Promise<void>;
  defaultCape(): void | Promise<void>;
  mannequin(): void | Promise<void>;
  /** Metres per UV unit for the imported cape. */
  setUvScale(scale: number): void | Promise<void>;
  /** A message for the user. */
  notify(message: string, kind: 'info' | 'error'): void;
}

/** The imported cape as the panel shows it. */
export interface CapeShown {
  name: string;
  fileName: string;
  uvScale: number;
  medianUvScale: number;
}

/** The imported avatar as the panel shows it. */
export interface AvatarShown {
  name: string;
  fileName: string;
  triangles: number;
}

type ImportState = 'idle' | 'importing' | 'picking' | 'done' | 'error';

export class ImportPanel {
  readonly element: HTMLElement;
  private readonly input: HTMLInputElement;
  private readonly status: HTMLElement;
  private readonly capeLine: HTMLElement;
  private readonly avatarLine: HTMLElement;
  private readonly uvScale: HTMLInputElement;
  private readonly uvRow: HTMLElement;
  private readonly defaultCapeButton: HTMLButtonElement;
  private readonly mannequinButton: HTMLButtonElement;

  constructor(
    container: HTMLElement,
    private readonly actions: ImportActions,
  ) {
    const section = document.createElement('section');
    section.className = 'import-panel';
    section.setAttribute('aria-label', 'Import');
    this.element = section;

    this.input = document.createElement('input');
    this.input.type = 'file';
    this.input.multiple = true;
    this.input.accept = '.glb,.gltf,.obj,.bin';
    this.input.id = 'import-input';
    this.input.hidden = true;
    this.input.addEventListener('change', () => {
      const files = [...(this.input.files ?? [])];
      this.input.value = '';
      if (files.length > 0) void this.importFiles(files);
    });
    const importButton = button('Import…', () => this.input.click());
    importButton.className = 'import-button';
    importButton.title = 'Import a cape or an avatar: .glb, .gltf (with its .bin) or .obj; or drop the files on the page';

    this.status = document.createElement('div');
    this.status.className = 'import-status';
    this.status.setAttribute('role', 'status');

    this.capeLine = document.createElement('div');
    this.capeLine.className = 'import-line import-cape';
    this.defaultCapeButton = button('Default cape', () => void this.run(() => actions.defaultCape()));
    this.uvRow = document.createElement('label');
    this.uvRow.className = 'import-uv-scale';
    this.uvRow.dataset.field = 'import.uvScale';
    this.uvScale = document.createElement('input');
    this.uvScale.type = 'number';
    this.uvScale.step = 'any';
    this.uvScale.min = '0';
    this.uvScale.addEventListener('change', () => {
      const scale = Number(this.uvScale.value);
      if (!(scale > 0) || !Number.isFinite(scale)) {
        actions.notify('The UV scale is metres per UV unit: a number above 0.', 'error');
        return;
      }
      void this.run(() => actions.setUvScale(scale));
    });
    this.uvRow.append('UV scale ', this.uvScale, ' m per UV unit');
    this.avatarLine = document.createElement('div');
    this.avatarLine.className = 'import-line import-avatar';
    this.mannequinButton = button('Mannequin', () => void this.run(() => actions.mannequin()));

    section.append(importButton, this.input, this.status, this.capeLine, this.uvRow, this.avatarLine);
    container.append(section);
    this.showCape(null);
    this.showAvatar(null);
    this.setState('idle', '');
    this.listenForDrops();
  }

  /** What the cape is now: an import (with its UV scale) or the default cape. */
  showCape(cape: CapeShown | null): void {
    if (cape === null) {
      this.capeLine.replaceChildren('Cape: default');
      this.uvRow.hidden = true;
      return;
    }
    this.capeLine.replaceChildren(`Cape: ${cape.name} (${cape.fileName}) `, this.defaultCapeButton);
    this.uvRow.hidden = false;
    this.uvScale.value = String(Number(cape.uvScale.toPrecision(6)));
    this.uvRow.title = `The median ratio of 3D to UV edge lengths is ${cape.medianUvScale.toPrecision(4)} m per UV unit.`;
  }

  /** What the avatar is now: an import or the mannequin. */
  showAvatar(avatar: AvatarShown | null): void {
    if (avatar === null) this.avatarLine.replaceChildren('Avatar: mannequin');
    else
      this.avatarLine.replaceChildren(
        `Avatar: ${avatar.name} (${avatar.fileName}, ${avatar.triangles.toLocaleString('en')} triangles) `,
        this.mannequinButton,
      );
  }

  /** Reads dropped or chosen files and imports what they hold. */
  async importFiles(files: readonly File[]): Promise<void> {
    this.setState('importing', 'Importing…');
    // Let the browser paint the message before the parse takes the main thread.
    await new Promise((resolve) => setTimeout(resolve, 0));
    let read;
    try {
      const sources: SourceFile[] = await Promise.all(
        files.map(async (file) => ({ name: file.name, bytes: new Uint8Array(await file.arrayBuffer()) })),
      );
      read = await readInWorker(sources);
    } catch (error) {
      this.fail(error);
      return;
    }
    const { meshes, fileName, bytes } = read;
    const use = (index: number, kind: MeshUse): void => {
      const source = { fileName, bytes, meshIndex: index };
      this.setState('importing', 'Importing…');
      // A tick again, so "Importing…" shows while the core builds the template or the body field.
      setTimeout(() => {
        void this.run(() => (kind === 'cape' ? this.actions.cape(meshes[index], source) : this.actions.avatar(meshes[index], source))).then(
          (ok) => {
            if (ok) this.setState('done', `Imported ${meshes[index].name} as the ${kind}.`);
          },
        );
      }, 0);
    };
    if (meshes.length === 1 && obviousKind(meshes[0]) === 'cape') {
      use(0, 'cape');
      return;
    }
    this.setState('picking', `Choose what ${fileName} holds.`);
    openMeshPicker(fileName, meshes, use);
  }

  /** Runs an action; a refusal becomes the message, and false. */
  private async run(action: () => void | Promise<void>): Promise<boolean> {
    try {
      await action();
      return true;
    } catch (error) {
      this.fail(error);
      return false;
    }
  }

  private fail(error: unknown): void {
    const message = error instanceof Error ? error.message : String(error);
    this.setState('error', message);
    this.actions.notify(error instanceof ImportError ? message : `Import failed: ${message}`, 'error');
  }

  private setState(state: ImportState, text: string): void {
    this.element.dataset.state = state;
    this.status.textContent = text;
  }

  private listenForDrops(): void {
    window.addEventListener('dragover', (e) => {
      if (e.dataTransfer?.types.includes('Files')) {
        e.preventDefault();
        document.body.classList.add('dropping');
      }
    });
    window.addEventListener('dragleave', (e) => {
      if (e.relatedTarget === null) document.body.classList.remove('dropping');
    });
    window.addEventListener('drop', (e) => {
      document.body.classList.remove('dropping');
      const files = [...(e.dataTransfer?.files ?? [])];
      if (files.length === 0) return;
      e.preventDefault();
      void this.importFiles(files);
    });
  }
}

function button(text: string, run: () => void): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = text;
  b.addEventListener('click', run);
  return b;
}
