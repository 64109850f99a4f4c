"""The FMU binaries of the other platforms against linux64, bit for bit. For each packaged FMU and
each platform folder in it among linux64, win64 and aarch64-linux, the C importer
tests/host/fmu_crosscheck.c is compiled for that platform and runs the FMU's cross-check
reference scenario (documentation/<Model>_in.csv and _ref.opt, driven as crates/package/src/reference.rs drives
it) natively, under Wine or under qemu-aarch64. The importer does no floating-point arithmetic:
this test computes every input value and communication time and passes them as IEEE-754 bit
patterns, and reads the outputs back the same way. linux64 must reproduce <Model>_ref.csv
exactly (the packager prints it round-trip precise), the others must equal linux64 bit for bit.

Tools (scripts/interop-tools installs the missing ones on Debian): a C compiler per platform,
cc (or $CC) for linux64, zig (`$DCT_ZIG`, else target/cross-tools/venv, else PATH) or the mingw /
aarch64 gcc cross compilers for the others; Wine (`$DCT_WINE`, wine, wine64, /usr/lib/wine/wine64);
qemu-aarch64 (`$DCT_QEMU_AARCH64`) with an aarch64 glibc (`$DCT_AARCH64_SYSROOT`, default
/usr/aarch64-linux-gnu from libc6-arm64-cross). A missing tool or platform folder skips (fails
when DCT_REQUIRE_CROSS_TOOLS is set, as scripts/test sets it after installing them); a run that
fails with the tools present fails. Under Wine the host has tests/host/bcryptprimitives.c
beside it: Rust's std imports ProcessPrng from bcryptprimitives.dll, which Debian 12's Wine 8.0
lacks, and it hands the FMU a Windows resource URI, file:///Z:/... (Wine's drive Z: is /).

The fuzzers of tests/conformance_fuzz.rs, run natively and by scripts/cross-test, must draw the
same operations and get the same outcomes on every platform: their summaries
(results/conformance/fuzz_*.json from linux64, results/conformance/<platform>/fuzz_*.json from
the cross runs) hold the outcome counts and a hash of the operation trace per model, compared
here (docs/CONFORMANCE.md §3)."""

import csv
import json
import math
import os
import shlex
import shutil
import struct
import subprocess
import zipfile
from bisect import bisect_left
from pathlib import Path
from urllib.parse import quote

import pytest
from fmpy import read_model_description

OTHERS = ["win64", "aarch64-linux"]
EXTENSION = {"linux64": "so", "win64": "dll", "aarch64-linux": "so"}
ZIG_TARGET = {"win64": "x86_64-windows-gnu", "aarch64-linux": "aarch64-linux-gnu.2.17"}
GCC = {"win64": "x86_64-w64-mingw32-gcc", "aarch64-linux": "aarch64-linux-gnu-gcc"}
TYPE = {"Real": "r", "Integer": "i", "Enumeration": "i", "Boolean": "b"}
TIMEOUT = 600


def bits(x):
    return struct.pack(">d", x).hex()


def real(hex_bits):
    return struct.unpack(">d", bytes.fromhex(hex_bits))[0]


# ---- tools ---------------------------------------------------------------------------------


def unavailable(reason):
    """Skip for want of a tool or binary; fail where the caller promised them."""
    if os.environ.get("DCT_REQUIRE_CROSS_TOOLS"):
        pytest.fail(f"{reason} (DCT_REQUIRE_CROSS_TOOLS is set)")
    pytest.skip(reason)


def tool(env, *candidates):
    """The command of $env (if env and set), else the first candidate on PATH (or an absolute path)."""
    if env and os.environ.get(env):
        return shlex.split(os.environ[env])
    for name in candidates:
        path = shutil.which(str(name))
        if path:
            return [path]
    return None


def zig(repo):
    venv = repo / "target" / "cross-tools" / "venv"
    bundled = sorted(venv.glob("bin/zig")) + sorted(venv.glob("lib/python*/site-packages/ziglang/zig"))
    return tool("DCT_ZIG", *bundled, "zig")


