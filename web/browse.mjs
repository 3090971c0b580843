// Drives headless Chromium over the DevTools protocol (Node's built-in WebSocket; run with
// `node --experimental-websocket` on Node 20): opens a URL, waits in real time, reads the page's
// status line twice, the error box and the digest, collects every console error, exception and
// error-level log entry, and takes a screenshot. Prints one JSON object.
//
// Usage: [FILE_INPUT=path] [DROP_FILE=path] node --experimental-websocket web/browse.mjs URL SECONDS SHOT.png|- -- CHROMIUM_FLAGS...
import { spawn } from "node:child_process";
import { mkdtempSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, secondsArg, shot, sep, ...flags] = process.argv.slice(2);
if (!url || sep !== "--") {
  console.error("usage: browse.mjs URL SECONDS SHOT.png|- -- CHROMIUM_FLAGS...");
  process.exit(2);
}
const seconds = Number(secondsArg);
const profile = mkdtempSync(join(tmpdir(), "chaoslab-chromium-"));
const chromium = spawn("chromium", [...flags, `--user-data-dir=${profile}`,
  "--remote-debugging-port=0", "about:blank"], { stdio: ["ignore", "ignore", "pipe"] });
const fail = (why) => { console.error(why); chromium.kill("SIGKILL"); process.exit(1); };
setTimeout(() => fail("timed out driving chromium"), (seconds + 90) * 1000).unref();

const endpoint = await new Promise((resolve, reject) => {
  let log = "";
  chromium.stderr.on("data", (d) => {
    log += d;
    const m = log.match(/DevTools listening on (ws:\/\/\S+)/);
    if (m) resolve(m[1]);
  });
  chromium.on("exit", (code) => reject(new Error(`chromium exited (${code}): ${log.slice(-2000)}`)));
}).catch((e) => {
  // The browser died before it could be driven (no page was loaded): exit 3, which
  // web/test.sh retries once; a failure of the page itself exits 1.
  console.error(String(e));
  process.exit(3);
});

const ws = new WebSocket(endpoint);
await new Promise((r, j) => { ws.onopen = r; ws.onerror = () => j(new Error("no websocket")); })
  .catch((e) => fail(String(e)));
let nextId = 1;
const pending = new Map();
const errors = [];
ws.onmessage = (ev) => {
  const msg = JSON.parse(ev.data);
  if (msg.id && pending.has(msg.id)) {
    const { resolve, reject } = pending.get(msg.id);
    pending.delete(msg.id);
    msg.error ? reject(new Error(JSON.stringify(msg.error))) : resolve(msg.result);
    return;
  }
  const p = msg.params || {};
  if (msg.method === "Runtime.consoleAPICalled" && (p.type === "error" || p.type === "assert")) {
    errors.push("console." + p.type + ": " + p.args.map((a) => a.value ?? a.description ?? "").join(" "));
  } else if (msg.method === "Runtime.exceptionThrown") {
    const d = p.exceptionDetails || {};
    errors.push("exception: " + (d.exception?.description ?? d.text ?? "?"));
  } else if (msg.method === "Log.entryAdded" && p.entry?.level === "error") {
    errors.push("log: " + p.entry.text + (p.entry.url ? " (" + p.entry.url + ")" : ""));
  }
};
const send = (method, params = {}, sessionId) => new Promise((resolve, reject) => {
  const id = nextId++;
  pending.set(id, { resolve, reject });
  ws.send(JSON.stringify({ id, method, params, ...(sessionId ? { sessionId } : {}) }));
});
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const { targetId } = await send("Target.createTarget", { url: "about:blank" });
const { sessionId } = await send("Target.attachToTarget", { targetId, flatten: true });
for (const domain of ["Runtime", "Log", "Page"]) await send(domain + ".enable", {}, sessionId);
await send("Page.navigate", { url }, sessionId);
const read = async () => (await send("Runtime.evaluate", {
  returnByValue: true,
  expression: `(() => { const t = (id) => document.getElementById(id);
    return { status: t("status")?.textContent ?? null,
             error: t("error") && !t("error").hidden ? t("error").textContent : null,
             digest: t("digest")?.textContent || null }; })()`,
}, sessionId)).result.value;

await sleep(seconds * 500);
const first = await read();
// FILE_INPUT=path: choose that file in the page's file input (#robot-file) after the first reading.
if (process.env.FILE_INPUT) {
  await send("DOM.enable", {}, sessionId);
  const { root } = await send("DOM.getDocument", {}, sessionId);
  const { nodeId } = await send("DOM.querySelector",
    { nodeId: root.nodeId, selector: "#robot-file" }, sessionId);
  await send("DOM.setFileInputFiles", { files: [process.env.FILE_INPUT], nodeId }, sessionId);
}
// DROP_FILE=path: drag that file from outside and drop it on the middle of the canvas.
if (process.env.DROP_FILE) {
  const { result } = await send("Runtime.evaluate", { returnByValue: true, expression:
    "(() => { const r = document.getElementById('lab').getBoundingClientRect(); " +
    "return [r.left + r.width / 2, r.top + r.height / 2]; })()" }, sessionId);
  const [x, y] = result.value;
  const data = { items: [], files: [process.env.DROP_FILE], dragOperationsMask: 1 };
  for (const type of ["dragEnter", "dragOver", "drop"]) {
    await send("Input.dispatchDragEvent", { type, x, y, data }, sessionId);
  }
}
await sleep(seconds * 500);
const second = await read();
if (shot !== "-") {
  const { data } = await send("Page.captureScreenshot", { format: "png" }, sessionId);
  writeFileSync(shot, Buffer.from(data, "base64"));
}
console.log(JSON.stringify({ url, first, second, errors }, null, 1));
ws.close();
chromium.kill("SIGTERM");
process.exit(0);
