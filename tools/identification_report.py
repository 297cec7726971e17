"""Write the identification of the shipped recording into the docs:
docs/identification/fit.md (the tables docs/identification.md includes) and
docs/identification/fit.png (the measured run, Quanser's set, the identified
one). Run from the repository root:

    python tools/identification_report.py

tests/test_identify.py checks that the tables are the ones this writes."""

from pathlib import Path

import heli.identify as hi
from heli.identify.report import draw, markdown, shipped_report

OUT = Path(__file__).resolve().parents[1] / "docs" / "identification"

if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    ident, held, rotor, comparison = shipped_report(hi.fit)
    (OUT / "fit.md").write_text(markdown(ident, held, rotor, comparison))
    draw(comparison, OUT / "fit.png")
    print(f"wrote {OUT / 'fit.md'} and {OUT / 'fit.png'}")
