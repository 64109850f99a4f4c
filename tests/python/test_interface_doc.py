"""docs/INTERFACES.md, which the packager renders (`cargo run --release -p dct-package --bin
interfaces`), read back as a user reads it and checked against independent readings of its
sources: every variable of every modelDescription/<Model>.xml exactly (the same names, causality,
variability, type, unit, display unit, start, min, max and description, nothing the XML lacks),
likewise the enumeration items, the direct feedthrough of the outputs, the log categories and the
default experiments (the XML read here with ElementTree), and the instances, connections and
parameter sets of the systems (python/dct/system/definition.py, which the SSP writer and the
runner read).

Table layout (what the parser relies on): a heading `### <Model> variables` (resp. `### <Model>
enumerations`, `### <Model> direct feedthrough`, `### Log categories`, `### Default
experiments`, `### Instances`, `### <System> connections`), one blank line (and for a
connections table one line naming the system's file),
then a markdown table whose columns are in the order of the COLUMNS lists below; `|` inside a
cell is written `\\|`; an empty cell means the attribute is absent; names may be in backticks; a
start cell may add ` (item)` after an enumeration value.
"""

import re
import xml.etree.ElementTree as ET

from conftest import MODELS, REPO
from dct.system import definition as dct_system

DOC = REPO / "docs" / "INTERFACES.md"
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")

VARIABLE_COLUMNS = [
    "name",
    "causality",
    "variability",
    "type",
    "unit",
    "display unit",
    "start",
    "min",
    "max",
    "description",
]
ENUMERATION_COLUMNS = ["type", "item", "value", "description"]
FEEDTHROUGH_COLUMNS = ["output", "depends directly on"]
LOG_COLUMNS = ["category", *MODELS]
EXPERIMENT_COLUMNS = ["model", "startTime", "stopTime", "tolerance", "stepSize"]
INSTANCE_COLUMNS = ["system", "instance", "model"]
CONNECTION_COLUMNS = ["from", "to"]


# ---- the XML --------------------------------------------------------------------------------------


def root(model):
    return ET.parse(REPO / "modelDescription" / f"{model}.xml").getroot()


def enumerations(model):
    """{type name: [(item name, value, description)]} of the SimpleType enumerations."""
    out = {}
    for st in root(model).iter("SimpleType"):
        enum = st.find("Enumeration")
        if enum is not None:
            out[st.get("name")] = [(i.get("name"), i.get("value"), i.get("description", "")) for i in enum]
    return out


def variables(model):
    """Every ScalarVariable as {column: text} ('' = attribute absent), in the XML's order."""
    enums = enumerations(model)
    rows = []
    for sv in root(model).iter("ScalarVariable"):
        (t,) = [c for c in sv if c.tag in TYPES]
        start = t.get("start")
        type_text = t.tag
        if t.tag == "Enumeration":
            declared = t.get("declaredType")
            type_text = f"Enumeration ({declared})"
            if start is not None:
                items = {v: n for n, v, _ in enums.get(declared, [])}
                start = f"{start} ({items[start]})" if start in items else start
        if t.tag == "String" and start is not None:
            start = f'"{start}"'
        rows.append(
            {
                "name": sv.get("name"),
                "causality": sv.get("causality", "local"),
                "variability": sv.get("variability", "continuous"),
                "type": type_text,
                "unit": t.get("unit", ""),
                "display unit": t.get("displayUnit", ""),
                "start": start if start is not None else "",
                "min": t.get("min", ""),
                "max": t.get("max", ""),
                "description": sv.get("description", ""),
            }
        )
    return rows


def feedthrough(model):
    """[(output, inputs it depends on directly)] for the outputs with a non-empty dependency list
    in ModelStructure/Outputs (an Unknown without `dependencies` depends on every input)."""
    r = root(model)
    svs = list(r.iter("ScalarVariable"))
    inputs = [sv.get("name") for sv in svs if sv.get("causality") == "input"]
    out = []
    for u in r.find("ModelStructure").find("Outputs"):
        name = svs[int(u.get("index")) - 1].get("name")
        deps = u.get("dependencies")
        names = inputs if deps is None else [svs[int(i) - 1].get("name") for i in deps.split()]
        if names:
            out.append((name, names))
    return out


