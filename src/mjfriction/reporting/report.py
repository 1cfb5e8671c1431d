"""One report of every paper's reproductions: ``mjfriction report [--quick] [--out DIR] [--force]``.

Every reproduction registered (``mjfriction.registry.reproductions``) is run into
``<out>/<name>/`` (its ``reproduce(out, quick, progress)``), then one static page is written:
``<out>/index.html`` and ``<out>/report.md``. For each reproduction, the page gives:

* its tables (the ``.md`` files it wrote, which put our numbers beside the printed ones), as HTML tables;
* its figures, each with its caption (the title the plot carries, stored in the PNG's ``Title`` text);
* its shape criteria, passed or failed (``checks.json``, written with :func:`write_checks`);
* its wall time.

The page also gives the versions of the libraries and the total wall time. Resume: a reproduction whose
folder holds a ``done.json`` from the same mode is not rerun (``--force`` reruns everything), so a long full
report that was interrupted picks up where it stopped. Progress goes to stderr.
"""

from __future__ import annotations

import html
import json
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .tables import md_cell

__all__ = ["write_checks", "build_report", "render", "QUICK_SAME",
           "full_checks_file", "write_full_checks", "within_tolerance", "quick_against_full", "tolerance_text"]

QUICK_SAME = {"rel": 1e-6}
"""The quick tolerance of a criterion the quick form measures as the full form does (the same runs): equal
but for rounding."""


def write_checks(out: Path, checks: list[tuple]) -> Path:
    """A reproduction's shape criteria as ``checks.json``: ``(criterion, measured, target, passed)`` rows, or
    ``(criterion, measured, target, passed, quick_tolerance)``: how far the quick form's measured value may
    lie from the full form's, ``{"abs": x}`` (in the measured value's unit) or ``{"rel": r}`` (of the full
    value), default :data:`QUICK_SAME`."""
    path = Path(out) / "checks.json"
    rows = []
    for c, m, t, p, *tol in checks:
        tol = dict(tol[0]) if tol else dict(QUICK_SAME)
        if not tol or set(tol) - {"abs", "rel"}:
            raise ValueError(f"quick tolerance of {c!r}: expected {{'abs': x}} and/or {{'rel': r}}, got {tol}")
        rows.append({"criterion": c, "measured": m if isinstance(m, (int, float, str)) else str(m), "target": t,
                     "passed": bool(p), "quick_tolerance": tol})
    path.write_text(json.dumps(rows, indent=2, default=float) + "\n")
    return path


def full_checks_file(module: str) -> Path:
    """Where a reproduction's full-form criteria are kept (``full_checks.json`` beside its ``reproduce``
    module; written by ``mjfriction report --update-docs``): what its quick form is checked against."""
    import importlib.util

    spec = importlib.util.find_spec(module)
    if spec is None or spec.origin is None:
        raise ValueError(f"reproduction module {module!r} not found")
    return Path(spec.origin).with_name("full_checks.json")


def write_full_checks(report_dir: str | Path) -> list[Path]:
    """Store the full form's criteria of every reproduction done in full mode in ``report_dir`` (see
    :func:`full_checks_file`); returns the files written."""
    from .. import registry

    written = []
    for name, (_title, module) in registry.reproduction_index().items():
        sub = Path(report_dir) / name
        done = sub / "done.json"
        if not (done.is_file() and (sub / "checks.json").is_file()
                and json.loads(done.read_text()).get("mode") == "full"):
            continue
        rows = [{k: c[k] for k in ("criterion", "measured", "target", "passed")}
                for c in json.loads((sub / "checks.json").read_text())]
        path = full_checks_file(module)
        path.write_text(json.dumps(rows, indent=2, default=float) + "\n")
        written.append(path)
    return written


def within_tolerance(quick, full, tol: dict) -> bool:
    """Whether a quick measured value lies within ``tol`` (``{"abs": x, "rel": r}``) of the full one; values
    that are not numbers must be equal, and NaN matches NaN."""
    num = (int, float)
    if isinstance(quick, bool) or isinstance(full, bool) or not (isinstance(quick, num) and isinstance(full, num)):
        return type(quick) is type(full) and quick == full
    import math

    if math.isnan(quick) or math.isnan(full):
        return math.isnan(quick) and math.isnan(full)
    if math.isinf(quick) or math.isinf(full):
        return quick == full
    return abs(quick - full) <= float(tol.get("abs", 0.0)) + float(tol.get("rel", 0.0)) * abs(full)


