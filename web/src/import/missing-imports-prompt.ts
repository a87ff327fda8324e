// The notice a link opens with when it names files this browser lacks: which files (by name, else
// by hash), a button to choose them and a drop target, while the default cape shows. Each file the
// user gives is passed on; the app checks its SHA-256 against the link's (resolve-imports.ts) and
// updates the prompt, which goes away once nothing is missing. Text only: names from the link are
// never parsed as HTML.
import { missingNotice } from './resolve-imports';
import type { MissingImport } from './resolve-imports';

export interface MissingImportsPrompt {
  /** Shows what is still missing; an empty list removes the prompt. */
  update(missing: readonly MissingImport[], problem?: string): void;
  remove(): void;
  readonly element: HTMLElement;
}

/** Shows the prompt in `root` (the notices' area); `onFiles` gets every file chosen or dropped. */
export function showMissingImportsPrompt(
  root: HTMLElement,
  missing: readonly MissingImport[],
  onFiles: (files: File[]) => void,
): MissingImportsPrompt {
  const element = document.createElement('div');
  element.className = 'notice notice-info missing-imports';
  element.setAttribute('role', 'status');
  element.dataset.testid = 'missing-imports';
  const text = document.createElement('p');
  const problemLine = document.createElement('p');
  problemLine.className = 'missing-imports-problem';
  const input = document.createElement('input');
  input.type = 'file';
  input.multiple = true;
  input.accept = '.glb,.gltf,.obj';
  input.hidden = true;
  const choose = document.createElement('button');
  choose.type = 'button';
  choose.textContent = 'Choose files…';
  choose.addEventListener('click', () => input.click());
  input.addEventListener('change', () => {
    if (input.files && input.files.length > 0) onFiles([...input.files]);
    input.value = '';
  });
  // The prompt is its own drop target, so a drop on it never reaches the page's import handler.
  element.addEventListener('dragover', (e) => {
    e.preventDefault();
    e.stopPropagation();
    element.classList.add('drop-over');
  });
  element.addEventListener('dragleave', () => element.classList.remove('drop-over'));
  element.addEventListener('drop', (e) => {
    e.preventDefault();
    e.stopPropagation();
    element.classList.remove('drop-over');
    const files = [...(e.dataTransfer?.files ?? [])];
    if (files.length > 0) onFiles(files);
  });
  const close = document.createElement('button');
  close.type = 'button';
  close.className = 'notice-close';
  close.setAttribute('aria-label', 'Dismiss');
  close.textContent = '×';
  close.addEventListener('click', () => element.remove());
  element.append(text, problemLine, choose, input, close);
  root.append(element);

  const prompt: MissingImportsPrompt = {
    element,
    update(next, problem) {
      if (next.length === 0) {
        element.remove();
        return;
      }
      text.textContent = missingNotice(next);
      problemLine.textContent = problem ?? '';
      problemLine.hidden = problem === undefined;
    },
    remove() {
      element.remove();
    },
  };
  prompt.update(missing);
  return prompt;
}