def compiler(platform, repo):
    """The C compiler command for platform, or skip."""
    if platform == "linux64":
        cc = tool("CC", "cc", "gcc")
        if cc:
            return cc
        unavailable("no C compiler for linux64: install gcc or set CC")
    z = zig(repo)
    if z:
        return [*z, "cc", "-target", ZIG_TARGET[platform]]
    gcc = tool(None, GCC[platform])
    if gcc:
        return gcc
    unavailable(
        f"no C compiler for {platform}: install zig (scripts/binaries puts it in target/cross-tools/venv), "
        f"set DCT_ZIG, or install {GCC[platform]}"
    )


def aarch64_sysroot():
    root = Path(os.environ.get("DCT_AARCH64_SYSROOT", "/usr/aarch64-linux-gnu"))
    if not (root / "lib" / "ld-linux-aarch64.so.1").exists():
        unavailable(
            f"no aarch64 glibc in {root}: install libc6-arm64-cross (scripts/interop-tools) or set DCT_AARCH64_SYSROOT"
        )
    return root


def runner(platform, wine_prefix):
    """(command prefix, environment) to run a host of platform, or skip."""
    if platform == "linux64":
        return [], None
    if platform == "win64":
        wine = tool("DCT_WINE", "wine", "wine64", "/usr/lib/wine/wine64")
        if not wine:
            unavailable("Wine missing: run scripts/interop-tools (Debian wine64) or set DCT_WINE")
        env = {**os.environ, "WINEPREFIX": str(wine_prefix), "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "mscoree,mshtml="}
        return wine, env
    qemu = tool("DCT_QEMU_AARCH64", "qemu-aarch64", "qemu-aarch64-static")
    if not qemu:
        unavailable("qemu-aarch64 missing: run scripts/interop-tools (Debian qemu-user) or set DCT_QEMU_AARCH64")
    return [*qemu, "-L", str(aarch64_sysroot())], None


def run(command, what, **kwargs):
    result = subprocess.run(command, check=False, capture_output=True, text=True, timeout=TIMEOUT, **kwargs)
    if result.returncode != 0:
        pytest.fail(f"{what} failed ({result.returncode}): {shlex.join(map(str, command))}\n{result.stderr[-4000:]}")
    return result


def build_host(platform, repo, out_dir):
    """The importer compiled for platform in out_dir (with the ProcessPrng stand-in for Wine)."""
    cc = compiler(platform, repo)
    out_dir.mkdir(parents=True, exist_ok=True)
    exe = out_dir / ("fmu_crosscheck.exe" if platform == "win64" else "fmu_crosscheck")
    # No -O: the host does no arithmetic worth optimising, and zig then reuses the C runtime it
    # built when it linked the FMU library (scripts/binaries); with -O it would build another.
    if not exe.exists():
        libs = [] if platform == "win64" else ["-ldl"]
        run([*cc, "-std=c99", "-o", str(exe), str(repo / "tests/host/fmu_crosscheck.c"), *libs], "compile")
    if platform == "win64" and not (out_dir / "bcryptprimitives.dll").exists():
        run(
            [
                *cc,
                "-shared",
                "-o",
                str(out_dir / "bcryptprimitives.dll"),
                str(repo / "tests/host/bcryptprimitives.c"),
                "-ladvapi32",
            ],
            "compile",
        )
    return exe


# ---- the scenario ----------------------------------------------------------------------------


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def read_options(path):
    pairs = (line.split(",") for line in path.read_text().splitlines() if line.strip())
    return {key.strip(): float(value) for key, value in pairs}


def is_close(a, b):
    """Python's math.isclose with its defaults, written as crates/package/src/reference.rs writes it."""
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b))