def log_categories(model):
    return {c.get("name"): c.get("description", "") for c in root(model).iter("Category")}


def default_experiment(model):
    e = root(model).find("DefaultExperiment")
    return {k: e.get(k, "") for k in EXPERIMENT_COLUMNS[1:]}


# ---- the systems (python/dct/system/definition.py) ----------------------------------------------------------


def systems():
    return list(dct_system.SYSTEMS.values())


def instances():
    return [(sd.name, inst, model) for sd in systems() for inst, model in sd.instances.items()]


def connections(sd):
    return [(f"{a}.{av}", f"{b}.{bv}") for a, av, b, bv in sd.connections]


def parameter_sets(sd):
    """The parameter sets of the system's SSP: one resources/<case>.ssv per case that uses it."""
    return [f"resources/{case.name}.ssv" for case in dct_system.CASES.values() if case.system == sd.actuation]


# ---- parsing the document -------------------------------------------------------------------------


def split_row(line):
    cells = re.split(r"(?<!\\)\|", line.strip())
    assert cells[0] == "" and cells[-1] == "", f"not a table row: {line!r}"
    return [c.strip().replace("\\|", "|") for c in cells[1:-1]]


def table_span(lines, heading):
    """(first, end) line indices of the table under `### heading`."""
    marks = [i for i, line in enumerate(lines) if line.strip() == f"### {heading}"]
    assert len(marks) == 1, f"docs/INTERFACES.md: {len(marks)} headings '### {heading}' (want 1)"
    i = marks[0] + 1
    while i < len(lines) and not lines[i].lstrip().startswith("|"):
        assert not lines[i].startswith("#"), f"no table under '### {heading}'"
        i += 1
    assert i < len(lines) and lines[i].lstrip().startswith("|"), f"no table under '### {heading}'"
    end = i
    while end < len(lines) and lines[end].lstrip().startswith("|"):
        end += 1
    return i, end


def doc_table(heading, columns):
    """The rows of the table under `### heading` as {column: text}, names without backticks."""
    lines = DOC.read_text(encoding="utf-8").splitlines()
    first, end = table_span(lines, heading)
    header = split_row(lines[first])
    assert header == columns, f"'### {heading}': columns {header}, want {columns}"
    assert set(lines[first + 1].replace("|", "").strip()) <= set("-: "), f"'### {heading}': no separator row"
    rows = []
    for line in lines[first + 2 : end]:
        cells = split_row(line)
        assert len(cells) == len(columns), f"'### {heading}': {len(cells)} cells in {line!r}"
        rows.append(dict(zip(columns, (c.strip("`") if c.startswith("`") else c for c in cells))))
    return rows


def same_number(a, b):
    """Equal as numbers (the document may write 2.5e6 for 2500000.0), else equal as text."""
    try:
        return float(a) == float(b)
    except ValueError:
        return a == b


def same_start(a, b):
    """Starts: an enumeration's ' (item)' must match too; numbers compare as numbers."""
    head_a, _, rest_a = a.partition(" ")
    head_b, _, rest_b = b.partition(" ")
    return same_number(head_a, head_b) and rest_a == rest_b


def normalized(text):
    """Whitespace folded, and a path before docs/MODEL.md / docs/INTERFACES.md dropped: a description that
    cites `docs/MODEL.md §2.4` in one file and `docs/MODEL.md §2.4` in the other is the same."""
    text = re.sub(r"\s+", " ", text).strip()
    return re.sub(r"[\w./-]*/(?=(MODEL|INTERFACES)\.md)", "", text)


# ---- the tests ------------------------------------------------------------------------------------


