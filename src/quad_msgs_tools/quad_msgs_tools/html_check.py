"""Render one of the suite's HTML pages in headless Chromium and report what loaded.

The review (``quad-review --report``) and the design report (``quad-design report``) are
single self-contained pages; their tests open them in a real browser, as a user would.
A small script injected into ``<head>`` records every error event and, once the page
has loaded, writes the ``naturalWidth`` of each image into the DOM, which
``--dump-dom`` then returns. No rclpy, no network: Debian's ``chromium`` package only.
"""

import json
import shutil
import subprocess

__all__ = ["find_chromium", "render_image_check"]

_PROBE = """<script>
window.__errs = [];
window.addEventListener('error', function (e) {
  window.__errs.push(String(e.message || (e.target && (e.target.tagName + ' failed'))));
}, true);
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var out = document.createElement('pre'); out.id = 'imgcheck';
  out.textContent = JSON.stringify({widths: imgs.map(function (i) { return i.naturalWidth; }),
                                    errors: window.__errs});
  document.body.appendChild(out);
});
</script>"""

_MARK = '<pre id="imgcheck">'


def find_chromium():
    """Path of a Chromium executable on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def render_image_check(html, workdir, exe=None, timeout=120.0):
    """Load ``html`` in headless Chromium and return what its images and errors were.

    Parameters
    ----------
    html : str
        The page's text (it must have a ``<head>``).
    workdir : pathlib.Path
        Scratch directory for the probed copy of the page and the browser profile.
    exe : str, optional
        Chromium executable (default :func:`find_chromium`).
    timeout : float
        Wall-clock limit of the browser run [s].

    Returns
    -------
    check : dict
        ``widths`` (naturalWidth of every image, in page order; 0 = not decoded) and
        ``errors`` (error events seen while loading).
    stderr : str
        The browser's log (``--enable-logging=stderr``), for console-error checks.

    Raises
    ------
    RuntimeError
        No Chromium, a browser failure (with its log), or a page whose load handler did
        not run.
    """
    exe = exe or find_chromium()
    if exe is None:
        raise RuntimeError("no chromium on PATH (Debian: apt-get install chromium)")
    probe = workdir / "probe.html"
    probe.write_text(html.replace("<head>", "<head>" + _PROBE, 1))
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={workdir / 'profile'}", "--enable-logging=stderr",
           "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if res.returncode != 0:
        raise RuntimeError(f"chromium exited {res.returncode}: {res.stderr[-2000:]}")
    start = res.stdout.find(_MARK)
    if start < 0:
        raise RuntimeError("the page's load handler did not run")
    body = res.stdout[start + len(_MARK):res.stdout.find("</pre>", start)]
    return json.loads(body.replace("&quot;", '"').replace("&amp;", "&")), res.stderr
