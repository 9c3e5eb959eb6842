"""The page's table of numbers (ISE, margins, beta interval per channel) as HTML: every user
string escaped, the numbers as the analysis gives them."""

from __future__ import annotations

import html

import numpy as np

__all__ = ["numbers_html"]


def _fmt(v, unit=""):
    if v is None:
        return "none"
    if isinstance(v, float) and not np.isfinite(v):
        return str(v)
    return f"{v:.4g}{unit}"


def numbers_html(ev, gen: int) -> str:
    """The table of evaluation ``ev`` (:class:`~dobadrc.app.Evaluation`), update ``gen``."""
    if not ev.ok:
        return (f'<div id="message" style="color:#b00">refused: {html.escape(ev.message)}</div>'
                "<div style='font-size:80%'>the plots (greyed) show the last accepted values"
                "</div>")  # fmt: skip
    verdict = "stable" if ev.stable else "unstable"
    color = "#070" if ev.stable else "#b00"
    rows = []
    for name, ise in ev.ise.items():
        m = ev.analysis.get(name)
        mm = m.margins if m is not None else None
        if mm is None:
            extra = "<td colspan=5>margins: computing ...</td>"
        elif "error" in mm:
            extra = f"<td colspan=5>{html.escape(str(mm['error']))}</td>"
        else:
            dm = mm["delay_margin_s"]
            extra = (
                f"<td>{_fmt(mm['gain_margin_lower'])} .. {_fmt(mm['gain_margin_upper'])}</td>"
                f"<td>{_fmt(mm['phase_margin_deg'], ' deg')}</td>"
                f"<td>{_fmt(dm if dm is None else dm * 1e3, ' ms')}</td>"
                f"<td>{_fmt(mm['disk_margin'])}</td>"
                f"<td>({_fmt(mm['beta_scale_min'] or 0.0)}, {_fmt(mm['beta_scale_max'])})</td>"
            )  # fmt: skip
        tag = html.escape(name, quote=True)
        # four significant digits shown; every digit in the title (hover), as run gives it
        full = repr(float(ise))
        rows.append(f'<tr><td>{tag}</td><td><span id="ise-{tag}" title="{full}">{ise:.4g}'
                    f"</span></td>{extra}</tr>")  # fmt: skip
    return (
        f'<div><b id="verdict" style="color:{color}">{verdict}</b> ({ev.status}); run time '
        f'<span id="run-time">{ev.run_time_s * 1e3:.1f}</span> ms; update {gen}</div>'
        '<table style="border-collapse:collapse" cellpadding=4><tr><th>channel</th><th>ISE</th>'
        "<th>gain margins</th><th>phase margin</th><th>delay margin</th><th>disk margin</th>"
        "<th>beta interval</th></tr>" + "".join(rows) + "</table>"
        f"<div id='margins-on' style='font-size:80%'>margins and interval: {_on(ev)}</div>"
    )


def _on(ev) -> str:
    """What the margins are of, in words (every channel's, once)."""
    said = []
    for a in ev.analysis.values():
        on = (a.margins or {}).get("on")
        if on is not None and on not in said:
            said.append(on)
    words = {"plant": "each channel's loop on the plant, the other loops closed, linearised at "
                      "the operating point (as dobadrc robust --config F --margins)",
             "nominal chain": "the loop on the nominal chain e^(n) = beta u + xi"}  # fmt: skip
    text = "; ".join(html.escape(words.get(o, o)) for o in said) or "computing ..."
    return text + " (sampled when the controllers are)"