def test_every_variable_is_documented_exactly(model):
    xml = {v["name"]: v for v in variables(model)}
    rows = doc_table(f"{model} variables", VARIABLE_COLUMNS)
    doc = {}
    for r in rows:
        assert r["name"] not in doc, f"{model}: {r['name']} listed twice in docs/INTERFACES.md"
        doc[r["name"]] = r
    extra = sorted(set(doc) - set(xml))
    missing = [n for n in xml if n not in doc]
    assert not extra, f"docs/INTERFACES.md lists {model} variables the XML lacks: {extra}"
    assert not missing, f"docs/INTERFACES.md lacks {model} variables: {missing}"
    wrong = []
    for name, x in xml.items():
        d = doc[name]
        for col in ("causality", "variability", "type", "unit", "display unit"):
            if d[col] != x[col]:
                wrong.append(f"{name}.{col}: doc {d[col]!r}, XML {x[col]!r}")
        if not same_start(d["start"], x["start"]):
            wrong.append(f"{name}.start: doc {d['start']!r}, XML {x['start']!r}")
        for col in ("min", "max"):
            if not same_number(d[col], x[col]):
                wrong.append(f"{name}.{col}: doc {d[col]!r}, XML {x[col]!r}")
        if normalized(d["description"]) != normalized(x["description"]):
            wrong.append(f"{name}.description: doc {d['description']!r}, XML {x['description']!r}")
    assert not wrong, f"docs/INTERFACES.md disagrees with modelDescription/{model}.xml:\n" + "\n".join(wrong)


def test_enumeration_items_are_documented_exactly(model):
    xml = {(t, n): (v, d) for t, items in enumerations(model).items() for n, v, d in items}
    rows = doc_table(f"{model} enumerations", ENUMERATION_COLUMNS)
    doc = {(r["type"], r["item"]): (r["value"], r["description"]) for r in rows}
    assert sorted(doc) == sorted(xml), f"{model} enumeration items: doc {sorted(doc)}, XML {sorted(xml)}"
    for key, (value, description) in xml.items():
        assert doc[key][0] == value, f"{model} {key}: value {doc[key][0]}, XML {value}"
        assert normalized(doc[key][1]) == normalized(description), f"{model} {key}: description differs"


def test_direct_feedthrough_is_documented_exactly(model):
    xml = dict(feedthrough(model))
    doc = {}
    for r in doc_table(f"{model} direct feedthrough", FEEDTHROUGH_COLUMNS):
        doc[r["output"]] = [n.strip().strip("`") for n in r["depends directly on"].split(",") if n.strip()]
    assert doc == xml, f"{model} direct feedthrough: doc {doc}, XML {xml}"


def test_log_categories_and_default_experiments_are_documented_exactly():
    rows = doc_table("Log categories", LOG_COLUMNS)
    for model in MODELS:
        doc = {r["category"]: r[model] for r in rows if r[model]}
        xml = log_categories(model)
        assert sorted(doc) == sorted(xml), f"{model} log categories: doc {sorted(doc)}, XML {sorted(xml)}"
        for name, description in xml.items():
            assert normalized(doc[name]) == normalized(description), f"{model} {name}: description differs"
    rows = {r["model"]: r for r in doc_table("Default experiments", EXPERIMENT_COLUMNS)}
    assert sorted(rows) == sorted(MODELS)
    for model in MODELS:
        for key, value in default_experiment(model).items():
            doc = rows[model][key]
            assert same_number(doc, value), f"{model} DefaultExperiment {key}: doc {doc}, XML {value}"


def test_systems_are_documented_exactly():
    doc = [(r["system"], r["instance"], r["model"]) for r in doc_table("Instances", INSTANCE_COLUMNS)]
    want = [(f"{s}.ssp", i, m) for s, i, m in instances()]
    assert doc == want, f"instances (in Gauss-Seidel order): doc {doc}, system definition {want}"
    text = DOC.read_text(encoding="utf-8")
    for sd in systems():
        doc = [(r["from"], r["to"]) for r in doc_table(f"{sd.name} connections", CONNECTION_COLUMNS)]
        assert sorted(doc) == sorted(connections(sd)), f"{sd.name}: doc {doc}, system definition {connections(sd)}"
        section = text.split(f"### {sd.name} connections", 1)[1].split("\n### ", 1)[0]
        listed = re.search(r"^Parameter sets: (.*)$", section, re.M).group(1)
        for ssv in parameter_sets(sd):
            assert f"`{ssv}`" in listed, f"{sd.name}: {ssv} is not listed ({listed})"
