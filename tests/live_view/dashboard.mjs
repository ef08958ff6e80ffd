// The dashboard in a real browser: Debian's Chromium, headless, driven by puppeteer-core, loads
// the page a running live_view serves and checks, from the page itself, that messages arrive
// (the status element's counts) and that the plan view is drawn (canvas pixels off the
// background, the estimators' table filled). Saves a screenshot.
//
//   node dashboard.mjs URL SCREENSHOT.png [CHROMIUM]
import puppeteer from "puppeteer-core";
import { fail, sleep } from "./lib.mjs";

const [url, shot, chromium = "/usr/bin/chromium"] = process.argv.slice(2);
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage"],
});
try {
  const page = await browser.newPage();
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("console", (m) => m.type() === "error" && errors.push(m.text()));
  await page.setViewport({ width: 1500, height: 1000 });
  await page.goto(url, { waitUntil: "load", timeout: 20000 });
  // Until the filters aligned (50 s of data) and two of them are drawn, up to 60 s.
  const estimatingRows = () => page.$$eval("#estimators tbody tr",
    (r) => r.filter((x) => x.cells[1] && x.cells[1].textContent === "estimating").length);
  let st = null;
  for (let i = 0; i < 300; i++) {
    st = await page.$eval("#status", (e) => ({ ...e.dataset, text: e.textContent }));
    if (Number(st.dashboard) >= 20 && Number(st.tracks) >= 2 && (await estimatingRows()) >= 2) break;
    await sleep(200);
  }
  console.log("status:", JSON.stringify(st));
  if (!(Number(st.dashboard) >= 20)) fail("fewer than 20 dashboard messages reached the page");
  if (!(Number(st.tracks) >= 2)) fail("fewer than 2 path messages reached the page");
  if (st.state !== "live") fail(`the page says it is '${st.state}': ${st.text}`);
  await sleep(1500);  // some more of the drive drawn
  const drawn = await page.$eval("#map", (c) => {
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let lit = 0, colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      const bg = d[i] === 11 && d[i + 1] === 14 && d[i + 2] === 17;
      if (!bg) { lit++; colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]); }
    }
    return { lit, colours: colours.size, total: d.length / 4 };
  });
  const rowsShown = await page.$$eval("#estimators tbody tr", (r) => r.map((x) => x.textContent));
  const estimating = rowsShown.filter((t) => t.includes("estimating")).length;
  console.log("canvas:", JSON.stringify(drawn), "estimators:", rowsShown.length, "estimating:", estimating);
  await page.screenshot({ path: shot });
  console.log("screenshot:", shot);
  if (drawn.lit < 2000) fail(`the plan view is blank (${drawn.lit} pixels drawn)`);
  if (drawn.colours < 4) fail(`the plan view has ${drawn.colours} colours: no paths drawn`);
  if (estimating < 2) fail(`${estimating} estimator(s) shown estimating`);
  if (errors.length) fail("page errors: " + errors.join("; "));
} finally {
  await browser.close();
}