def input_at(points, discrete, t):
    """crates/package/src/reference.rs input_at: fmpy's Input.interpolate after an event."""
    i0 = bisect_left([p[0] for p in points], t)
    if i0 == 0:
        return points[0][1]
    if i0 == len(points):
        return points[-1][1]
    if discrete:
        i = i0 - 1
        while i + 1 < len(points) and (points[i + 1][0] < t or is_close(t, points[i + 1][0])):
            i += 1
        return points[i][1]
    (t0, v0), (t1, v1) = points[i0 - 1], points[i0]
    w0 = (t1 - t) / (t1 - t0)
    w1 = 1.0 - w0
    return w0 * v0 + w1 * v1


def value_token(kind, x):
    if kind == "r":
        return bits(x)
    return str(int(x)) if kind == "i" else str(int(x != 0))


def set_lines(inputs, t):
    return [
        f"set {kind} {vr} {value_token(kind, input_at(points, discrete, t))}" for kind, vr, discrete, points in inputs
    ]


def read_inputs(path, variables):
    """[(type letter, value reference, discrete, [(t, value)])] of the input file's columns."""
    if not path.exists():
        return []
    header, rows = read_table(path)
    inputs = []
    for k, name in enumerate(header[1:], start=1):
        v = variables[name]
        points = [(float(row[0]), float(row[k])) for row in rows]
        inputs.append((TYPE[v.type], v.valueReference, v.variability in ("discrete", "tunable"), points))
    return inputs


def outputs(md):
    return [v for v in md.modelVariables if v.causality == "output" and v.type in TYPE]


def communication_points(options):
    """(t, h) of every step, as crates/package/src/reference.rs computes them."""
    start, step = options["StartTime"], options["StepSize"]
    n = math.floor((options["StopTime"] - start) / step + 0.5)
    t, steps = start, []
    for k in range(n):
        after = start + (k + 1) * step
        steps.append((t, after - t))
        t = after
    return steps


def scenario(md, docs, library, uri):
    model = md.coSimulation.modelIdentifier
    options = read_options(docs / f"{model}_ref.opt")
    inputs = read_inputs(docs / f"{model}_in.csv", {v.name: v for v in md.modelVariables})
    lines = [f"library {library}", f"guid {md.guid}", f"uri {uri}", "name crosscheck"]
    lines += [f"out {TYPE[v.type]} {v.valueReference}" for v in outputs(md)]
    lines += ["instantiate", f"setup {bits(options['RelTol'])} {bits(options['StartTime'])} -", "init"]
    lines += [*set_lines(inputs, options["StartTime"]), "exit", "record"]
    for t, h in communication_points(options):
        lines += [*set_lines(inputs, t), f"step {bits(t)} {bits(h)}", "record"]
    return "\n".join([*lines, "terminate"]) + "\n"


# ---- running it ------------------------------------------------------------------------------


def windows_path(path):
    """What a Windows program sees of a Unix path under Wine: drive Z: is the Unix root."""
    return "Z:" + str(path).replace("/", "\\")


def locations(platform, fmu_dir, model):
    """(library path, resource URI, scenario path) as the host of platform sees them."""
    library = fmu_dir / "binaries" / platform / f"{model}.{EXTENSION[platform]}"
    resources, script = fmu_dir / "resources", fmu_dir / "scenario.txt"
    if platform == "win64":
        # What a Windows importer passes: file:///C:/... (Wine's drive Z:); src/fmi2/uri.rs
        # turns "/Z:/dir" into "Z:/dir".
        return windows_path(library), "file:///Z:" + quote(str(resources)), windows_path(script)
    return str(library), "file://" + quote(str(resources)), str(script)


def unpack(fmu_path, platform, out_dir):
    with zipfile.ZipFile(fmu_path) as z:
        if not any(n.startswith(f"binaries/{platform}/") for n in z.namelist()):
            unavailable(f"{fmu_path.name} has no binaries/{platform} (scripts/binaries builds it)")
        z.extractall(out_dir)
    return out_dir


