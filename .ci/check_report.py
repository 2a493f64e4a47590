"""Open the generated report in headless Chromium; fail if a figure is missing, a figure
is empty, or the browser reports an error on the page."""
import json, os, re, subprocess, sys, tempfile

report = os.path.abspath(sys.argv[1])
summary = json.load(open(os.path.join(report, "summary.json")))
url = "file://" + os.path.join(report, "index.html")
flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-logging=stderr", "--v=0"]
chromium = next(c for c in ["chromium", "chromium-browser", "google-chrome"] if subprocess.call(["which", c], stdout=subprocess.DEVNULL) == 0)
with tempfile.TemporaryDirectory() as profile:
    dom = subprocess.run([chromium, *flags, f"--user-data-dir={profile}", "--dump-dom", url], capture_output=True, text=True, timeout=300)
with tempfile.TemporaryDirectory() as profile:
    shot = os.path.join(report, "screenshot.png")
    snap = subprocess.run([chromium, *flags, f"--user-data-dir={profile}", f"--screenshot={shot}", "--window-size=1100,4000", url], capture_output=True, text=True, timeout=300)
html = dom.stdout
errors = [l for l in (dom.stderr + snap.stderr).splitlines() if "CONSOLE" in l or "Uncaught" in l or "Failed to load" in l]
figures = summary["figures"]
svgs = re.findall(r"<svg[\s\S]*?</svg>", html)
problems = []
if dom.returncode != 0 or not html.strip():
    problems.append(f"chromium could not render the page (exit {dom.returncode})")
if len(svgs) != figures or figures < 7:
    problems.append(f"{len(svgs)} figures rendered, summary.json lists {figures} (need >= 7)")
for k, s in enumerate(svgs):
    if len(re.findall(r"<(path|rect|polyline|line|circle|text)\b", s)) < 10:
        problems.append(f"figure {k + 1} is empty")
for sec in ["params", "stiffness", "jet", "nonlinear", "bode", "linear", "tradeoff"]:
    if f'id="{sec}"' not in html:
        problems.append(f"section {sec} missing")
if errors:
    problems.append("browser errors: " + "; ".join(errors[:5]))
if not os.path.exists(shot) or os.path.getsize(shot) < 20000:
    problems.append("no screenshot (or a blank one)")
if problems:
    print("report check FAILED:\n  " + "\n  ".join(problems))
    sys.exit(1)
print(f"report check: {len(svgs)} figures rendered in Chromium, no page errors, screenshot {shot} ({os.path.getsize(shot)} bytes)")
