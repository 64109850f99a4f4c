#!/usr/bin/env python3
"""Render the per-FMU table of docs/CONFORMANCE.md from the summaries the conformance tests
write to results/conformance/*.json (run `cargo test --release --test 'conformance_*'` first).

    python3 scripts/conformance_table.py            # print the table
"""

import json
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "results" / "conformance"


def load(part):
    path = RESULTS / f"{part}.json"
    if not path.is_file():
        sys.exit(f"{path} missing: run cargo test --release --test conformance_* first")
    return json.loads(path.read_text())


def main():
    m, b, r, e = load("matrix"), load("bad_inputs"), load("bad_references"), load("engine_map")
    fs, fz = load("fuzz_sequences"), load("fuzz_states")
    lc, ld, lt = load("lifetime_cycles"), load("lifetime_dlopen"), load("lifetime_threads")
    # On demand only (scripts/sanitize); it fails on any finding, so a summary means 0.
    sanitize = json.loads((RESULTS / "sanitize.json").read_text()) if (RESULTS / "sanitize.json").is_file() else {}
    rows = [
        ("states reached / calls checked (matrix)", lambda x: f"{m[x]['states']} / {m[x]['calls_checked']}"),
        (
            "bad values tried (refused by setter / by initialization / accepted)",
            lambda x: (
                f"{b[x]['bad_values']} ({b[x]['refused_by_setter']} / "
                f"{b[x]['refused_by_initialization']} / {b[x]['accepted']})"
            ),
        ),
        ("reference, type and pointer cases", lambda x: str(r[x]["reference_and_pointer_cases"])),
        ("engine map file cases", lambda x: str(e.get(x, {}).get("engine_map_cases", "n/a"))),
        ("fuzzed call sequences (calls)", lambda x: f"{fs[x]['sequences']} ({fs[x]['calls']})"),
        (
            "fuzzed serialized states (rejected / accepted)",
            lambda x: f"{fz[x]['mutated_states']} ({fz[x]['rejected']} / {fz[x]['accepted']})",
        ),
        (
            "instantiate/free cycles, RSS growth",
            lambda x: f"{lc[x]['instantiate_free_cycles']}, {lc[x]['rss_growth_kb']} kB",
        ),
        ("dlopen/dlclose loads, RSS growth", lambda x: f"{ld[x]['dlopen_dlclose']}, {ld[x]['rss_growth_kb']} kB"),
        ("threaded runs bit-identical to serial", lambda x: f"{lt[x]['threads']} × {lt[x]['compared_values']} values"),
        ("crashes / panics (every test above fails on one)", lambda x: "0"),
        (
            "ASan/UBSan errors, leaks (LSan + valgrind), scripts/sanitize",
            lambda x: f"{sanitize[x]['asan_ubsan_errors']}, {sanitize[x]['leaks']}" if x in sanitize else "not run",
        ),
    ]
    models = sorted(m)
    print("| | " + " | ".join(models) + " |")
    print("| --- |" + " --- |" * len(models))
    for label, cell in rows:
        print(f"| {label} | " + " | ".join(cell(x) for x in models) + " |")


if __name__ == "__main__":
    main()
