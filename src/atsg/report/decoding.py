"""The report's view of what decoding did (``decode.json``): per instruction image, the candidates it
refused at or above their threshold and those it took below it, each with its reason; then the images
it searched greedily, the types it went back for, and whether it kept the detector's own choice."""

from __future__ import annotations

from html import escape

from ..io.run_folder import DecodeRecord


def decoding_tab(record: DecodeRecord) -> str:
    """Return the decoding tab's HTML: a summary line, then one list per image that decoding changed."""
    refused = sum(not n.taken for n in record.notes)
    below = len(record.notes) - refused
    head = (f'<p id="decode-summary">Decoding took {record.taken} of {record.candidates} candidates: '
            f'<span class="tag refused">refused {refused}</span> at or above their threshold, '
            f'<span class="tag below">took {below}</span> below it.</p>')
    if record.reverted:
        head += f'<p class="warn" id="decode-reverted">{escape(record.reverted)}</p>'
    by_image: dict[tuple[int, str], list[str]] = {}
    for n in record.notes:
        kind = "below" if n.taken else "refused"
        by_image.setdefault((n.step, n.image), []).append(
            f'<li class="{kind}"><span class="tag {kind}">{"taken below" if n.taken else "refused"}</span> '
            f'<b>{escape(n.label)}</b> {n.score:.3f} (threshold {n.threshold:g}): '
            f'{escape(n.reason.removeprefix("refused: "))}</li>')
    lists = "".join(f'<div class="decode-image" data-image="{step}"><h4>Image {step} <span class="why">'
                    f'{escape(name)}</span> <span class="badge">{len(items)}</span></h4><ul>{"".join(items)}</ul></div>'
                    for (step, name), items in sorted(by_image.items()))
    if not lists:
        lists = '<p class="muted" id="decode-none">Decoding took what the detector kept, in every image.</p>'
    extra = "".join(f"<li>{escape(t)}</li>" for t in (*record.fallbacks, *record.repairs))
    return head + lists + (f'<ul id="decode-notes">{extra}</ul>' if extra else "")
