// The legacy `#p=` recipe: what recipeLink writes, readLegacyRecipe reads back, and damaged
// values say what is wrong with them.
import { describe, expect, it } from 'vitest';
import { readLegacyRecipe, recipeLink } from '../src/links/legacy-recipe';

function valueOf(link: string): string {
  return link.split('#p=')[1];
}

describe('readLegacyRecipe', () => {
  it('reads back what recipeLink writes, text outside ASCII included', () => {
    const recipe = { seed: 42, note: 'é ✓', emitters: [{ spacing: 0.3 }] };
    expect(readLegacyRecipe(valueOf(recipeLink('http://x/#old', recipe)))).toEqual({ ok: true, recipe });
  });

  it('names what is wrong with a damaged value', () => {
    const cases: [string, RegExp][] = [
      ['%%%', /not base64url/],
      ['eyJzZWVk', /not hold valid JSON.*cut short/], // `{"seed` cut short
      [valueOf(recipeLink('http://x/', [1, 2])), /JSON object/],
      ['_w', /decode to text/], // the byte 0xff alone is no UTF-8
    ];
    for (const [raw, problem] of cases) {
      expect(readLegacyRecipe(raw), raw).toEqual({ ok: false, problem: expect.stringMatching(problem) as unknown });
    }
  });
});