def tolerance_text(tol: dict) -> str:
    """``{"abs": 0.005}`` -> ``"± 0.005"``, ``{"rel": 0.02}`` -> ``"± 2 %"`` (both joined with ``+``)."""
    parts = ([f"± {tol['abs']:g}"] if "abs" in tol else []) + ([f"± {100 * tol['rel']:g} %"] if "rel" in tol else [])
    return " + ".join(parts)


def quick_against_full(quick_checks: list[dict], full_checks: list[dict]) -> list[dict]:
    """Each quick criterion beside the full form's: ``{criterion, quick, full, tolerance, within}``;
    ``full`` and ``within`` are None where the full form has no such criterion."""
    full = {c["criterion"]: c["measured"] for c in full_checks}
    rows = []
    for c in quick_checks:
        tol = c.get("quick_tolerance", QUICK_SAME)
        f = full.get(c["criterion"])
        rows.append({"criterion": c["criterion"], "quick": c["measured"], "full": f, "tolerance": tol,
                     "within": None if c["criterion"] not in full else within_tolerance(c["measured"], f, tol)})
    return rows


def _load_full_checks(module: str | None) -> list[dict] | None:
    """The shipped full-form criteria of a reproduction (None where it has none)."""
    if module is None:
        return None
    try:
        return json.loads(full_checks_file(module).read_text())
    except (OSError, ValueError):
        return None


def write_captions(out: Path, captions: dict[str, str]) -> Path:
    """A reproduction's figure captions as ``captions.json`` (PNG file name -> what the figure shows that its
    title does not say); the report shows the title as the image's alt text and the caption under it."""
    path = Path(out) / "captions.json"
    path.write_text(json.dumps(captions, indent=2) + "\n", encoding="utf-8")
    return path


def _png_title(path: Path) -> str:
    """The ``Title`` text chunk of a PNG (what :func:`mjfriction.analysis.plots.save_figure` stores), or ''."""
    try:
        from PIL import Image

        with Image.open(path) as im:
            return str(im.info.get("Title", ""))
    except Exception:  # noqa: BLE001 - a caption is a nicety: an unreadable one falls back to the file name
        return ""


def _inline(text: str) -> str:
    """One line of the reproductions' Markdown as HTML: escaped, its `code` spans as <code> (they showed their
    backticks), its **bold** as <b>."""
    t = html.escape(text)
    t = re.sub(r"`([^`]+)`", r"<code>\1</code>", t)
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", t)


def _md_to_html(md: str) -> str:
    """The Markdown the reproductions write (headings, paragraphs, pipe tables) as HTML."""
    out, table = [], []

    def flush_table():
        if not table:
            return
        rows = [[c.strip().replace("\x00", "|") for c in r.replace("\\|", "\x00").strip().strip("|").split("|")]
                for r in table if not re.match(r"^\|[-| :]+\|$", r.strip())]
        head, body = rows[0], rows[1:]
        out.append("<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr></thead><tbody>"
                   + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body)
                   + "</tbody></table>")
        table.clear()
    for line in md.splitlines():
        if line.strip().startswith("|"):
            table.append(line)
            continue
        flush_table()
        if line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")) + 2, 6)
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line.strip())}</p>")
    flush_table()
    return "\n".join(out)


