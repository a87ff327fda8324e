// The parameter panel: a lil-gui control for every Params field (see param-fields.ts for the
// mapping), grouped into folders. Each control binds to a small proxy, not to Params itself, so a
// pair, a point or a direction-as-angle edits its array correctly, and the panel can always be reset
// to what the core actually holds (e.g. after the core rejected a value).
//
// The panel shows the parameters at the timeline's current frame (the app reads them from the
// core's curves, paramsAtFrame): a keyed field shows its value there, and a key button beside each
// keyable field shows and toggles its key at that frame (track-edits.ts).
import GUI from 'lil-gui';
import type { Controller } from 'lil-gui';
import type { ClipInfo, ParamLimits, Params } from '../core/billow';
import { keyButtonState, keyButtonTitle, trackFieldAt } from '../keys/track-edits';
import type { KeyButtonState } from '../keys/track-edits';
import { describeFields, readField, writeField } from './param-fields';
import type { DescribeOptions, FieldSpec } from './param-fields';
import { keyIcon } from './key-icon';

export interface ParamsPanelOptions {
  /**
   * Called after every edit with the complete Params shown (those at the current frame) with the
   * edit made. Changes of one continuous edit (a slider drag, typing into a box) share `group`,
   * the field's id; `onCommit` marks its end.
   */
  onChange: (next: Params, group?: string) => void;
  /** A key button was clicked: `field` is the track's field (`fill`, `emitters[1].speed`). */
  toggleKey?: (field: string) => void;
  /** A continuous edit finished (slider released, box left or Enter). */
  onCommit?: () => void;
  /** The emitter bar: the selected emitter and buttons to add, duplicate and delete emitters. */
  emitters?: { add: () => void; duplicate: () => void; remove: () => void; select: (index: number) => void };
  /** Extra buttons at the bottom of the panel (e.g. Export…). */
  actions?: { label: string; run: () => void; primary?: boolean }[];
  /** Named starting points; choosing one calls `choose` with its index. */
  presets?: { names: string[]; choose: (index: number) => void };
  /** How the fields are derived (the slider range for points). */
  describe?: DescribeOptions;
  /** The character's clip picker: choosing calls `choose` with the clip's name ('' to stand still). */
  character?: { choose: (clip: string) => void };
}

/**
 * Fields applied when the slider is released rather than on every tick: each change rebuilds the
 * template (mesh + geodesic pinning), which at high resolutions takes longer than a frame.
 */
const APPLY_ON_RELEASE = new Set(['resolution']);

interface Binding {
  field: FieldSpec;
  proxy: { value: number | boolean | string };
  controller: Controller;
  /** For a keyable field: the track's field and its key button. */
  key?: { field: string; button: HTMLButtonElement };
}

export class ParamsPanel {
  readonly gui: GUI;
  private readonly errorBox: HTMLElement;
  private bindings: Binding[] = [];
  /** The parameters shown: those at `frame`, each keyed field at its curve's value there. */
  private values: Params;
  private frame = 0;
  private structureKey = '';
  private folders = new Map<string, GUI>();
  private selectedEmitter = 0;
  /** Set while the panel opens folders itself, so that does not count as the user selecting. */
  private focusing = false;
  private readonly actionButtons = new Map<string, HTMLButtonElement>();
  private emitterLabel: HTMLElement | undefined;
  private clipSelect: HTMLSelectElement | undefined;
  private clipsKey = '';

