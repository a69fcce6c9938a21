"""The /docs page: the API described from its own OpenAPI document, in one self-contained HTML page.

No script from a CDN: a robot's network is often offline, and the page must work there too.
"""
from __future__ import annotations

import html
import json
from typing import Any

from vta_runtime.web.errors import _ROWS


def _schema_html(schema: Any, components: dict[str, Any]) -> str:
    if not schema:
        return ""
    ref = schema.get("$ref", "") if isinstance(schema, dict) else ""
    name = ref.rsplit("/", 1)[-1] if ref else ""
    body = components.get(name, schema) if name else schema
    return (f"<details><summary><code>{html.escape(name or 'schema')}</code></summary>"
            f"<pre>{html.escape(json.dumps(body, indent=2))}</pre></details>")


def docs_page(spec: dict[str, Any]) -> str:
    """HTML for every path and method of `spec`, their bodies' schemas and the table of error codes."""
    comps = spec.get("components", {}).get("schemas", {})
    rows = []
    for path, item in sorted(spec.get("paths", {}).items()):
        for method, op in item.items():
            if method not in ("get", "post", "put", "delete", "patch"):
                continue
            req = op.get("requestBody", {}).get("content", {})
            req_html = "".join(f"<div>request <code>{html.escape(ct)}</code> {_schema_html(c.get('schema'), comps)}"
                               f"</div>" for ct, c in req.items())
            resp = op.get("responses", {})
            resp_html = "".join(
                f"<div>{html.escape(code)} {''.join(_schema_html(c.get('schema'), comps) for c in r.get('content', {}).values())}</div>"
                for code, r in resp.items() if code.startswith("2"))
            params = ", ".join(f"<code>{html.escape(p['name'])}</code> ({p.get('in')})" for p in op.get("parameters", []))
            rows.append(f"<section><h3><span class=m>{method.upper()}</span> <code>{html.escape(path)}</code></h3>"
                        f"<p>{html.escape(op.get('summary', ''))} {html.escape(op.get('description', '') or '')}</p>"
                        f"{'<p>parameters: ' + params + '</p>' if params else ''}{req_html}{resp_html}</section>")
    errs = "".join(f"<tr><td><code>{r.code}</code></td><td>{r.status}</td><td><code>{r.error}</code></td>"
                   f"<td>{html.escape(r.meaning)}</td></tr>" for r in _ROWS)
    ws = ("<section><h3><span class=m>WS</span> <code>/api/v1/events</code></h3><p>JSON events of what happens "
          "(map first, then command, transcript, parse, turn, prompt, reply, reply_audio, action, plan_result, estop, "
          "robot at 5 Hz, world at 1 Hz, path).</p></section>"
          "<section><h3><span class=m>WS</span> <code>/api/v1/mic</code></h3><p>A remote microphone: "
          "<code>{\"type\":\"start\"}</code>, binary frames of 16 kHz mono float32 LE, <code>{\"type\":\"end\"}"
          "</code>.</p></section>")
    info = spec.get("info", {})
    return f"""<!doctype html><html><head><meta charset=utf-8><title>{html.escape(info.get('title', 'API'))}</title>
<style>body{{font:15px system-ui,sans-serif;max-width:60em;margin:2em auto;padding:0 1em;color:#222}}
section{{border-top:1px solid #ddd;padding:.3em 0}}.m{{background:#246;color:#fff;padding:0 .4em;border-radius:3px;
font-size:.8em}}pre{{background:#f6f6f6;padding:.5em;overflow:auto}}td,th{{border-bottom:1px solid #eee;padding:.2em .5em;
text-align:left}}</style></head><body><h1>{html.escape(info.get('title', 'API'))}</h1>
<p>{html.escape(info.get('description', ''))} The machine-readable document: <a href="/openapi.json">/openapi.json</a>.
Authentication (when the server has a token): <code>Authorization: Bearer TOKEN</code>, or <code>?token=TOKEN</code>
on a web socket.</p>{''.join(rows)}{ws}<h2>Errors</h2><p>Every error is <code>{{"error", "message", "code"}}</code>.</p>
<table><tr><th>code</th><th>HTTP</th><th>error</th><th>meaning</th></tr>{errs}</table></body></html>"""