def simulate(fmu_path, platform, repo, work):
    """The output rows (tokens) of the reference scenario on platform."""
    model = fmu_path.stem
    fmu_dir = unpack(fmu_path, platform, work / f"{model}-{platform}")
    prefix, env = runner(platform, work / "wine-prefix")
    exe = build_host(platform, repo, work / f"host-{platform}")
    library, uri, script = locations(platform, fmu_dir, model)
    md = read_model_description(str(fmu_path))
    (fmu_dir / "scenario.txt").write_text(scenario(md, fmu_dir / "documentation", library, uri))
    result = run([*prefix, str(exe), script], f"{model} on {platform}", env=env)
    # A resource URI the FMU cannot use is only a warning (then the Powertrain falls back to its
    # built-in engine map, equal to the shipped one), so look for it.
    assert "fmuResourceLocation" not in result.stderr, result.stderr
    return [line.split() for line in result.stdout.splitlines()]


@pytest.fixture(scope="session")
def results(repo, tmp_path_factory):
    """results(fmu_path, platform): the rows, simulated once per session."""
    work, cache = tmp_path_factory.mktemp("platforms"), {}

    def get(fmu_path, platform):
        if (fmu_path, platform) not in cache:
            cache[fmu_path, platform] = simulate(fmu_path, platform, repo, work)
        return cache[fmu_path, platform]

    yield get
    prefix = work / "wine-prefix"
    if prefix.exists():
        # Let this prefix's wineserver exit (it does 3 s after its last client), then drop the
        # prefix: Wine 8 fills it with some 700 MB of DLL copies.
        wineserver = tool(None, "wineserver", "/usr/lib/wine/wineserver64")
        if wineserver:
            subprocess.run([*wineserver, "-w"], check=False, env={**os.environ, "WINEPREFIX": str(prefix)}, timeout=60)
        shutil.rmtree(prefix, ignore_errors=True)


# ---- comparing -------------------------------------------------------------------------------


def reference_rows(fmu_path, md):
    """<Model>_ref.csv as the host's tokens, in the host's output order."""
    with zipfile.ZipFile(fmu_path) as z:
        text = z.read(f"documentation/{fmu_path.stem}_ref.csv").decode()
    rows = list(csv.reader(text.splitlines()))
    column = {name: k for k, name in enumerate(rows[0])}
    kinds = [(TYPE[v.type], column[v.name]) for v in outputs(md)]
    return [[value_token(kind, float(row[k])) for kind, k in kinds] for row in rows[1:]]


def relative(a, b):
    x, y = real(a), real(b)
    return abs(x - y) / max(abs(x), abs(y), 1e-300)


def differences(rows, expected, names):
    """[(row, name, value, expected)] of every value that differs."""
    return [
        (k, name, a, b)
        for k, (row, ref) in enumerate(zip(rows, expected))
        for name, a, b in zip(names, row, ref)
        if a != b
    ]


def describe(rows, expected, names, what):
    if len(rows) != len(expected):
        return f"{what}: {len(rows)} rows, expected {len(expected)}"
    diff = differences(rows, expected, names)
    if not diff:
        return None
    k, name, a, b = diff[0]
    reals = [relative(x, y) for _, _, x, y in diff if len(x) == 16 and len(y) == 16]
    first = f"{real(a)!r} vs {real(b)!r}, relative {relative(a, b):.3g}" if len(a) == len(b) == 16 else f"{a} vs {b}"
    return (
        f"{what}: {len(diff)} values differ in {len({d[0] for d in diff})} of {len(rows)} rows; first at row {k} "
        f"(communication point {k}), {name}: {first}; max relative difference {max(reals, default=0):.3g} "
        f"over {len({d[1] for d in diff})} variables"
    )


def test_linux64_reproduces_the_reference_csv(fmu_path, results):
    md = read_model_description(str(fmu_path))
    rows = results(fmu_path, "linux64")
    problem = describe(rows, reference_rows(fmu_path, md), [v.name for v in outputs(md)], "linux64 vs _ref.csv")
    assert problem is None, problem


@pytest.mark.parametrize("platform", OTHERS)
def test_platform_is_bit_identical_to_linux64(fmu_path, platform, results):
    md = read_model_description(str(fmu_path))
    rows = results(fmu_path, platform)
    problem = describe(rows, results(fmu_path, "linux64"), [v.name for v in outputs(md)], f"{platform} vs linux64")
    assert problem is None, problem