  constructor(
    container: HTMLElement,
    params: Params,
    private readonly limits: ParamLimits,
    private readonly options: ParamsPanelOptions,
  ) {
    this.values = structuredClone(params);
    this.gui = new GUI({ container, title: 'Parameters', width: container.clientWidth || 300, injectStyles: false });
    this.gui.domElement.classList.add('billow-gui');

    this.errorBox = document.createElement('div');
    this.errorBox.className = 'panel-error';
    this.errorBox.setAttribute('role', 'alert');
    this.errorBox.hidden = true;
    const children = this.gui.domElement.querySelector(':scope > .lil-children');
    children?.before(this.errorBox);
    const header = document.createElement('div');
    header.className = 'panel-header';

    if (options.presets?.names.length) {
      const { names, choose } = options.presets;
      const row = document.createElement('label');
      row.className = 'panel-presets';
      const select = document.createElement('select');
      select.className = 'panel-preset-select';
      select.setAttribute('aria-label', 'Preset');
      const placeholder = document.createElement('option');
      placeholder.textContent = 'Choose a wind…';
      placeholder.value = '';
      select.append(placeholder);
      names.forEach((name, index) => {
        const option = document.createElement('option');
        option.value = String(index);
        option.textContent = name;
        select.append(option);
      });
      select.addEventListener('change', () => {
        if (select.value === '') return;
        choose(Number(select.value));
        select.value = '';
        select.blur();
      });
      row.append('Preset', select);
      header.append(row);
    }

    if (options.character) {
      const { choose } = options.character;
      const row = document.createElement('label');
      row.className = 'panel-presets panel-character';
      row.title = 'The clip the character plays: the cape rides its skeleton and its motion adds wind';
      const select = document.createElement('select');
      select.className = 'panel-clip-select';
      select.setAttribute('aria-label', 'Character clip');
      select.addEventListener('change', () => {
        choose(select.value);
        select.blur();
      });
      this.clipSelect = select;
      this.showClips([], '');
      row.append('Character', select);
      header.append(row);
    }

    if (options.actions?.length) {
      const bar = document.createElement('div');
      bar.className = 'panel-actions';
      for (const action of options.actions) {
        const button = document.createElement('button');
        button.type = 'button';
        button.className = action.primary ? 'panel-action panel-action-primary' : 'panel-action';
        button.textContent = action.label;
        button.addEventListener('click', () => {
          button.blur();
          action.run();
        });
        this.actionButtons.set(action.label, button);
        bar.append(button);
      }
      header.prepend(bar);
    }

    if (options.emitters) {
      const { add, duplicate, remove } = options.emitters;
      const bar = document.createElement('div');
      bar.className = 'panel-emitters';
      this.emitterLabel = document.createElement('span');
      this.emitterLabel.className = 'panel-emitter-label';
      bar.append(this.emitterLabel);
      for (const [label, title, run, name] of [
        ['Add', 'Add an emitter (A)', add, 'add'],
        ['Duplicate', 'Duplicate the selected emitter (D)', duplicate, 'duplicate'],
        ['Delete', 'Delete the selected emitter (Delete)', remove, 'delete'],
      ] as const) {
        const button = document.createElement('button');
        button.type = 'button';
        button.className = `panel-action panel-emitter-${name}`;
        button.textContent = label;
        button.title = title;
        button.addEventListener('click', () => {
          button.blur();
          run();
        });
        bar.append(button);
      }
      header.append(bar);
    }
    this.errorBox.before(header);

    this.build(params);
    // A field left after typing shows the parameters shown, once focus has moved: a value the
    // core refused while it was typed into does not stay on screen.
    this.gui.domElement.addEventListener('focusout', () => setTimeout(() => this.showValues(), 0));
  }

  /**
   * Shows the parameters at timeline frame `frame` (`shown`: what the core holds, each keyed
   * field at its value there) and the key buttons' states there. Rebuilds the controls when the
   * shape of Params changed. Cheap when little changed: called on every frame of playback.
   */
  refresh(shown: Params, frame: number): void {
    this.values = structuredClone(shown);
    this.frame = frame;
    if (structureKeyOf(shown) !== this.structureKey) {
      this.build(shown);
      return;
    }
    this.showValues();
  }

  /** Every control shows `values` (but the one being typed into), and the key buttons their state. */
  private showValues(): void {
    const { values: shown, frame } = this;
    for (const b of this.bindings) {
      const value = readField(shown, b.field);
      // A field being typed into keeps what is typed, though playback moves its keyed value.
      const typing = b.controller.domElement.contains(document.activeElement);
      if (b.proxy.value !== value && !typing) {
        b.proxy.value = value;
        b.controller.updateDisplay();
      }
      if (b.key) showKeyState(b.key.button, keyButtonState(shown, b.key.field, frame), frame);
    }
  }

