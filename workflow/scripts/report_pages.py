"""Rule report_pages: an HTML page per table of `all`, the provenance page, RES/report/contents.csv."""
import json
from pathlib import Path

import pandas as pd
import yaml

from iptm.io import atomic_write_text
from iptm.pipeline.provenance import provenance
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.contents import entry
from iptm.report.html_pages import claims_page, provenance_page, table_page

if "snakemake" not in globals():  # run on its own: python workflow/scripts/report_pages.py [--help]
    snakemake = mock_snakemake("report_pages")

log = setup_logging(snakemake)
inp, out, p = snakemake.input, snakemake.output, snakemake.params
tables = {Path(t).name: t for t in p.tables}
verdicts = pd.read_csv(tables["verdicts.csv"])
known = yaml.safe_load(Path(inp.tolerances).read_text()).get("known_misses") or {}
rows = []
for table, page in zip(p.tables, out.pages):
    name = Path(table).name
    e = entry(name)
    if name == "claims.csv":
        text = claims_page(pd.read_csv(table), verdicts, known, source=table)
    else:
        text = table_page(pd.read_csv(table), f"{e.title[:1].upper()}{e.title[1:]}: {e.index}", source=table)
    atomic_write_text(text, page)
    rows.append({"file": page, "source": table, "kind": "table", "category": e.category, "title": e.title})
for fig in p.figures:
    e = entry(Path(fig).name)
    rows.append({"file": fig, "source": fig, "kind": "figure", "category": e.category, "title": e.title})
records = [json.loads(Path(f).read_text()) for f in inp.provenance]
atomic_write_text(provenance_page(records, dict(p.settings), provenance()), out.provenance)
rows.append({"file": out.provenance, "source": "runs/*/provenance.json", "kind": "page",
             "category": entry(Path(out.provenance).name).category, "title": "provenance"})
contents = pd.DataFrame(rows).sort_values(["category", "kind", "file"])
atomic_write_text(contents.to_csv(index=False), out.contents)
log.info("report contents: %d figures, %d tables, provenance of %d runs", len(p.figures), len(p.tables),
         len(records))
