// Flat config: typescript-eslint's type-aware recommended rules over the app, its tests and configs,
// and for the tests the vitest plugin's rules that make a test able to fail. Layout is Prettier's
// (`npm run test:format`), so no rule here is about layout.
import js from '@eslint/js';
import vitest from '@vitest/eslint-plugin';
import tseslint from 'typescript-eslint';

export default tseslint.config(
  { ignores: ['web/pkg/**', 'dist/**', 'target/**', 'node_modules/**', 'test-results/**', 'out/**'] },
  js.configs.recommended,
  {
    files: ['**/*.ts'],
    extends: [...tseslint.configs.recommendedTypeChecked],
    languageOptions: {
      parserOptions: { projectService: true, tsconfigRootDir: import.meta.dirname },
    },
    rules: {
      '@typescript-eslint/no-unused-vars': ['error', { argsIgnorePattern: '^_' }],
      '@typescript-eslint/consistent-type-imports': 'error',
      eqeqeq: ['error', 'always'],
    },
  },
  {
    files: ['web/test/**/*.test.ts', 'web/browser-test/**/*.test.ts'],
    plugins: { vitest },
    rules: {
      ...vitest.configs.recommended.rules,
      // A test asserts: through expect (expect.poll too), fast-check's fc.assert (a property that
      // returns false fails), or a helper named expectSomething that calls expect itself.
      'vitest/expect-expect': ['error', { assertFunctionNames: ['expect', 'expect*', 'fc.assert'] }],
      // A skipped test tests nothing; one that only runs focused hides the others.
      'vitest/no-disabled-tests': 'error',
      'vitest/no-focused-tests': 'error',
      // An `if` in a test body runs its asserts, or returns early, on one outcome only.
      'vitest/no-conditional-in-test': 'error',
      'vitest/no-conditional-tests': 'error',
      'vitest/valid-title': 'error',
      // app.test.ts checks each test's page for console and page errors in afterEach.
      'vitest/no-standalone-expect': ['error', { additionalTestBlockFunctions: ['afterEach'] }],
      // vitest's expect takes the message shown on failure as a second argument.
      'vitest/valid-expect': ['error', { maxArgs: 2 }],
    },
  },
  {
    files: ['scripts/**/*.mjs', 'eslint.config.js'],
    languageOptions: {
      globals: { console: 'readonly', process: 'readonly', URL: 'readonly', performance: 'readonly' },
    },
  },
);