  /**
   * The clips the character can play, and the one playing (`''`: standing). Cheap when nothing
   * changed.
   */
  showClips(clips: readonly ClipInfo[], current: string): void {
    const select = this.clipSelect;
    if (!select) return;
    const key = JSON.stringify(clips);
    if (key !== this.clipsKey) {
      this.clipsKey = key;
      const standing = document.createElement('option');
      standing.value = '';
      standing.textContent = clips.length > 0 ? 'Standing' : 'Standing (no clips on this avatar)';
      const options = clips.map((clip) => {
        const option = document.createElement('option');
        option.value = clip.name;
        option.textContent = `${clip.name} (${clip.duration.toFixed(2)} s${clip.looping ? ', loops' : ''})`;
        return option;
      });
      select.replaceChildren(standing, ...options);
      select.disabled = clips.length === 0;
    }
    if (select.value !== current) select.value = current;
  }

  /** Enables or disables an action button, optionally with a new label (e.g. "Copied"). */
  setAction(label: string, state: { disabled?: boolean; text?: string; title?: string }): void {
    const button = this.actionButtons.get(label);
    if (!button) return;
    if (state.disabled !== undefined) button.disabled = state.disabled;
    if (state.text !== undefined) button.textContent = state.text;
    if (state.title !== undefined) button.title = state.title;
  }

  /**
   * Shows the selected emitter's parameters: its folder opens (and is marked), the other emitters'
   * folders close.
   */
  focusEmitter(index: number): void {
    this.selectedEmitter = index;
    if (this.emitterLabel) this.emitterLabel.textContent = `Emitter E${index + 1}`;
    this.focusing = true;
    try {
      for (const [group, folder] of this.folders) {
        const match = /^Wind\/Emitter (\d+)$/.exec(group);
        if (!match) continue;
        const mine = Number(match[1]) - 1 === index;
        folder.domElement.classList.toggle('is-selected', mine);
        if (mine) folder.open();
        else folder.close();
      }
    } finally {
      this.focusing = false;
    }
  }

  /** Shows the core's message (it names the field); `undefined` clears it. */
  showError(message: string | undefined): void {
    this.errorBox.hidden = message === undefined;
    this.errorBox.textContent = message ?? '';
  }

  private build(params: Params): void {
    for (const folder of [...this.gui.folders]) folder.destroy();
    for (const controller of [...this.gui.controllers]) controller.destroy();
    const root = this.gui;
    this.structureKey = structureKeyOf(params);
    this.bindings = [];
    const folders = new Map<string, GUI>();
    this.folders = folders;
    const folderFor = (group: string): GUI => {
      const existing = folders.get(group);
      if (existing) return existing;
      const slash = group.lastIndexOf('/');
      const parent = slash < 0 ? root : folderFor(group.slice(0, slash));
      const folder = parent.addFolder(group.slice(slash + 1));
      folders.set(group, folder);
      return folder;
    };
    // The core names the groups; this is only their order (what an artist reaches for first).
    // Groups not listed here follow in the order their fields come.
    for (const group of ['Wind', 'Motion', 'Cape', 'Animation']) folderFor(group);

    for (const field of describeFields(params, this.limits, this.options.describe)) {
      const folder = folderFor(field.group);
      const proxy = { value: readField(params, field) };
      const controller = this.addController(folder, field, proxy);
      const binding: Binding = { field, proxy, controller };
      const trackField = this.options.toggleKey ? trackFieldAt(field.path, this.limits) : undefined;
      if (trackField !== undefined) binding.key = { field: trackField, button: this.addKeyButton(controller, trackField) };
      if (APPLY_ON_RELEASE.has(field.limitKey)) {
        controller.onFinishChange((value: number | boolean | string) => this.edit(field, value));
      } else {
        controller.onChange((value: number | boolean | string) => this.edit(field, value, field.id));
        controller.onFinishChange(() => this.options.onCommit?.());
      }
      this.bindings.push(binding);
    }
    for (const [group, folder] of folders) {
      if (folder.controllers.length === 0 && folder.folders.length === 0) folder.destroy();
      const emitter = /^Wind\/Emitter (\d+)$/.exec(group);
      if (emitter) {
        // Opening an emitter's folder selects that emitter, as clicking its arrow does.
        const index = Number(emitter[1]) - 1;
        folder.onOpenClose((changed) => {
          if (!this.focusing && !changed._closed) this.options.emitters?.select(index);
        });
      }
    }
    // Only the selected emitter starts open, so the whole panel fits on a laptop screen.
    this.focusEmitter(Math.min(this.selectedEmitter, params.emitters.length - 1));
  }

