"""Figures fit for a paper: formats, resolution, and PDFs without Type 3 fonts.

poppler's ``pdffonts`` is not installed on the machines this suite runs on, so the PDF is read
as bytes: every embedded font is a ``/Font`` dictionary whose ``/Subtype`` is ``/Type3`` when
matplotlib draws glyphs as PostScript procedures (its default) and ``/TrueType`` or
``/CIDFontType2`` (with a ``/FontFile2`` program) when it embeds them as Type 42.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.experiment.summary import Curves
from flexhrl_cli.render import figures

ROOT = Path(__file__).resolve().parents[2]


def fonts(pdf: bytes) -> list[str]:
    """The /Subtype of every font the PDF embeds (its objects are not compressed streams:
    matplotlib writes font dictionaries as plain objects)."""
    return re.findall(rb"/Type\s*/Font\b[^>]*?/Subtype\s*/(\w+)", pdf) + \
        re.findall(rb"/Subtype\s*/(\w+)[^>]*?/Type\s*/Font\b", pdf)


def curves() -> Curves:
    x = np.arange(1, 201)
    rng = np.random.default_rng(0)
    reward = {"flexible": rng.normal(5, 1, (3, 200)), "flat": rng.normal(0, 1, (3, 200))}
    space = {"flexible": np.tile(7000.0 + x, (3, 1)), "flat": np.full((3, 200), 3.0375e13)}
    return Curves(x, reward, space, space)


def test_a_pdf_embeds_truetype_not_type3(tmp_path) -> None:
    path = figures.state_actions_figure(curves(), tmp_path / "s.pdf", title="taxi")
    data = path.read_bytes()
    kinds = {k.decode() for k in fonts(data)}
    assert kinds, "the figure has text: it embeds a font"
    assert "Type3" not in kinds and b"/Type3" not in data
    assert b"/FontFile2" in data  # the TrueType program itself
    if shutil.which("pdffonts"):  # poppler, where it is installed
        listing = subprocess.run(["pdffonts", str(path)], capture_output=True, text=True).stdout
        assert "Type 3" not in listing


def test_the_byte_check_sees_matplotlibs_default_type3(tmp_path) -> None:
    """The check above can fail: with pdf.fonttype 3 the same figure has Type 3 fonts."""
    import matplotlib

    with matplotlib.rc_context({"pdf.fonttype": 3}):
        plt = figures._pyplot()
        fig, ax = plt.subplots()
        ax.set_title("Dialogue reward")
        fig.savefig(tmp_path / "t3.pdf")
        plt.close(fig)
    assert "Type3" in {k.decode() for k in fonts((tmp_path / "t3.pdf").read_bytes())}


@pytest.mark.parametrize("kind", figures.FORMATS)
def test_every_format_is_what_its_name_says(kind, tmp_path) -> None:
    path = figures.reward_figure(curves(), tmp_path / f"r.{kind}")
    head = path.read_bytes()[:400]
    assert {"png": head.startswith(b"\x89PNG"), "pdf": head.startswith(b"%PDF"),
            "svg": b"<svg" in head or b"<?xml" in head}[kind]


def test_dpi_sets_the_resolution(tmp_path) -> None:
    from PIL import Image

    small = figures.reward_figure(curves(), tmp_path / "a.png", dpi=60)
    large = figures.reward_figure(curves(), tmp_path / "b.png", dpi=240)
    w1, _ = Image.open(small).size
    w2, _ = Image.open(large).size
    assert 3.5 < w2 / w1 < 4.5


def _train(folder: Path) -> Path:
    result = CliRunner().invoke(app, ["train", str(ROOT / "domains" / "booking.yaml"),
                                      "--episodes", "30", "--evaluate", "0", "--out",
                                      str(folder), "-q"])
    assert result.exit_code == 0, result.output
    return folder


def test_plot_takes_format_and_dpi(tmp_path) -> None:
    run = _train(tmp_path / "run")
    result = CliRunner().invoke(app, ["plot", str(run), "--out", str(tmp_path / "p.png"),
                                      "--format", "pdf", "--dpi", "200"])
    assert result.exit_code == 0, result.output
    data = (tmp_path / "p.pdf").read_bytes()
    assert data.startswith(b"%PDF") and b"/Type3" not in data
    bad = CliRunner().invoke(app, ["plot", str(run), "--format", "jpeg"])
    assert bad.exit_code == 2 and "--format" in bad.output


def test_compare_takes_format_and_plot_takes_its_folder(tmp_path) -> None:
    folder = tmp_path / "cmp"
    result = CliRunner().invoke(app, ["compare", str(ROOT / "domains" / "booking.yaml"),
                                      "--controls", "strict,flat", "--runs", "2",
                                      "--episodes", "20", "--jobs", "1", "--out", str(folder),
                                      "--format", "svg", "--dpi", "80"])
    assert result.exit_code == 0, result.output
    assert (folder / "reward.svg").is_file() and (folder / "state_actions.svg").is_file()
    result = CliRunner().invoke(app, ["plot", str(folder), "--out", str(tmp_path / "fig.pdf")])
    assert result.exit_code == 0, result.output
    for name in ("fig-reward.pdf", "fig-state_actions.pdf"):
        data = (tmp_path / name).read_bytes()
        assert data.startswith(b"%PDF") and b"/Type3" not in data
    both = CliRunner().invoke(app, ["plot", str(folder), str(folder)])
    assert both.exit_code == 2 and "on its own" in both.output
