/// <reference lib="webworker" />
// The core worker: it loads its own instance of the core and owns the app's one Billow, so no
// call into the core runs on the page's thread. Protocol: core-protocol.ts; the logic:
// core-session.ts; the page's side: core-client.ts.
import { loadCore } from './billow';
import type { CoreReply, CoreRequest } from './core-protocol';
import { CoreSession, transferablesOf } from './core-session';

declare const self: DedicatedWorkerGlobalScope;

const session = new CoreSession(import.meta.env.MODE === 'test');
const loaded = loadCore().then(
  () => undefined,
  (error: unknown) => (error instanceof Error ? error.message : String(error)),
);

// Requests are answered one at a time, in order: the load is awaited once, then each is synchronous.
let queue: Promise<void> = Promise.resolve();

self.addEventListener('message', (event: MessageEvent<CoreRequest>) => {
  const request = event.data;
  queue = queue.then(async () => {
    const problem = await loaded;
    const reply: CoreReply =
      problem === undefined ? session.handle(request) : { id: request.id, fatal: `The Billow core could not start: ${problem}` };
    self.postMessage(reply, transferablesOf(reply));
  });
});
