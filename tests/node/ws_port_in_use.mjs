// SPDX-License-Identifier: Apache-2.0
// The probe (a FoxgloveServer) on a port another socket listens on ends
// with a non-zero status and a message naming the address and port; a bad
// --listen is refused naming what is wrong.
import assert from "node:assert/strict";
import net from "node:net";

import { run, startProbe, withTimeout } from "./probe.mjs";

async function main() {
  const holder = net.createServer();
  await new Promise((resolve) => holder.listen(0, "127.0.0.1", resolve));
  const { port } = holder.address();

  const probe = startProbe(["--port", String(port)]);
  const { code } = await withTimeout(probe.exited, 10000, "the probe to give up");
  console.log(`port ${port} in use: exit ${code}, stderr: ${probe.stderr().trim()}`);
  assert.notEqual(code, 0);
  assert.match(probe.stderr(),
               new RegExp(`cannot listen on 127\\.0\\.0\\.1:${port}: Address already in use`));
  holder.close();

  for (const [listen, why] of [["127.0.0.1", /missing port/],
                               ["127.0.0.1:70000", /port 70000 out of range/],
                               ["example.org:80", /bad address "example.org"/]]) {
    const bad = startProbe(["--listen", listen]);
    const exit = await withTimeout(bad.exited, 10000, `--listen ${listen}`);
    console.log(`--listen ${listen}: exit ${exit.code}, stderr: ${bad.stderr().trim()}`);
    assert.equal(exit.code, 2);
    assert.match(bad.stderr(), why);
  }
}

run(main);
