"""The project's documentation: no reference to a document that is not in the repository, every
``docs/...#anchor`` reference resolves, and the scenario field tables match the pydantic model."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mccd import schema_docs
from mccd.scenario import MAX_FOLLOWERS
from scenario_helpers import REPO

# What ships or is read next to the code. Tests count too: they are read as documentation of the
# rules, so they must point to docs/ as well. Left out: this file (it names the pattern), the
# generated stubs (python/mccd/_core.pyi is written from bindings/, which is scanned; the stub test
# keeps the two equal) and benchmark output, which is not committed.
SCANNED = ("README.md", "CMakeLists.txt", "Makefile", "pyproject.toml", "docs", "python", "cpp", "bindings")
SCANNED += ("scenarios", "tests", "benchmarks", ".ci")
SKIPPED = {Path(__file__).resolve(), REPO / "python" / "mccd" / "_core.pyi"}
SKIPPED_DIRS = {"__pycache__", "results"}
TEXT_SUFFIXES = {".py", ".pyi", ".md", ".toml", ".cpp", ".hpp", ".txt", ".cmake", ".cfg", ".yml", ".yaml", ""}
# A reference to the project's former external specification: "SPEC", "SPEC.md", or a bare section
# sign (the paper's own sections are cited as "paper §5").
FORBIDDEN = re.compile(r"\bSPEC\b|(?<!paper )§")
# Links to a docs page with an anchor, as code and comments write them, and Markdown links.
CODE_REFERENCE = re.compile(r"\bdocs/([\w-]+\.md)#([\w-]+)")
MARKDOWN_LINK = re.compile(r"\]\(([^)\s]+)\)")


def _files() -> list[Path]:
    found = []
    for name in SCANNED:
        root = REPO / name
        candidates = [root] if root.is_file() else sorted(root.rglob("*"))
        for path in candidates:
            if not path.is_file() or path.resolve() in SKIPPED:
                continue
            if SKIPPED_DIRS & set(path.relative_to(REPO).parts) or path.suffix not in TEXT_SUFFIXES:
                continue
            found.append(path)
    return found


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"```.*?```", "", text, flags=re.DOTALL)  # no headings inside code blocks
    return {_slug(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, flags=re.MULTILINE)}


def test_the_scan_sees_the_sources():
    names = {p.relative_to(REPO).as_posix() for p in _files()}
    assert {"README.md", "python/mccd/scenario.py", "cpp/include/mccd/safety/step_checker.hpp"} <= names
    assert {"bindings/safety.cpp", "scenarios/paper_case1.toml", "docs/safety.md"} <= names


def test_no_reference_to_an_external_spec():
    hits = []
    for path in _files():
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if FORBIDDEN.search(line):
                hits.append(f"{path.relative_to(REPO)}:{number}: {line.strip()}")
    assert not hits, "point to docs/ instead:\n" + "\n".join(hits)


def test_the_forbidden_pattern_can_fail():
    for text in ("see SPEC §4", "(SPEC.md)", "section §3"):
        assert FORBIDDEN.search(text)
    for text in ("UNSPECIFIED", "paper §5", "RUNSPEC.json", "docs/safety.md#a-valid-step"):
        assert not FORBIDDEN.search(text)


def test_every_docs_reference_resolves():
    broken = []
    for path in _files():
        text = path.read_text(encoding="utf-8", errors="replace")
        for page, anchor in CODE_REFERENCE.findall(text):
            target = REPO / "docs" / page
            if not target.is_file() or anchor not in _anchors(target):
                broken.append(f"{path.relative_to(REPO)}: docs/{page}#{anchor}")
        if path.suffix != ".md":
            continue
        for link in MARKDOWN_LINK.findall(text):
            if re.match(r"[a-z]+:", link):
                continue  # http(s), mailto
            name, _, anchor = link.partition("#")
            target = (path.parent / name).resolve() if name else path
            if not target.exists():
                broken.append(f"{path.relative_to(REPO)}: {link} (no such file)")
            elif anchor and target.suffix == ".md" and anchor not in _anchors(target):
                broken.append(f"{path.relative_to(REPO)}: {link} (no such heading)")
    assert not broken, "\n".join(broken)


def test_every_command_is_documented():
    """Each subcommand of the CLI has a row in docs/command-line.md and a line in the README."""
    from mccd.cli.app import COMMANDS

    names = [module.__name__.rsplit(".", 1)[-1].replace("_", "-") for module in COMMANDS]
    assert {"check", "run", "report", "animate", "export", "generate-followers"} <= set(names)
    table = (REPO / "docs" / "command-line.md").read_text(encoding="utf-8")
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert [n for n in names if f"| `mccd {n}" not in table] == []
    assert [n for n in names if not re.search(rf"^mccd {n}\b", readme, flags=re.MULTILINE)] == []


def test_every_sweep_column_is_documented():
    """docs/studies.md's column table names every column of a sweep's results, and no other."""
    from mccd.sweep.results import ROW_COLUMNS

    page = (REPO / "docs" / "studies.md").read_text(encoding="utf-8")
    table = page[page.index("### Columns") :].split("\n\n")[2]  # the heading, its paragraph, the table
    documented = [name for line in table.splitlines()[2:] for name in re.findall(r"`(\w+)`", line.split("|")[1])]
    assert sorted(documented) == sorted(ROW_COLUMNS)


def test_slugs_follow_github():
    assert _slug("Theorem 1 margins") == "theorem-1-margins"
    assert _slug("Round-off and fail-closed") == "round-off-and-fail-closed"
    assert _slug("What the loader checks after the schema") == "what-the-loader-checks-after-the-schema"


# --------------------------------------------------------------------------------------------
# The scenario field tables (generated from the model by `make docs`)


@pytest.mark.parametrize("name", schema_docs.DOCUMENTED_FILES)
def test_the_committed_field_tables_match_the_model(name):
    text = (REPO / name).read_text(encoding="utf-8")
    assert schema_docs.render(text) == text, f"{name} is out of date: run `make docs`"


def test_every_table_of_the_model_is_documented():
    documented = {key for name in schema_docs.DOCUMENTED_FILES for key in schema_docs.blocks((REPO / name).read_text())}
    assert documented == set(schema_docs.field_tables())


def test_a_stale_table_is_regenerated_and_an_unknown_one_refused(tmp_path):
    page = tmp_path / "page.md"
    stale = "intro\n<!-- BEGIN mccd-schema grid (old) -->\n| old |\n<!-- END mccd-schema grid -->\noutro\n"
    page.write_text(stale)
    assert schema_docs.update_file(page) is True
    text = page.read_text()
    assert text.startswith("intro\n") and text.endswith("\noutro\n") and "| old |" not in text
    assert "`grid.dx`" in text and "Grid spacing along x" in text
    assert schema_docs.update_file(page) is False  # up to date now
    with pytest.raises(ValueError, match="unknown mccd-schema table 'nothing'"):
        schema_docs.render("<!-- BEGIN mccd-schema nothing x -->\n<!-- END mccd-schema nothing -->")


def test_the_check_mode_reports_a_stale_file(tmp_path, capsys):
    page = tmp_path / "page.md"
    page.write_text("<!-- BEGIN mccd-schema planner x -->\n<!-- END mccd-schema planner -->\n")
    assert schema_docs.main(["--check", str(page)]) == 1
    assert "out of date" in capsys.readouterr().err
    assert schema_docs.main([str(page)]) == 0
    assert schema_docs.main(["--check", str(page)]) == 0


def _properties(schema: dict, node: dict, path: str):
    """(path, property schema) of every field of the scenario model, nested tables included."""
    while "$ref" in node:
        node = schema["$defs"][node["$ref"].rsplit("/", 1)[-1]]
    for option in node.get("anyOf", []) + node.get("oneOf", []):
        yield from _properties(schema, option, path)
    if node.get("type") == "array" and "items" in node:
        yield from _properties(schema, node["items"], path + "[]")
    for name, prop in node.get("properties", {}).items():
        yield f"{path}.{name}".lstrip("."), prop
        yield from _properties(schema, prop, f"{path}.{name}")


def test_every_field_of_the_model_has_a_description():
    schema = schema_docs.scenario_json_schema()
    fields = dict(_properties(schema, schema, ""))
    assert {"airspace.xmin", "cluster[].followers.in_neighbours", "planner.moves"} <= set(fields)
    missing = [path for path, prop in fields.items() if len(prop.get("description", "")) < 10]
    assert not missing, f"fields without a description (Field(description=...)): {missing}"


def test_the_tables_show_type_default_constraints_and_description():
    tables = schema_docs.field_tables()
    rows = {row.split(" | ")[0].strip("| `"): row for row in "\n".join(tables.values()).splitlines()}
    assert "| float | `10.0` | in (0, 1e9] | Flight altitude" in rows["airspace.z"]
    assert "| 3 x [float, float] | required |" in rows["cluster[j].leaders.start"]
    assert f"at most {MAX_FOLLOWERS} items" in rows["cluster[j].followers.positions"]
    assert "| int | `8` | 8 or 4 |" in rows["planner.moves"]
    assert "| float | unset | in (0, 1] |" in rows["cluster[j].lambda_min"]
    assert "| float or list of float | `20.0` | > 0; at least 1 item, each > 0 |" in rows["timing.step_duration"]
