"""Write the fit of the rotor model to the measured 8 V step into the docs:
docs/twin/step-fit.md (the table docs/twin.md includes) and
docs/twin/step-fit.png. Run from the repository root:

    python tools/twin_step.py

tests/test_twin.py checks that the table is the one this writes."""

from pathlib import Path

from heli.design.rotor_step import step_figure, step_table

OUT = Path(__file__).resolve().parents[1] / "docs" / "twin"

if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    (OUT / "step-fit.md").write_text(step_table())
    step_figure(OUT / "step-fit.png")
    print(f"wrote {OUT / 'step-fit.md'} and {OUT / 'step-fit.png'}")