  /** The key button at the start of a keyable field's row (both rows of a pair or a point). */
  private addKeyButton(controller: Controller, field: string): HTMLButtonElement {
    const button = document.createElement('button');
    button.type = 'button';
    button.className = 'key-button';
    button.append(keyIcon());
    button.addEventListener('click', (event) => {
      // A click inside a lil-gui row would also reach its widget.
      event.stopPropagation();
      button.blur();
      this.options.toggleKey?.(field);
    });
    controller.domElement.classList.add('is-keyable');
    controller.domElement.prepend(button);
    showKeyState(button, keyButtonState(this.values, field, this.frame), this.frame);
    return button;
  }

  private addController(folder: GUI, field: FieldSpec, proxy: Binding['proxy']): Controller {
    const name = field.unit && field.kind !== 'angle' ? `${field.label} (${field.unit})` : field.label;
    let controller: Controller;
    if (field.kind === 'enum') {
      controller = folder.add(proxy, 'value', field.options ?? []);
    } else if (field.kind === 'boolean' || field.kind === 'text') {
      controller = folder.add(proxy, 'value');
    } else if (field.slider && field.min !== undefined && field.max !== undefined) {
      controller = folder.add(proxy, 'value', field.min, field.max, field.increment);
    } else {
      // A number box. lil-gui turns any controller with both min and max into a slider, so only
      // the lower bound is set here; the core rejects values above the maximum with a message.
      controller = folder.add(proxy, 'value');
      if (field.min !== undefined) controller.min(field.min);
      if (field.increment !== undefined) controller.step(field.increment);
    }
    controller.name(name);
    controller.domElement.dataset.field = field.id;
    return controller;
  }

  private edit(field: FieldSpec, value: number | boolean | string, group?: string): void {
    if (typeof value === 'number' && !Number.isFinite(value)) return;
    this.values = writeField(this.values, field, value);
    // A pair edit may have moved the other end: show it.
    for (const b of this.bindings) {
      if (b.field === field || b.field.path.join('.') !== field.path.join('.')) continue;
      b.proxy.value = readField(this.values, b.field);
      b.controller.updateDisplay();
    }
    this.options.onChange(structuredClone(this.values), group);
  }

  dispose(): void {
    this.gui.destroy();
  }
}

function showKeyState(button: HTMLButtonElement, state: KeyButtonState, frame: number): void {
  if (button.dataset.state !== state) button.dataset.state = state;
  const title = keyButtonTitle(state, frame);
  if (button.title !== title) {
    button.title = title;
    button.setAttribute('aria-label', title);
  }
  button.setAttribute('aria-pressed', String(state === 'on-key'));
}

/**
 * Params with the same keys and array lengths share controls; anything else rebuilds them. The
 * tracks are not controls (the key buttons show them), so adding a key never rebuilds the panel.
 */
function structureKeyOf(params: Params): string {
  return shapeOf({ ...params, tracks: null });
}

function shapeOf(value: unknown): string {
  if (Array.isArray(value)) return `[${value.map(shapeOf).join(',')}]`;
  if (typeof value === 'object' && value !== null) {
    return `{${Object.entries(value)
      .map(([k, v]) => `${k}:${shapeOf(v)}`)
      .join(',')}}`;
  }
  return typeof value;
}
