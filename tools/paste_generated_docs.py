"""Paste the generated sections of the docs (docs/schema.md's schema, docs/plants.md's contracts, docs/metrics.md's
table) from the code,
as tests/system/test_scenarios_cli.py checks them: ``python tools/paste_generated_docs.py``."""

import re
from pathlib import Path

from mjfriction.reporting.schema_doc import contracts_text, metrics_text, schema_text

ROOT = Path(__file__).resolve().parents[1]
for page, tag, text in (("schema.md", "schema", schema_text()), ("plants.md", "contracts", contracts_text()),
                        ("metrics.md", "metrics", metrics_text())):
    path = ROOT / "docs" / page
    doc = path.read_text(encoding="utf-8")
    pattern = rf"(<!-- {tag}:start -->\n)(.*?)(<!-- {tag}:end -->)"
    new = re.sub(pattern, lambda m, t=text: m.group(1) + t + m.group(3), doc, flags=re.S)
    if new != doc:
        path.write_text(new, encoding="utf-8")
        print(f"docs/{page}: updated")
