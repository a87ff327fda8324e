// The small picker a file with several meshes (or one whose use is not obvious) opens: each mesh
// with its name, vertex count, material and what it has (UVs, skin), and "as cape" / "as avatar".
import { capeProblem } from './check-cape-mesh';
import type { ImportedMesh } from './imported-mesh';

export type MeshUse = 'cape' | 'avatar';

/**
 * Shows the meshes of `fileName`; `choose` runs for each pick (the picker stays open, so a cape and
 * an avatar can come from the same file) until the user closes it.
 */
export function openMeshPicker(
  fileName: string,
  meshes: readonly ImportedMesh[],
  choose: (index: number, use: MeshUse) => void,
): HTMLElement {
  const overlay = document.createElement('div');
  overlay.className = 'mesh-picker-overlay';
  const box = document.createElement('div');
  box.className = 'mesh-picker';
  box.setAttribute('role', 'dialog');
  box.setAttribute('aria-label', `Meshes in ${fileName}`);
  const title = document.createElement('h2');
  title.textContent = `${fileName}: which mesh is what?`;
  const list = document.createElement('ul');
  meshes.forEach((mesh, index) => {
    const item = document.createElement('li');
    item.dataset.mesh = mesh.name;
    const label = document.createElement('span');
    label.className = 'mesh-picker-name';
    const facts = [`${(mesh.positions.length / 3).toLocaleString('en')} vertices`];
    if (mesh.material) facts.push(mesh.material);
    facts.push(mesh.uvs ? 'UVs' : 'no UVs');
    if (mesh.skinned) facts.push('skinned');
    label.textContent = `${mesh.name} · ${facts.join(' · ')}`;
    const asCape = button('as cape', () => choose(index, 'cape'));
    const problem = capeProblem(mesh);
    if (problem !== null) {
      asCape.disabled = true;
      asCape.title = problem;
    }
    const asAvatar = button('as avatar', () => choose(index, 'avatar'));
    item.append(label, asCape, asAvatar);
    list.append(item);
  });
  const close = button('Done', () => overlay.remove());
  close.className = 'mesh-picker-close';
  box.append(title, list, close);
  overlay.append(box);
  overlay.addEventListener('keydown', (e) => {
    if (e.key === 'Escape') overlay.remove();
  });
  document.body.append(overlay);
  close.focus();
  return overlay;
}

function button(text: string, run: () => void): HTMLButtonElement {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = text;
  b.addEventListener('click', run);
  return b;
}
