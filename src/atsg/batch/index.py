"""``index.html``: one self-contained page listing every manual of a batch, sortable and filterable.

No server and no network: the thumbnails are inlined as small PNGs, and the links to each manual's
``report.html`` are relative, so the batch folder can be moved or shared as it is.
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path

from .summary import Row

THUMB_WIDTH = 160  # pixels: a thumbnail says which manual it is, the report shows the rest

_STYLE = """
body{font:14px system-ui,sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;width:100%}th,td{padding:4px 8px;border-bottom:1px solid #ddd;text-align:left}
th{cursor:pointer;background:#f4f4f4;user-select:none}th.asc::after{content:" \\25b2"}th.desc::after{content:" \\25bc"}
td.num{text-align:right;font-variant-numeric:tabular-nums}img{max-width:160px;display:block}
.consistent{color:#17692b}.inconsistent{color:#a05a00}.bad_input,.crashed,.timeout{color:#b00020}.skipped{color:#555}
#bar{margin:.5em 0 1em}#bar input,#bar select{font:inherit;margin-right:1em}
"""

_SCRIPT = """
const rows=[...document.querySelectorAll('tbody tr')];
const q=document.getElementById('q'),st=document.getElementById('status'),n=document.getElementById('shown');
function filter(){let k=0;for(const r of rows){const ok=(!st.value||r.dataset.status===st.value)&&
 r.dataset.name.toLowerCase().includes(q.value.toLowerCase());r.hidden=!ok;k+=ok}n.textContent=k}
q.oninput=filter;st.onchange=filter;
document.querySelectorAll('th').forEach((th,i)=>th.onclick=()=>{const asc=!th.classList.contains('asc');
 document.querySelectorAll('th').forEach(t=>t.classList.remove('asc','desc'));th.classList.add(asc?'asc':'desc');
 const key=r=>{const c=r.children[i];const v=c.dataset.v??c.textContent;return c.classList.contains('num')?
 (v===''?-Infinity:parseFloat(v)):v.toLowerCase()};
 rows.sort((a,b)=>{const x=key(a),y=key(b);return (x<y?-1:x>y?1:0)*(asc?1:-1)});
 const tb=document.querySelector('tbody');rows.forEach(r=>tb.appendChild(r))});
filter();
"""

_COLUMNS = (("name", False), ("status", False), ("images", True), ("detections", True), ("units", True),
            ("corrections", True), ("makespan", True), ("seconds", True), ("reason", False))


def index_html(out: Path, rows: tuple[Row, ...]) -> str:
    """Return the page: one row per manual with its status, figures, thumbnail and report link."""
    statuses = sorted({r.status for r in rows})
    head = "".join(f"<th>{html.escape(c)}</th>" for c, _ in _COLUMNS) + "<th>thumbnail</th>"
    body = "\n".join(_row(out, r) for r in rows)
    options = "".join(f'<option value="{html.escape(s)}">{html.escape(s)}</option>' for s in statuses)
    counts = ", ".join(f"{sum(r.status == s for r in rows)} {s}" for s in statuses)
    return (f"<!doctype html><html lang=en><meta charset=utf-8><title>atsg batch: {len(rows)} manuals</title>"
            f"<style>{_STYLE}</style><h1>{len(rows)} manuals</h1><p>{html.escape(counts)}</p>"
            f'<div id=bar><input id=q placeholder="filter by name"><select id=status><option value="">every status'
            f"</option>{options}</select><span id=shown></span> shown</div>"
            f"<table><thead><tr>{head}</tr></thead><tbody>\n{body}\n</tbody></table>"
            f"<script>{_SCRIPT}</script></html>\n")


def _row(out: Path, r: Row) -> str:
    cells = []
    for col, numeric in _COLUMNS:
        value = getattr(r, col)
        text = "" if value is None else f"{value:g}" if isinstance(value, float) else str(value)
        if col == "status" and r.ended:
            text = f"{value} ({r.ended})"
        if col == "name" and r.report:
            text_html = f'<a href="{html.escape(r.report)}">{html.escape(text)}</a>'
        else:
            text_html = html.escape(text)
        cls = ' class="num"' if numeric else f' class="{html.escape(r.status)}"' if col == "status" else ""
        cells.append(f"<td{cls}>{text_html}</td>")
    thumb = _thumbnail(out / r.name, _step_names(out / r.name))
    cells.append(f'<td><img alt="" src="{thumb}"></td>' if thumb else "<td></td>")
    return (f'<tr data-name="{html.escape(r.name)}" data-status="{html.escape(r.status)}">{"".join(cells)}</tr>')


def _thumbnail(folder: Path, steps_named: set[str] | None) -> str | None:
    """Return a data URI of the manual's first step overlay (or its ATSG drawing), THUMB_WIDTH wide."""
    picks = sorted((folder / "overlays").glob("*.png")) if (folder / "overlays").is_dir() else []
    steps = [p for p in picks if steps_named is None or p.stem in steps_named] or picks
    source = steps[0] if steps else folder / "atsg.png"
    if not source.is_file():
        return None
    from PIL import Image

    try:
        with Image.open(source) as im:
            im.thumbnail((THUMB_WIDTH, THUMB_WIDTH * 2))
            buf = io.BytesIO()
            im.convert("RGB").save(buf, format="PNG", optimize=True)
    except (OSError, ValueError):
        return None
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _step_names(folder: Path) -> set[str] | None:
    """Return the names of the step images that ``images.json`` lists (None if it cannot be read)."""
    try:
        images = json.loads((folder / "images.json").read_text(encoding="utf-8"))["images"]
        return {i["image"] for i in images if i.get("kind") != "parts"}
    except (OSError, ValueError, KeyError, TypeError):
        return None
