// The key's diamond, drawn inline (like the timeline's icons: icon fonts and emoji are missing on
// many machines). Its look for each state (hollow, coloured, filled) is the stylesheet's.

/** A 12×12 diamond whose outline and fill come from CSS (`stroke`, `fill` on `.key-icon`). */
export function keyIcon(): SVGSVGElement {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '0 0 12 12');
  svg.setAttribute('width', '12');
  svg.setAttribute('height', '12');
  svg.setAttribute('aria-hidden', 'true');
  svg.classList.add('key-icon');
  const diamond = document.createElementNS(ns, 'path');
  diamond.setAttribute('d', 'M6 1.2L10.8 6L6 10.8L1.2 6Z');
  diamond.setAttribute('stroke-width', '1.4');
  diamond.setAttribute('stroke-linejoin', 'round');
  svg.append(diamond);
  return svg;
}
