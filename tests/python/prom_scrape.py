#!/usr/bin/env python3
"""Scrapes a Prometheus endpoint as Prometheus does and prints what prometheus_client's own
parsers read from it, as JSON: {"content_type": ..., "types": {family: type},
"samples": {"name{k="v",...}": value}} (labels sorted by name; no braces without labels; a
bucket's `le` written as Python writes its float, as the two formats spell it differently).

    python prom_scrape.py http://127.0.0.1:9464/metrics [--openmetrics]

--openmetrics asks for OpenMetrics text (the Accept header Prometheus sends first) and reads
it with the strict OpenMetrics parser; without it, the Prometheus text format 0.0.4 and its
parser. A body either parser refuses ends the script with the parser's error.
"""

import json
import sys
import urllib.request

from prometheus_client.openmetrics.parser import (
    text_string_to_metric_families as openmetrics_families,
)
from prometheus_client.parser import text_string_to_metric_families


def le(bound: str) -> str:
    """A bucket bound in one spelling: 5e-05 and 5.0e-5 are the same bound."""
    value = float(bound)
    return "+Inf" if value == float("inf") else repr(value)


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    url, openmetrics = sys.argv[1], "--openmetrics" in sys.argv[2:]
    accept = (
        "application/openmetrics-text;version=1.0.0,text/plain;version=0.0.4;q=0.5"
        if openmetrics
        else "text/plain;version=0.0.4"
    )
    request = urllib.request.Request(url, headers={"Accept": accept})
    with urllib.request.urlopen(request, timeout=10) as response:
        content_type = response.headers.get("Content-Type", "")
        text = response.read().decode("utf-8")
    parse = openmetrics_families if openmetrics else text_string_to_metric_families
    out = {"content_type": content_type, "types": {}, "samples": {}}
    for family in parse(text):
        out["types"][family.name] = family.type
        for s in family.samples:
            labels = ",".join(f'{k}="{le(v) if k == "le" else v}"' for k, v in sorted(s.labels.items()))
            key = f"{s.name}{{{labels}}}" if labels else s.name
            if key in out["samples"]:
                print(f"sample {key} appears twice", file=sys.stderr)
                return 1
            out["samples"][key] = s.value
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
