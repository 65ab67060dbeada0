"""report.html: the report's Markdown as one page, figures inlined, the videos of `paper
--videos` beside it and playing; parsed here, and loaded in headless Chromium by one slow
test."""

from __future__ import annotations

import base64
import tempfile
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.report.html import markdown_to_html

QUICK = ["--set", "sim.e_ca0=150", "--set", "sim.ca_start=[300,250]"]


class Page(HTMLParser):
    """The tags of a page with their attributes, and the text of each table cell."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.cells: list[str] = []
        self._cell: list[str] | None = None
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        if tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag in ("td", "th") and self._cell is not None:
            self.cells.append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)

    def all(self, tag: str) -> list[dict[str, str | None]]:
        return [attrs for name, attrs in self.tags if name == tag]


def test_the_converter_on_each_kind_of_block(tmp_path: Path) -> None:
    (tmp_path / "figures").mkdir()
    png = b"\x89PNG\r\n\x1a\n not really"
    (tmp_path / "figures" / "f.png").write_bytes(png)
    text = "\n".join([
        "# Title", "", "Some `code` and **bold** < 3.", "", "| a | b |", "|---|---|",
        "| x\\|y | 2 |", "", "- one", "- two", "", "![f.png](figures/f.png)", "",
        "ps, trial 3: [v.mp4](videos/v.mp4)", "ps+bn, trial 4: [w.mp4](videos/w.mp4)"])
    page = Page(markdown_to_html(text, tmp_path))
    assert [t for t, _ in page.tags if t in ("h1", "p", "table", "ul", "li", "img")] == [
        "h1", "p", "table", "ul", "li", "li", "img"]
    assert page.cells == ["a", "b", "x|y", "2"]
    (img,) = page.all("img")
    assert base64.b64decode(str(img["src"]).split(",", 1)[1]) == png
    assert [s["src"] for s in page.all("source")] == ["videos/v.mp4", "videos/w.mp4"]
    assert len(page.all("video")) == 2 and page.all("div") == [{"class": "videos"}]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--seeds", "1", "--trials", "20", *QUICK, "--workers", "1",
                 "--videos", "--quiet", "--out", str(out)]) == 0
    return out


def test_the_page_holds_the_reports_tables_figures_and_videos(report: Path) -> None:
    page = Page((report / "report.html").read_text())
    markdown = (report / "report.md").read_text()
    figures = sorted((report / "figures").iterdir())
    images = page.all("img")
    assert len(images) == len(figures) >= 4
    assert all(str(i["src"]).startswith("data:image/png;base64,") for i in images)
    assert sorted(base64.b64decode(str(i["src"]).split(",", 1)[1]) for i in images) == sorted(
        f.read_bytes() for f in figures)
    assert len(page.all("table")) == sum(1 for line in markdown.splitlines()
                                         if line.startswith("|---"))
    assert "492.93" in page.cells and "`sim.vr`" not in page.cells
    sources = [str(s["src"]) for s in page.all("source")]
    videos = sorted(p.name for p in (report / "videos").iterdir())
    assert sorted(Path(s).name for s in sources) == videos
    assert all((report / s).is_file() for s in sources)
    # The first and the last success of each task x method that has one, lowest seed.
    for run in (p for p in report.iterdir() if (p / "trials.csv").is_file()):
        wins = [line.split(",")[0] for line in (run / "trials.csv").read_text().splitlines()[1:]
                if line.split(",")[1] == "1"]
        shown = sorted(int(v.rsplit("-t", 1)[1][:4]) for v in videos if v.startswith(run.name))
        assert shown == sorted({int(wins[0]), int(wins[-1])}) if wins else shown == []


@pytest.mark.slow
def test_the_page_in_headless_chromium(report: Path, tmp_path: Path) -> None:
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    if not Path("/usr/bin/chromedriver").exists():
        pytest.skip("Debian's chromium-driver is not installed (.ci/run installs it)")
    options = webdriver.ChromeOptions()
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1400,1600",
                 f"--user-data-dir={tempfile.mkdtemp(dir=tmp_path)}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        driver.get((report / "report.html").as_uri())
        deadline = time.monotonic() + 30
        script = ("return [[...document.images].map(i => i.complete && i.naturalWidth > 0),"
                  " [...document.querySelectorAll('video')].map(v => v.readyState)]")
        while True:
            images, videos = driver.execute_script(script)
            if (all(images) and all(state >= 2 for state in videos)) or \
                    time.monotonic() > deadline:
                break
            time.sleep(0.2)
        driver.execute_script("document.querySelector('.videos').scrollIntoView()")
        driver.save_screenshot(str(tmp_path / "report.png"))
        console = driver.get_log("browser")
    finally:
        driver.quit()
    assert len(images) >= 4 and all(images)
    assert len(videos) >= 4 and all(state >= 2 for state in videos), videos
    assert [entry for entry in console if entry["level"] == "SEVERE"] == []
    assert (tmp_path / "report.png").stat().st_size > 10_000
    print(f"screenshot: {tmp_path / 'report.png'}")
