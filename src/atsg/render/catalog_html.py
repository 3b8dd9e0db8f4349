"""``catalog.html``: the review page of a proposed catalog, one self-contained file (no server, no network).

Every part and tool with its template crop and what was read or guessed (guessed fields marked); the
person renames, sets counts and roles, deletes, merges, and draws a box on a page to add a body part,
then saves ``edits.yaml`` (JSON text, which is YAML) for ``atsg catalog MANUAL --apply edits.yaml``.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Mapping
from typing import Any

_SCRIPT = r"""
const E = {rename: {}, counts: {}, roles: {}, delete: [], merge: {}, add: []};
function save() {
  E.rename = {}; E.counts = {}; E.roles = {}; E.delete = []; E.merge = {};
  for (const row of document.querySelectorAll('tr[data-part]')) {
    const name = row.dataset.part, get = k => row.querySelector('[data-k=' + k + ']');
    if (get('name').value && get('name').value !== name) E.rename[name] = get('name').value;
    const c = get('count'), r = get('role');
    if (+c.value !== +c.dataset.was || c.dataset.guessed) E.counts[name] = +c.value;
    if (r.value !== r.dataset.was || r.dataset.guessed) E.roles[name] = r.value;
    if (get('delete').checked) E.delete.push(name);
    if (get('merge').value) E.merge[name] = get('merge').value;
  }
  const blob = new Blob([JSON.stringify(E, null, 1)], {type: 'text/yaml'});
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob); a.download = 'edits.yaml'; a.click();
}
for (const fig of document.querySelectorAll('figure[data-page]')) {
  const img = fig.querySelector('img'); let start = null; const box = fig.querySelector('.draw');
  const at = e => {
    const r = img.getBoundingClientRect(), s = img.naturalWidth / r.width * +fig.dataset.scale;
    return [(e.clientX - r.left) * s, (e.clientY - r.top) * s, e.clientX - r.left, e.clientY - r.top];
  };
  img.addEventListener('mousedown', e => { start = at(e); e.preventDefault(); });
  img.addEventListener('mousemove', e => { if (!start) return; const p = at(e);
    Object.assign(box.style, {display: 'block', left: Math.min(start[2], p[2]) + 'px',
                              top: Math.min(start[3], p[3]) + 'px', width: Math.abs(p[2] - start[2]) + 'px',
                              height: Math.abs(p[3] - start[3]) + 'px'}); });
  img.addEventListener('mouseup', e => { const p = at(e); const b = [Math.min(start[0], p[0]), Math.min(start[1], p[1]),
    Math.max(start[0], p[0]), Math.max(start[1], p[1])].map(Math.round); start = null;
    const name = prompt('Name of the body part in this box?'); box.style.display = 'none';
    if (!name) return; E.add.push({name, page: +fig.dataset.page, box: b, count: 1, role: 'body'});
    const li = document.createElement('li'); li.textContent = name + ': page ' + fig.dataset.page + ' ' + b.join(', ');
    document.getElementById('added').appendChild(li); });
}
"""

_STYLE = """body{font:14px sans-serif;margin:1em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px}
img.t{max-width:160px;max-height:120px}.g{background:#fff3cd}figure{position:relative;display:inline-block;margin:4px}
figure img{width:420px;cursor:crosshair}
.draw{position:absolute;border:2px solid #d62728;display:none;pointer-events:none}"""


def _data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def catalog_html(catalog: Mapping[str, Any], templates: Mapping[str, bytes], pages: list[tuple[bytes, float]],
                 source: str) -> str:
    """Return the review page of ``catalog`` (a proposed catalog mapping), with its template PNGs by file
    name and, per page, the PNG with what was read drawn on it and the page pixels per PNG pixel."""
    parts: Mapping[str, Any] = catalog["parts"]
    guessed = set(catalog.get("guessed") or [])
    names = list(parts)
    rows = []
    for name, p in parts.items():
        img = "".join(f'<img class="t" src="{_data_uri(templates[t])}">'
                      for t in p.get("templates", []) if t in templates)
        g = {k: f"parts.{name}.{k}" in guessed for k in ("count", "role", "rank", "hand")}
        options = "".join(f'<option value="{html.escape(n)}">{html.escape(n)}</option>' for n in names if n != name)
        role_opts = "".join(f'<option{" selected" if p["role"] == r else ""}>{r}</option>'
                            for r in ("body", "fastener"))
        rows.append(
            f'<tr data-part="{html.escape(name)}"><td>{img}</td>'
            f'<td><input data-k="name" value="{html.escape(name)}"></td>'
            f'<td>{html.escape(str(p.get("article", "")))}</td>'
            f'<td class="{"g" if g["count"] else ""}"><input data-k="count" type="number" min="1" '
            f'value="{p["count"]}" data-was="{p["count"]}"{" data-guessed=1" if g["count"] else ""}>'
            f'{" guessed" if g["count"] else ""}</td>'
            f'<td class="{"g" if g["role"] else ""}"><select data-k="role" data-was="{p["role"]}"'
            f'{" data-guessed=1" if g["role"] else ""}>{role_opts}</select></td>'
            f'<td><input type="checkbox" data-k="delete"></td>'
            f'<td><select data-k="merge"><option value=""></option>{options}</select></td></tr>')
    tools = "".join(f"<li>{html.escape(str(t.get('name')))} (article {html.escape(str(t.get('article', '-')))}, "
                    f"{t.get('count', 1)} supplied)</li>" for t in catalog.get("tools") or [])
    figures = "".join(f'<figure data-page="{i + 1}" data-scale="{scale:.4f}"><img src="{_data_uri(png)}" '
                      f'draggable="false"><div class="draw"></div><figcaption>page {i + 1}</figcaption></figure>'
                      for i, (png, scale) in enumerate(pages))
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>catalog of {html.escape(source)}</title>"
            f"<style>{_STYLE}</style></head><body><h1>Catalog read from {html.escape(source)}</h1>"
            "<p>Yellow: guessed, not read. Rename, fix counts and roles, delete what is no part, merge a part "
            "proposed twice, draw a box on a page to add a body part; then save the edits and run "
            "<code>atsg catalog MANUAL --out DIR --apply edits.yaml</code>.</p>"
            "<table><tr><th>template</th><th>name</th><th>article</th><th>count</th><th>role</th><th>delete</th>"
            f"<th>merge into</th></tr>{''.join(rows)}</table><h2>Tools supplied</h2><ul>{tools}</ul>"
            "<h2>Added body parts</h2><ul id='added'></ul><button onclick='save()'>Save edits.yaml</button>"
            f"<h2>Pages</h2>{figures}<script>{_SCRIPT}</script>"
            f"<script>const CATALOG = {json.dumps({'parts': names})};</script></body></html>\n")