def build_report(out: str | Path, quick: bool = False, force: bool = False, only: list[str] | None = None,
                 progress=None, bar: bool | None = None) -> dict[str, Path]:
    """Run the reproductions (resuming) and write the page; returns ``{"html": ..., "md": ...}``. ``bar``: a
    progress bar per reproduction (its stages; default: when stderr is a terminal), else the stages' lines."""
    import importlib

    from .. import registry
    from ..run.runner import versions

    progress = progress or (lambda m: print(m, file=sys.stderr, flush=True))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    every = registry.reproduction_index()
    repros = every
    if only:
        unknown = [n for n in only if n not in every]
        if unknown:
            from ..errors import ConfigError
            raise ConfigError("--only", "one of " + ", ".join(every), got=unknown[0], has_got=True)
        repros = {n: every[n] for n in only}
    mode = "quick" if quick else "full"
    t_all = time.perf_counter()
    sections = []
    for i, (name, (title, module)) in enumerate(repros.items(), 1):
        sub = out / name
        done = sub / "done.json"
        if not force and done.is_file() and json.loads(done.read_text()).get("mode") == mode:
            progress(f"[{i}/{len(repros)}] {name}: done before, kept (--force reruns it)")
        else:
            progress(f"[{i}/{len(repros)}] {name}: {title} ({mode})")
            sub.mkdir(parents=True, exist_ok=True)
            stages = _stages(sub, mode)  # the last run's stage count: the bar's total
            done.unlink(missing_ok=True)
            t0 = time.perf_counter()
            with _StageBar(name, stages, progress, bar) as stage:
                files = importlib.import_module(module).reproduce(sub, quick=quick, progress=stage)
            (sub / "stages.json").write_text(json.dumps({mode: stage.count}) + "\n")
            done.write_text(json.dumps({"mode": mode, "wall_time_s": round(time.perf_counter() - t0, 1),
                                        "files": {k: Path(v).name for k, v in files.items()}}) + "\n")
        sections.append((name, title, sub, json.loads(done.read_text())))
    wall = time.perf_counter() - t_all
    if only:  # --only adds to the report: the other reproductions already done in this mode stay on the page
        ran = {s[0] for s in sections}
        for name, (title, _module) in every.items():
            done = out / name / "done.json"
            if name not in ran and done.is_file() and json.loads(done.read_text()).get("mode") == mode:
                sections.append((name, title, out / name, json.loads(done.read_text())))
        order = list(every)
        sections.sort(key=lambda s: order.index(s[0]))
    return render(out, sections, versions(), mode, wall)


def _stages(sub: Path, mode: str) -> int | None:
    """The stage count of the reproduction's last run in ``mode`` (None before its first)."""
    try:
        return int(json.loads((sub / "stages.json").read_text())[mode])
    except (OSError, ValueError, KeyError, TypeError):
        return None


class _StageBar:
    """The ``progress`` a reproduction calls at each stage: a bar of its stages on a terminal (the total from its
    last run, the stage's text after it), the stage's line elsewhere; counts the stages."""

    def __init__(self, name: str, total: int | None, lines, bar: bool | None):
        self.name, self.total, self.lines, self.count = name, total, lines, 0
        self._bar = None
        if bar if bar is not None else sys.stderr.isatty():
            from ..run.progress import Progress
            self._bar = Progress(total or 1, name, unit="stages")

    def __call__(self, message: str) -> None:
        if self._bar is not None:
            self._bar.set(min(self.count, self._bar.total), postfix=str(message)[:60])
        else:
            self.lines(message)
        self.count += 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.set(self._bar.total)
            self._bar.close()


@dataclass(frozen=True)
class _Section:
    """One reproduction's part of the page, independent of the format: its title line and its blocks, each
    ``(kind, ...)``: ``("checks", rows)``, ``("no_full",)``, ``("quick", rows)``, ``("table", file, text,
    has_csv)``, ``("figure", file, alt, caption)``."""

    name: str
    title: str
    meta: str
    blocks: tuple


_VERDICT = {True: "within", False: "OUTSIDE", None: "no full value"}


