"""The coverage-guided engine's process: `python -m hil.reliability.atheris_main TARGET CORPUS
[libFuzzer flags]` fuzzes one target of hil/reliability/fuzz.py with atheris (libFuzzer), the
project's modules and pymavlink instrumented for coverage (imported inside the instrumenting block,
the target's own lazy imports included), until its flags stop it; it exits non-zero on a crash and
leaves the input that crashed under -artifact_prefix."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path


def main() -> None:
    import atheris

    with atheris.instrument_imports(include=["hil", "rom", "fullorder", "pymavlink"]):
        from hil.reliability.fuzz import Refused, targets

        target = targets()[sys.argv[1]]
        feed, _close = target.make(Path(tempfile.mkdtemp(prefix=f"atheris-{target.name}-")))
    refusals = (Refused, *target.clean)

    def one(data: bytes) -> None:
        try:
            feed(data)
        except refusals:
            pass

    atheris.Setup([sys.argv[0], *sys.argv[2:]], one)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