# ---- the fuzzers' summaries ------------------------------------------------------------------

# The fuzzer runs scripts/test makes on the other platforms, compared with linux64's: under Wine
# both fuzzers (scripts/cross-test win64 runs every Rust test), under qemu the state fuzzer (the
# call-sequence fuzzer takes minutes there: on demand, DCT_CROSS_TESTS="--test conformance_fuzz").
COMPARED = [("win64", "fuzz_states"), ("win64", "fuzz_sequences"), ("aarch64-linux", "fuzz_states")]
FUZZED_BY_SCRIPTS_TEST = {platform for platform, _ in COMPARED}
# Seed and budget must match for the runs to be comparable.
RUN_KEYS = ["seed", "sequences", "states_per_model"]
TRACE_HELP = (
    "to find the first operation where they part: DCT_FUZZ_TRACE=1 cargo test --release --test conformance_fuzz; "
    'DCT_FUZZ_TRACE=1 DCT_CROSS_TESTS="--test conformance_fuzz" scripts/cross-test {platform}; '
    "diff results/conformance/trace/{part}_<Model>.txt results/conformance/{platform}/trace/{part}_<Model>.txt"
)


def summary_path(repo, part, platform):
    folder = repo / "results" / "conformance"
    return folder / f"{part}.json" if platform == "linux64" else folder / platform / f"{part}.json"


def lacking(platform, reason):
    """A summary missing or older than linux64's (from an earlier run): a failure only where
    scripts/test has just written it and DCT_REQUIRE_CROSS_TOOLS promises the tools."""
    if platform == "linux64" or platform in FUZZED_BY_SCRIPTS_TEST:
        unavailable(reason)
    pytest.skip(reason)


def fuzz_summaries(repo, part, platform):
    """The linux64 summary and platform's, which must be from the same or a later run."""
    native, other = summary_path(repo, part, "linux64"), summary_path(repo, part, platform)
    rerun = {"linux64": "cargo test --release --test conformance_fuzz", platform: f"scripts/cross-test {platform}"}
    for name, path in [("linux64", native), (platform, other)]:
        if not path.is_file():
            lacking(name, f"{path.relative_to(repo)} missing: run {rerun[name]}")
    if other.stat().st_mtime < native.stat().st_mtime:
        lacking(platform, f"{other.relative_to(repo)} is older than linux64's: rerun {rerun[platform]}")
    return json.loads(native.read_text()), json.loads(other.read_text())


@pytest.mark.parametrize(("platform", "part"), COMPARED)
def test_fuzzers_draw_and_end_as_on_linux64(repo, part, platform):
    """Same seed and budget: per model the same outcome counts and the same trace hash (every draw,
    the bytes it was applied to, every outcome) as linux64. Models of one run only (the Toy model
    of `--features toy-model`) are not compared; the three shipped ones must be in both."""
    native, other = fuzz_summaries(repo, part, platform)
    shipped = {p.stem for p in (repo / "modelDescription").glob("*.xml")}
    assert shipped <= native.keys() and shipped <= other.keys(), (sorted(native), sorted(other))
    common = sorted(native.keys() & other.keys())
    runs = {(k, native[m].get(k), other[m].get(k)) for m in common for k in RUN_KEYS}
    if any(a != b for _, a, b in runs):
        pytest.skip(f"{part}: the linux64 and {platform} runs differ in seed or budget: {sorted(runs, key=str)}")
    differences = [
        f"{model}.{key}: linux64 {native[model].get(key)}, {platform} {other[model].get(key)}"
        for model in common
        for key in sorted(native[model].keys() | other[model].keys())
        if native[model].get(key) != other[model].get(key)
    ]
    assert not differences, (
        f"{part}: {platform} fuzzed differently from linux64 with the same seed and budget: "
        + "; ".join(differences)
        + " ("
        + TRACE_HELP.format(platform=platform, part=part)
        + ")"
    )
