// Serves the built app once for all browser test files; each reads its address with inject('baseUrl').
import type { TestProject } from 'vitest/node';
import { serveBuiltApp } from './serve-app';

declare module 'vitest' {
  export interface ProvidedContext {
    baseUrl: string;
  }
}

export default async function setup(project: TestProject): Promise<() => Promise<void>> {
  const app = await serveBuiltApp();
  project.provide('baseUrl', app.url);
  return () => app.close();
}
