"""The packaged FMUs: archive layout, contents, determinism, and what fmpy makes of them."""

import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser

from fmpy import platform, read_model_description, supported_platforms
from fmpy.validation import validate_fmu

from conftest import EXTENSIONS


def resource_files(repo, model):
    folder = repo / "resources" / model
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()) if folder.is_dir() else []


def expected_members(repo, model, binaries):
    files = [f"binaries/{p}/{model}.{EXTENSIONS[p]}" for p in binaries]
    files += ["documentation/index.html", "modelDescription.xml"]
    # Reference results in the FMI cross-check layout (test_reference_results.py); every model
    # here has inputs, so each has an input file.
    files += [f"documentation/{model}_{kind}" for kind in ("in.csv", "ref.csv", "ref.opt")]
    files += [f"resources/{r}" for r in resource_files(repo, model)]
    folders = {"resources/"}
    for f in files:
        parts = f.split("/")[:-1]
        folders.update("/".join(parts[: i + 1]) + "/" for i in range(len(parts)))
    return sorted(files + list(folders))


def test_member_list(repo, model, fmu_path, binaries):
    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()
    assert names == expected_members(repo, model, binaries)
    for name in names:
        assert not name.startswith(("/", "./")) and "\\" not in name and "/./" not in name, name


def test_entries_have_fixed_metadata(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        for info in z.infolist():
            assert info.date_time == (1980, 1, 1, 0, 0, 0), info.filename
            mode = (info.external_attr >> 16) & 0o777
            expected = 0o755 if info.is_dir() or info.filename.startswith("binaries/") else 0o644
            assert mode == expected, f"{info.filename}: {oct(mode)}"
            assert info.compress_type == (zipfile.ZIP_STORED if info.is_dir() else zipfile.ZIP_DEFLATED)


def test_binaries_are_the_libraries_built(model, fmu_path, binaries):
    with zipfile.ZipFile(fmu_path) as z:
        for folder, library in binaries.items():
            binary = z.read(f"binaries/{folder}/{model}.{EXTENSIONS[folder]}")
            assert binary == library.read_bytes(), f"the FMU's {folder} binary is not the current {library}"


def test_model_description_is_verbatim(repo, model, fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        assert z.read("modelDescription.xml") == (repo / "modelDescription" / f"{model}.xml").read_bytes()


def test_resources_are_verbatim(repo, model, fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        for name in resource_files(repo, model):
            assert z.read(f"resources/{name}") == (repo / "resources" / model / name).read_bytes(), name


class PageIndex(HTMLParser):
    """The ids, headings and text of an HTML page."""

    def __init__(self):
        super().__init__()
        self.ids, self.headings, self.text, self._heading = set(), [], [], None

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        if "id" in attributes:
            self.ids.add(attributes["id"])
        if tag in ("h1", "h2", "h3", "h4"):
            self._heading = []

    def handle_endtag(self, tag):
        if tag in ("h1", "h2", "h3", "h4") and self._heading is not None:
            self.headings.append("".join(self._heading).strip())
            self._heading = None

    def handle_data(self, data):
        self.text.append(data)
        if self._heading is not None:
            self._heading.append(data)


def page_of(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        page = PageIndex()
        page.feed(z.read("documentation/index.html").decode("utf-8"))
        root = ET.fromstring(z.read("modelDescription.xml"))
    return page, root


def test_documentation_lists_the_interface(model, fmu_path):
    page, root = page_of(fmu_path)
    text = " ".join(page.text)
    assert root.get("guid") in text
    assert root.get("modelName") in page.headings
    assert root.get("description") in text
    for sv in root.iter("ScalarVariable"):
        assert f"var-{sv.get('name')}" in page.ids, sv.get("name")
    for heading in (
        "Overview",
        "Capability flags",
        "Default experiment",
        "Interface",
        "Direct feedthrough of the outputs",
    ):
        assert heading in page.headings, heading


def model_section(repo, model):
    """The headings of the section of docs/MODEL.md marked for `model` (the page carries it)."""
    text = (repo / "docs" / "MODEL.md").read_text(encoding="utf-8")
    marker = f"<!-- fmu: {model} -->"
    assert marker in text, f"docs/MODEL.md has no section marked {marker}"
    section = text.split(marker, 1)[1].lstrip().split("\n## ", 1)[0]
    return [line.lstrip("#").strip() for line in section.splitlines() if line.startswith("### ")]


def test_documentation_carries_the_model_specification(repo, model, fmu_path):
    page, _ = page_of(fmu_path)
    headings = model_section(repo, model)
    assert headings, "the section has subsections"
    for heading in headings:
        assert heading.replace("`", "").replace("*", "") in page.headings, heading


def test_packaging_is_deterministic(model, fmu_path, package, tmp_path):
    package(tmp_path / "a")
    package(tmp_path / "b")
    first = (tmp_path / "a" / f"{model}.fmu").read_bytes()
    assert first == (tmp_path / "b" / f"{model}.fmu").read_bytes()
    assert first == fmu_path.read_bytes(), "fmus/ is stale: the same sources give a different FMU"


def test_fmpy_validates(fmu_path):
    assert validate_fmu(str(fmu_path)) == []
    result = subprocess.run(
        [sys.executable, "-m", "fmpy", "validate", str(fmu_path)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0 and "No problems found" in result.stdout, result.stdout + result.stderr


def test_fmpy_reads_the_interface(model, fmu_path, repo):
    md = read_model_description(str(fmu_path))
    root = ET.parse(repo / "modelDescription" / f"{model}.xml").getroot()
    assert md.guid == root.get("guid")
    assert md.coSimulation.modelIdentifier == model
    assert [v.name for v in md.modelVariables] == [sv.get("name") for sv in root.iter("ScalarVariable")]
    assert platform in supported_platforms(str(fmu_path))
