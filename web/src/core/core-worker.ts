/// <reference lib="webworker" />
// The core worker: it loads its own instance of the core and owns the app's one Billow, so no
// call into the core runs on the page's thread. Protocol: core-protocol.ts; the logic:
// core-session.ts; the page's side: core-client.ts.
import { loadCore } from './billow';
import type { CoreReply, CoreRequest } from './core-protocol';
import { CoreSession, transferablesOf } from './core-session';

declare const self: DedicatedWorkerGlobalScope;

const session = new CoreSession({ allowTrap: import.meta.env.MODE === 'test' });
const loaded = loadCore().then(
  () => undefined,
  (error: unknown) => (error instanceof Error ? error.message : String(error)),
);

/** Received and not started: a seek running in slices looks at the first to see if it is superseded. */
const waiting: CoreRequest[] = [];
let running = false;

const post = (reply: CoreReply) => self.postMessage(reply, transferablesOf(reply));

async function run(): Promise<void> {
  running = true;
  const problem = await loaded;
  for (let request = waiting.shift(); request; request = waiting.shift()) {
    const id = request.id;
    post(
      problem === undefined
        ? await session.handle(request, { waiting: () => waiting, progress: (done) => post({ id, progress: done }) })
        : { id, fatal: `The Billow core could not start: ${problem}` },
    );
  }
  running = false;
}

self.addEventListener('message', (event: MessageEvent<CoreRequest>) => {
  waiting.push(event.data);
  if (!running) void run();
});
