import { defineConfig } from 'vitest/config';

// Two projects, run in this order by `npm test`:
// - unit: Node, loads the real wasm with initSync; fast.
// - browser: builds the app, serves it with `vite preview` and drives Debian's chromium through
//   playwright-core. Slow (SwiftShader renders WebGL2 on the CPU), hence the long timeouts.
export default defineConfig({
  test: {
    projects: [
      {
        test: {
          name: 'unit',
          include: ['web/test/**/*.test.ts'],
          environment: 'node',
        },
      },
      {
        test: {
          name: 'browser',
          include: ['web/browser-test/**/*.test.ts'],
          environment: 'node',
          globalSetup: ['web/browser-test/global-setup.ts'],
          testTimeout: 120_000,
          hookTimeout: 180_000,
          // expect.poll waits on the app, and a frame can take seconds on SwiftShader when the
          // machine is busy; vitest's default of 1 s fails a working app.
          expect: { poll: { timeout: 15_000 } },
          fileParallelism: false,
        },
      },
    ],
  },
});
