// The console page in a real browser: Debian's chromium driven by playwright-core. Loads the
// page from operator_console, waits for the live box pose, enters a goal in the form and sends
// it, then presses Cancel. Prints one JSON summary line; exit 0 when every step worked.
//
//   node page_client.mjs URL SCREENSHOT.png X Y YAW_DEG [--expect-gateway] [--until-done]
//     --expect-gateway: the operator gateway runs: the goal must be ACCEPTED or EXECUTING on the
//     page, the screenshot is taken while it runs, and Cancel must end it CANCELED.
//     --until-done: instead of Cancel, wait (up to 8 min) for the goal's terminal state.
import { chromium } from "playwright-core";

const [url, screenshot, x, y, yawDeg, ...flags] = process.argv.slice(2);
const expectGateway = flags.includes("--expect-gateway");
const untilDone = flags.includes("--until-done");
const summary = { url };
let browser;
async function fail(why) {
  process.stderr.write(`FAIL: ${why}\n${JSON.stringify(summary)}\n`);
  if (browser) await browser.close().catch(() => {});
  process.exit(1);
}

try {
  browser = await chromium.launch({
    executablePath: process.env.PIVOT_CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  const page = await browser.newPage({ viewport: { width: 920, height: 900 } });
  const consoleErrors = [];
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  // Nothing may come from anywhere but the console server.
  const foreign = [];
  page.on("request", (r) => { if (!r.url().startsWith(url) && !r.url().startsWith(url.replace("http", "ws"))) foreign.push(r.url()); });
  await page.goto(url, { waitUntil: "load", timeout: 20000 });
  summary.title = await page.title();
  await page.waitForFunction(() => document.getElementById("conn-status").textContent === "connected", null, { timeout: 20000 });
  await page.waitForFunction(() => /^x=/.test(document.getElementById("box-pose").textContent), null, { timeout: 20000 });
  summary.boxPose = await page.textContent("#box-pose");
  summary.boxSource = await page.textContent("#box-source");
  // Live: the sim clock on the page moves on.
  const t0 = await page.textContent("#sim-time");
  await page.waitForFunction((first) => document.getElementById("sim-time").textContent !== first, t0, { timeout: 20000 });
  summary.simTime = [t0, await page.textContent("#sim-time")];

  await page.fill("#goal-x", x);
  await page.fill("#goal-y", y);
  await page.fill("#goal-yaw", yawDeg);
  await page.click("#send-goal");
  await page.waitForFunction(() => window.pivotConsole.lastGoalId, null, { timeout: 5000 });
  summary.goalId = await page.evaluate(() => window.pivotConsole.lastGoalId);
  if (expectGateway) {
    await page.waitForFunction((id) => {
      const g = window.pivotConsole.goal;
      return g && g.goal_id === id && (g.status === "GOAL_ACCEPTED" || g.status === "GOAL_EXECUTING");
    }, summary.goalId, { timeout: 30000 });
    summary.goalStatus = await page.textContent("#goal-status");
    // The screenshot is of a goal in progress when EXECUTING shows up in time.
    await page.waitForFunction(() => window.pivotConsole.goal.status === "GOAL_EXECUTING", null, { timeout: 30000 }).catch(() => {});
    summary.screenshotStatus = await page.textContent("#goal-status");
    await page.screenshot({ path: screenshot, fullPage: true });
    if (untilDone) {
      const terminal = ["GOAL_SUCCEEDED", "GOAL_ABORTED", "GOAL_CANCELED", "GOAL_REJECTED"];
      await page.waitForFunction(([id, ends]) => {
        const g = window.pivotConsole.goal;
        return g && g.goal_id === id && ends.includes(g.status);
      }, [summary.goalId, terminal], { timeout: 480000, polling: 500 });
      summary.finalBoxPose = await page.textContent("#box-pose");
    } else {
      await page.click("#cancel-goal");
      await page.waitForFunction((id) => {
        const g = window.pivotConsole.goal;
        return g && g.goal_id === id && g.status === "GOAL_CANCELED";
      }, summary.goalId, { timeout: 30000 });
    }
    // The page renders on the next animation frame, which a loaded headless Chromium can delay
    // past the state change just seen (a clean-clone CI run read EXECUTING right after
    // CANCELED had arrived): read the status once the page shows the state's.
    await page.waitForFunction(() => {
      const g = window.pivotConsole.goal;
      return document.getElementById("goal-status").textContent === g.status.replace("GOAL_", "");
    }, null, { timeout: 10000 }).catch(() => {});
    summary.finalStatus = await page.textContent("#goal-status");
  } else {
    await page.screenshot({ path: screenshot, fullPage: true });
    await page.click("#cancel-goal");
    await page.waitForFunction(() => /sent cancel/.test(document.getElementById("log").textContent), null, { timeout: 5000 });
  }
  // E-stop and its release, last (the robot holds while it is engaged).
  await page.click("#estop");
  await page.waitForFunction(() => /E-STOP engaged/.test(document.getElementById("log").textContent), null, { timeout: 5000 });
  await page.click("#estop-release");
  await page.waitForFunction(() => /E-stop released/.test(document.getElementById("log").textContent), null, { timeout: 5000 });
  summary.log = await page.evaluate(() => Array.from(document.querySelectorAll("#log li")).map((l) => l.textContent));
  summary.consoleErrors = consoleErrors;
  summary.foreignRequests = foreign;
  if (consoleErrors.length) await fail(`page errors: ${consoleErrors.join("; ")}`);
  if (foreign.length) await fail(`page fetched from elsewhere: ${foreign.join(", ")}`);
  if (summary.log.some((l) => /server error/.test(l))) await fail("the server answered the page with an error status");
  await browser.close();
} catch (e) {
  await fail(e.stack ?? String(e));
}
process.stdout.write(JSON.stringify(summary) + "\n");
process.exit(0);