def _sections(sections, mode: str) -> tuple[list[_Section], dict]:
    """The page's sections read from the reproductions' folders, and the counts its summary line gives."""
    from .. import registry

    counts = {"pass": 0, "fail": 0, "q_in": 0, "q_total": 0}
    out = []
    for name, title, sub, done in sections:
        blocks = []
        checks_file = sub / "checks.json"
        if checks_file.is_file():
            checks = json.loads(checks_file.read_text())
            counts["pass"] += sum(c["passed"] for c in checks)
            counts["fail"] += sum(not c["passed"] for c in checks)
            blocks.append(("checks", checks))
            if mode == "quick":
                full = _load_full_checks(registry.reproduction_index().get(name, (None, None))[1])
                if full is None:
                    blocks.append(("no_full",))
                else:
                    cmp = quick_against_full(checks, full)
                    counts["q_total"] += len(cmp)
                    counts["q_in"] += sum(bool(r["within"]) for r in cmp)
                    blocks.append(("quick", cmp))
        for f in sorted(sub.glob("*.md")):
            blocks.append(("table", f, f.read_text(encoding="utf-8"), (sub / f"{f.stem}.csv").is_file()))
        captions = json.loads((sub / "captions.json").read_text()) if (sub / "captions.json").is_file() else {}
        for png in sorted(sub.glob("*.png")):
            alt = _png_title(png) or png.stem.replace("_", " ")  # the figure's own title: its alt text only
            blocks.append(("figure", png, alt, captions.get(png.name, "")))  # a caption says what the title does not
        out.append(_Section(name, title, f"{name}: {done.get('wall_time_s', 0):.1f} s, {done['mode']} mode",
                            tuple(blocks)))
    return out, counts


def _section_html(sec: _Section) -> str:
    name = sec.name
    parts = [f'<section id="{name}"><h2>{html.escape(sec.title)}</h2><p class="meta">{html.escape(sec.meta)}</p>']
    for kind, *b in sec.blocks:
        if kind == "checks":
            parts.append("<h3>Shape criteria</h3><table class=\"checks\"><thead><tr><th>criterion</th><th>measured</th>"
                         "<th>target</th><th>result</th></tr></thead><tbody>" + "".join(
                             f'<tr class="{"pass" if c["passed"] else "fail"}"><td>{html.escape(c["criterion"])}</td>'
                             f'<td>{html.escape(_fmt(c["measured"]))}</td><td>{html.escape(str(c["target"]))}</td>'
                             f'<td>{"pass" if c["passed"] else "FAIL"}</td></tr>' for c in b[0]) + "</tbody></table>")
        elif kind == "no_full":
            parts.append("<p class=\"meta\">No full-form numbers are kept for this reproduction.</p>")
        elif kind == "quick":
            parts.append("<h3>Quick form against the full form</h3><table class=\"quick\"><thead><tr>"
                         "<th>criterion</th><th>quick</th><th>full</th><th>tolerance</th><th>result</th>"
                         "</tr></thead><tbody>" + "".join(
                             f'<tr class="{"pass" if r["within"] else "fail"}">'
                             f'<td>{html.escape(r["criterion"])}</td><td>{html.escape(_fmt(r["quick"]))}</td>'
                             f'<td>{html.escape(_fmt(r["full"]))}</td>'
                             f'<td>{html.escape(tolerance_text(r["tolerance"]))}</td>'
                             f'<td>{_VERDICT[r["within"]]}</td></tr>' for r in b[0]) + "</tbody></table>")
        elif kind == "table":
            f, text, has_csv = b
            parts.append(f'<div class="table">{_md_to_html(text)}<p class="files">'
                         f'<a href="{name}/{f.name}">{f.name}</a>'
                         + (f' · <a href="{name}/{f.stem}.csv">{f.stem}.csv</a>' if has_csv else "") + "</p></div>")
        else:
            png, alt, cap = b
            parts.append(f'<figure><img src="{name}/{png.name}" alt="{html.escape(alt)}">'
                         + (f"<figcaption>{html.escape(cap)}</figcaption>" if cap else "")
                         + f'<p class="files"><a href="{name}/{png.name}">{png.name}</a></p></figure>')
    parts.append("</section>")
    return "".join(parts)


def _section_md(sec: _Section) -> list[str]:
    md = [f"## {sec.title}", "", sec.meta, ""]
    for kind, *b in sec.blocks:
        if kind == "checks":
            md += ["| criterion | measured | target | result |", "|---|---|---|---|"]
            md += [f"| {md_cell(c['criterion'])} | {_fmt(c['measured'])} | {md_cell(c['target'])} | "
                   f"{'pass' if c['passed'] else 'FAIL'} |" for c in b[0]] + [""]
        elif kind == "no_full":
            md += ["No full-form numbers are kept for this reproduction.", ""]
        elif kind == "quick":
            md += ["Quick form against the full form (the full numbers as kept in the reproduction's "
                   "full_checks.json):", "", "| criterion | quick | full | tolerance | result |",
                   "|---|---|---|---|---|"]
            md += [f"| {md_cell(r['criterion'])} | {_fmt(r['quick'])} | {_fmt(r['full'])} | "
                   f"{tolerance_text(r['tolerance'])} | {_VERDICT[r['within']]} |" for r in b[0]] + [""]
        elif kind == "table":
            md += [re.sub(r"^# ", "### ", b[1], flags=re.M).strip(), ""]
        else:
            png, alt, cap = b
            md += [f"![{alt}]({sec.name}/{png.name})", ""] + ([f"*{cap}*", ""] if cap else [])
    return md


_STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
          "table{border-collapse:collapse;margin:.5em 0;font-size:.9em}td,th{border:1px solid #bbb;padding:2px 6px}"
          ".table{overflow-x:auto;max-width:100%}code{font-size:.95em;background:#f3f3f3;padding:0 2px}"
          "tr.pass td:last-child{color:#060}tr.fail td:last-child{color:#b00;font-weight:bold}"
          "figure{margin:1em 0}img{max-width:100%}figcaption{font-style:italic}.meta,.files{color:#666}")


def render(out: Path, sections, vers: dict, mode: str, wall: float) -> dict[str, Path]:
    """Write ``index.html`` and ``report.md`` from the reproductions' folders: the sections read once
    (:func:`_sections`), then written per format (:func:`_section_html`, :func:`_section_md`)."""
    secs, n = _sections(sections, mode)
    ver = ", ".join(f"{k} {v}" for k, v in vers.items())
    quick = (f" {n['q_in']} of {n['q_total']} quick numbers within their stated tolerance of the full form's."
             if mode == "quick" and n["q_total"] else "")
    summary = (f"{len(sections)} reproductions, {n['pass']} shape criteria passed, {n['fail']} failed; "
               f"{wall:.0f} s of wall time here ({mode} mode).{quick} Versions: {ver}.")
    toc = "".join(f'<li><a href="#{sec.name}">{html.escape(sec.title)}</a></li>' for sec in secs)
    page = ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>mjfriction report</title><style>"
            f"{_STYLE}</style></head><body>"
            f"<h1>mjfriction: the papers reproduced</h1><p id=\"summary\">{html.escape(summary)}</p>"
            f"<ul id=\"toc\">{toc}</ul>{''.join(_section_html(sec) for sec in secs)}</body></html>\n")
    (out / "index.html").write_text(page, encoding="utf-8")
    md = [f"# mjfriction: the papers reproduced ({mode})", "", summary, ""]
    for sec in secs:
        md += _section_md(sec)
    (out / "report.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    return {"html": out / "index.html", "md": out / "report.md"}


def terminal_summary(out: str | Path, mode: str) -> str:
    """One line per reproduction done in ``mode`` ("quick" or "full"): its shape criteria passed and failed,
    the failing ones named, its wall time (what ``mjfriction report`` prints instead of the tables)."""
    from .. import registry

    lines = []
    for name, (_title, module) in registry.reproduction_index().items():
        done = Path(out) / name / "done.json"
        if not done.is_file():
            continue
        info = json.loads(done.read_text())
        if info.get("mode") != mode:
            continue
        checks_file = Path(out) / name / "checks.json"
        checks = json.loads(checks_file.read_text()) if checks_file.is_file() else []
        failed = [c["criterion"] for c in checks if not c["passed"]]
        line = (f"{name}: {len(checks) - len(failed)} of {len(checks)} shape criteria passed, "
                f"{info.get('wall_time_s', 0):.0f} s ({info.get('mode', '?')})")
        line += "; failed: " + "; ".join(failed) if failed else ""
        if mode == "quick":
            full = _load_full_checks(module)
            if full is None:
                line += "; no full-form numbers to compare"
            else:
                cmp = quick_against_full(checks, full)
                off = [r["criterion"] for r in cmp if not r["within"]]
                line += (f"; {len(cmp) - len(off)} of {len(cmp)} within tolerance of the full form"
                         + (" (outside or missing: " + "; ".join(off) + ")" if off else ""))
        lines.append(line)
    return "\n".join(lines)


def _fmt(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
